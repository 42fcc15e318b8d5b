#pragma once
// Writing a file so that nobody ever sees half of it: the data goes to a
// temporary file in the same folder (so the rename cannot cross file
// systems), is flushed to the disk, and only commit() renames it over the
// target. A writer that throws or is abandoned leaves the target as it was,
// and so does one stopped by SIGINT, SIGTERM, SIGHUP or SIGQUIT: the
// temporary files alive then are removed before the signal takes its usual
// effect. SIGKILL cannot be caught: it can leave a temporary file beside the
// target, never a half-written target. A temporary file is named
// `<target>.tmp.<host>.<pid>.<random>`, so the next writer into its folder
// on the same host removes it once process <pid> is gone.
//
// A target that exists and is not a regular file (/dev/null, a FIFO, a
// terminal) is written in place: renaming over it would replace the device
// with a plain file, and a stream has no half-written state to protect.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>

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

/// This host's name as a temporary file carries it: letters, digits, `-`
/// and `_` only (no `.`, which separates the name's fields), at most 32.
inline const std::string& host_tag() {
    static const std::string tag = [] {
        char name[256] = {};
        std::string t = ::gethostname(name, sizeof name - 1) == 0 && *name ? name : "localhost";
        t.resize(std::min<std::size_t>(t.size(), 32));
        for (char& c : t)
            if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '_';
        return t;
    }();
    return tag;
}

/// `<target>.tmp.<host>.<pid>.<random>`.
inline std::string temporary_name(const std::string& target) {
    return target + ".tmp." + host_tag() + "." + std::to_string(::getpid()) + "." +
           std::to_string(std::random_device{}());
}

/// The pid of the process that writes (or wrote) the temporary file `name`
/// on this host; nothing for any other file name, or another host's.
inline std::optional<long> temporary_owner(std::string_view name) {
    long fields[2] = {};  // random, pid: read from the end
    for (long& field : fields) {
        const std::size_t dot = name.rfind('.');
        if (dot == std::string_view::npos || dot + 1 == name.size() || name.size() - dot > 20) return std::nullopt;
        field = 0;
        for (const char c : name.substr(dot + 1)) {
            if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
            field = field * 10 + (c - '0');
        }
        name.remove_suffix(name.size() - dot);
    }
    const std::string suffix = ".tmp." + host_tag();
    if (name.size() <= suffix.size() || name.substr(name.size() - suffix.size()) != suffix) return std::nullopt;
    return fields[1];
}

/// Removes the temporary files that processes killed on this host (SIGKILL,
/// a crash, a power cut) left in `folder`; once per folder and process.
/// A pid alive again in another process keeps its file: it is ignored.
inline void remove_stale_temporaries(const std::filesystem::path& folder) {
    static std::mutex mutex;
    static std::set<std::string> swept;
    {
        const std::lock_guard lock(mutex);
        if (!swept.insert(folder.string()).second) return;
    }
    std::error_code ec;
    const std::filesystem::path where = folder.empty() ? std::filesystem::path(".") : folder;
    for (std::filesystem::directory_iterator it(where, ec), end; !ec && it != end; it.increment(ec)) {
        const auto pid = temporary_owner(it->path().filename().string());
        if (pid && ::kill(pid_t(*pid), 0) != 0 && errno == ESRCH) {
            std::error_code ignored;  // another writer may have removed it first
            std::filesystem::remove(it->path(), ignored);
        }
    }
}

}  // namespace detail

class AtomicFile {
public:
    explicit AtomicFile(const std::string& target, std::ios::openmode mode = std::ios::out)
        : target_(target), in_place_(is_special(target)),
          temp_(in_place_ ? target : detail::temporary_name(target)) {
        if (std::filesystem::is_directory(target)) throw std::runtime_error(target + ": is a folder, not a file");
        if (!in_place_) {
            detail::remove_stale_temporaries(std::filesystem::path(target).parent_path());
            register_temporary();
        }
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
