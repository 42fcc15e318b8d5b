#pragma once
// An allocator that asks Linux for transparent huge pages on large arrays.
// A traversal of a million-triangle tree touches nodes and triangles at
// random: with 4 KiB pages nearly every access also misses the TLB. Embree
// allocates its BVH the same way, so the comparison is like for like.
#include <sys/mman.h>

#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

namespace raybench {

template <class T>
struct HugePageAllocator {
    using value_type = T;
    static constexpr std::size_t huge_page = std::size_t(2) << 20;
    /// Small arrays are still line aligned: a BVH's sibling pairs and wide
    /// nodes must not straddle cache lines.
    static constexpr std::align_val_t cache_line{64};

    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) {}

    T* allocate(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < huge_page) return static_cast<T*>(::operator new(bytes, cache_line));
        const std::size_t rounded = (bytes + huge_page - 1) / huge_page * huge_page;
        void* p = std::aligned_alloc(huge_page, rounded);
        if (!p) throw std::bad_alloc();
        madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves normal pages
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) {
        if (n * sizeof(T) < huge_page) return ::operator delete(p, cache_line);
        std::free(p);
    }
    template <class U>
    bool operator==(const HugePageAllocator<U>&) const { return true; }
};

/// The array type of the big per-structure arrays (nodes, triangles).
template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace raybench
