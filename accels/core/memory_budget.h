#pragma once
// Refusing, before allocating, what this machine's memory cannot hold: a
// request that would otherwise grow until the kernel kills the process.
#include <cstddef>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>

namespace raybench {

/// MemAvailable from /proc/meminfo, in bytes; nothing where it cannot be read.
inline std::optional<std::size_t> available_memory() {
    std::ifstream meminfo("/proc/meminfo");
    std::string key;
    std::size_t kib = 0;
    std::string unit;
    while (meminfo >> key >> kib >> unit)
        if (key == "MemAvailable:") return kib * 1024;
    return std::nullopt;
}

/// Why `bytes` cannot be allocated here ("needs 3.2 GB, more than the
/// 1.1 GB of memory available"), or nothing when they fit.
inline std::optional<std::string> memory_shortfall(std::size_t bytes,
                                                   std::optional<std::size_t> available = available_memory()) {
    if (!available || bytes <= *available) return std::nullopt;
    char text[96];
    std::snprintf(text, sizeof text, "needs %.1f GB, more than the %.1f GB of memory available", double(bytes) / 1e9,
                  double(*available) / 1e9);
    return text;
}

}  // namespace raybench
