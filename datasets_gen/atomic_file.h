#pragma once
// Writing a file so that nobody ever sees half of it: the data goes to a
// temporary file in the same folder (so the rename cannot cross file
// systems), and only commit() renames it over the target. A writer that
// throws or is abandoned leaves the target as it was.
//
// A target that exists and is not a regular file (/dev/null, a FIFO, a
// terminal) is written in place: renaming over it would replace the device
// with a plain file, and a stream has no half-written state to protect.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <unistd.h>

namespace raybench {

class AtomicFile {
public:
    explicit AtomicFile(const std::string& target, std::ios::openmode mode = std::ios::out)
        : target_(target), in_place_(is_special(target)),
          temp_(in_place_ ? target
                          : target + ".tmp" + std::to_string(::getpid()) + "." +
                                std::to_string(std::random_device{}())) {
        if (std::filesystem::is_directory(target)) throw std::runtime_error(target + ": is a folder, not a file");
        out_.open(temp_, mode | std::ios::out | std::ios::trunc);
        if (!out_) throw std::runtime_error(target + ": cannot write (" + std::strerror(errno) + ")");
    }
    ~AtomicFile() {
        if (!committed_ && !in_place_) {
            out_.close();
            std::remove(temp_.c_str());
        }
    }
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::ostream& stream() { return out_; }
    /// The temporary path, for writers (OpenMesh) that insist on a file name.
    const std::string& temp_path() const { return temp_; }

    void commit() {
        out_.flush();
        out_.close();
        if (!out_) throw std::runtime_error(target_ + ": write failed");
        if (!in_place_ && std::rename(temp_.c_str(), target_.c_str()) != 0)
            throw std::runtime_error(target_ + ": cannot rename temporary file (" + std::strerror(errno) + ")");
        committed_ = true;
    }

private:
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
    bool committed_ = false;
};

}  // namespace raybench
