#pragma once
// Starting the fetch of cache lines a traversal will need soon: a large tree
// is bound by memory latency, and overlapping the misses is what pays.
#include <cstddef>
#include <cstdint>

namespace raybench {

/// Asks for every 64-byte line that [p, p + bytes) touches (bytes > 0), into
/// all cache levels.
///
/// An `asm volatile` rather than __builtin_prefetch: GCC 12's dead-code
/// elimination removed every __builtin_prefetch of the wide traversal's child
/// loop (checked in the generated code at -O3), and it cannot remove this.
inline void prefetch_line(const void* p) { asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(p))); }

inline void prefetch_lines(const void* p, std::size_t bytes) {
    const std::uintptr_t begin = reinterpret_cast<std::uintptr_t>(p) & ~std::uintptr_t(63);
    const std::uintptr_t end = reinterpret_cast<std::uintptr_t>(p) + bytes;
    for (std::uintptr_t line = begin; line < end; line += 64) prefetch_line(reinterpret_cast<const char*>(line));
}

/// The same for a constant size and any alignment, with no loop to branch
/// on: a prefetch every 64 bytes and one at the last byte.
template <std::size_t Bytes>
[[gnu::always_inline]] inline void prefetch_lines(const void* p) {
    const char* c = static_cast<const char*>(p);
    for (std::size_t offset = 0; offset < Bytes; offset += 64) prefetch_line(c + offset);
    if constexpr (Bytes % 64 != 0) prefetch_line(c + Bytes - 1);
}

}  // namespace raybench
