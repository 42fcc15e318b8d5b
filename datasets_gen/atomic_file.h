#pragma once
// Writing a file so that nobody ever sees half of it: the data goes to a
// temporary file in the same folder (so the rename cannot cross file
// systems), is flushed to the disk, and only commit() renames it over the
// target. A writer that throws or is abandoned leaves the target as it was,
// and so does one stopped by SIGINT, SIGTERM, SIGHUP or SIGQUIT: the
// temporary files alive then are removed before the signal takes its usual
// effect. (SIGKILL cannot be caught: it can leave a `.tmp` file beside the
// target, never a half-written target.)
//
// A target that exists and is not a regular file (/dev/null, a FIFO, a
// terminal) is written in place: renaming over it would replace the device
// with a plain file, and a stream has no half-written state to protect.
#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

namespace raybench {

namespace detail {

/// The temporary files being written, for the signal handler to remove: a
/// fixed table of atomic pointers, as nothing else is safe in a handler.
inline std::array<std::atomic<const char*>, 32> live_temporaries{};

inline void remove_temporaries_and_reraise(int signal) {
    for (auto& slot : live_temporaries)
        if (const char* path = slot.load()) ::unlink(path);
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

/// Installs the handler once, for the signals that end a program by default
/// and can be caught; a signal the program ignores (nohup) stays ignored.
inline void install_temporary_cleanup() {
    static const bool installed = [] {
        for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
            struct sigaction old {};
            ::sigaction(s, nullptr, &old);
            if (old.sa_handler == SIG_DFL) std::signal(s, remove_temporaries_and_reraise);
        }
        return true;
    }();
    (void)installed;
}

}  // namespace detail

class AtomicFile {
public:
    explicit AtomicFile(const std::string& target, std::ios::openmode mode = std::ios::out)
        : target_(target), in_place_(is_special(target)),
          temp_(in_place_ ? target
                          : target + ".tmp" + std::to_string(::getpid()) + "." +
                                std::to_string(std::random_device{}())) {
        if (std::filesystem::is_directory(target)) throw std::runtime_error(target + ": is a folder, not a file");
        if (!in_place_) register_temporary();
        out_.open(temp_, mode | std::ios::out | std::ios::trunc);
        if (!out_) {
            const int error = errno;
            unregister_temporary();
            throw std::runtime_error(target + ": cannot write (" + std::strerror(error) + ")");
        }
    }
    ~AtomicFile() {
        if (!committed_ && !in_place_) {
            out_.close();
            std::remove(temp_.c_str());
        }
        unregister_temporary();
    }
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::ostream& stream() { return out_; }
    /// The temporary path, for writers (OpenMesh) that insist on a file name.
    const std::string& temp_path() const { return temp_; }

    /// Flushes and syncs the data: after it only the rename is left, so a
    /// command writing several files syncs them all before committing any.
    /// Throws naming the target and the system's reason (a full disk: "No
    /// space left on device").
    void sync() {
        if (synced_) return;
        // A write that failed while the data was streamed in left its errno:
        // the stream's failure is the last thing that set it.
        int error = out_ ? 0 : errno;
        if (out_) {
            errno = 0;
            out_.flush();
            error = errno;
        }
        out_.close();
        if (!out_) fail("write failed", error ? error : errno);
        if (!in_place_) {
            // Without the sync a crash soon after the rename can leave an
            // empty target on some file systems, and a delayed write error
            // (ENOSPC on NFS, XFS, overlayfs) would go unseen.
            const int fd = ::open(temp_.c_str(), O_RDONLY);
            if (fd < 0 || ::fsync(fd) != 0) {
                const int error = errno;
                if (fd >= 0) ::close(fd);
                fail("write failed", error);
            }
            ::close(fd);
        }
        synced_ = true;
    }

    /// sync(), then renames over the target.
    void commit() {
        sync();
        if (!in_place_ && std::rename(temp_.c_str(), target_.c_str()) != 0)
            fail("cannot rename the temporary file", errno);
        committed_ = true;
        unregister_temporary();
    }

private:
    [[noreturn]] void fail(const char* what, int error) const {
        throw std::runtime_error(target_ + ": " + what + (error ? std::string(" (") + std::strerror(error) + ")" : ""));
    }

    void register_temporary() {
        detail::install_temporary_cleanup();
        for (auto& slot : detail::live_temporaries) {
            const char* empty = nullptr;
            if (slot.compare_exchange_strong(empty, temp_.c_str())) {
                slot_ = &slot;
                return;
            }
        }
        // More files open at once than the table holds: this one is only
        // removed by the destructor.
    }
    void unregister_temporary() {
        if (slot_) slot_->store(nullptr);
        slot_ = nullptr;
    }

    static bool is_special(const std::string& path) {
        std::error_code ec;
        const auto status = std::filesystem::status(path, ec);
        return !ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status) &&
               !std::filesystem::is_directory(status);
    }

    std::string target_;
    bool in_place_;
    std::string temp_;
    std::ofstream out_;
    bool synced_ = false, committed_ = false;
    std::atomic<const char*>* slot_ = nullptr;
};

}  // namespace raybench
