#pragma once
// Writing a file so that nobody ever sees half of it: the data goes to a
// temporary file in the same folder (so the rename cannot cross file
// systems), and only commit() renames it over the target. A writer that
// throws or is abandoned leaves the target as it was.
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
        : target_(target),
          temp_(target + ".tmp" + std::to_string(::getpid()) + "." + std::to_string(std::random_device{}())) {
        out_.open(temp_, mode | std::ios::out | std::ios::trunc);
        if (!out_) throw std::runtime_error(target + ": cannot write (" + std::strerror(errno) + ")");
    }
    ~AtomicFile() {
        if (!committed_) {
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
        if (std::rename(temp_.c_str(), target_.c_str()) != 0)
            throw std::runtime_error(target_ + ": cannot rename temporary file (" + std::strerror(errno) + ")");
        committed_ = true;
    }

private:
    std::string target_, temp_;
    std::ofstream out_;
    bool committed_ = false;
};

}  // namespace raybench
