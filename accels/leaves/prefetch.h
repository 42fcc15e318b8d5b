#pragma once
// Starting the fetch of cache lines a traversal will need soon: a large tree
// is bound by memory latency, and overlapping the misses is what pays.
#include <cstddef>

namespace raybench {

/// Asks for the 64-byte line holding `p`, into all cache levels.
///
/// An `asm volatile` rather than __builtin_prefetch: GCC 12's dead-code
/// elimination removed every __builtin_prefetch of the wide traversal's child
/// loop (checked in the generated code at -O3), and it cannot remove this.
[[gnu::always_inline]] inline void prefetch_line(const void* p) {
    asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(p)));
}

/// Asks for every line that [p, p + bytes) touches (bytes > 0), whatever the
/// alignment of `p`: one prefetch every 64 bytes from `p`, and one at the last
/// byte. The count depends on `bytes` alone, so a constant size (the BVH's
/// fetch) unrolls into straight prefetches with no branch; the last one is
/// asked for even where it repeats a line, since testing for that would be a
/// branch in a kd-tree leaf's loop.
[[gnu::always_inline]] inline void prefetch_lines(const void* p, std::size_t bytes) {
    const char* const c = static_cast<const char*>(p);
    for (std::size_t offset = 0; offset < bytes; offset += 64) prefetch_line(c + offset);
    prefetch_line(c + bytes - 1);
}

}  // namespace raybench
