#pragma once
// What every libFuzzer target of a file reader shares (tests/fuzz,
// DESIGN.md "Fuzzing"): the input written to a file, since the readers take
// a path, and the reader's documented error taken as its answer to bad
// input. Anything else (a crash, a sanitizer report, another exception, a
// hang past -timeout, memory past -rss_limit_mb) is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace raybench::fuzz {

/// The file every input of this process is written to: one per process, so
/// that parallel fuzzers (-jobs, -fork) do not share it, named with the
/// extension the reader dispatches on, and removed at exit.
inline const std::string& input_path(const char* extension) {
    static const std::string path = [&] {
        const auto dir = std::filesystem::temp_directory_path() / ("raybench-fuzz-" + std::to_string(getpid()));
        std::filesystem::create_directories(dir);
        std::atexit([] { std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                                    ("raybench-fuzz-" + std::to_string(getpid()))); });
        return (dir / (std::string("input") + extension)).string();
    }();
    return path;
}

/// Writes the input to the reader's file and reads it; `Error` is what the
/// reader throws for a malformed file.
template <class Error, class Read>
int read_as_file(const std::uint8_t* data, std::size_t size, const char* extension, Read read) {
    const std::string& path = input_path(extension);
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                   std::streamsize(size));
    try {
        read(path);
    } catch (const Error&) {
    }
    return 0;
}

}  // namespace raybench::fuzz
