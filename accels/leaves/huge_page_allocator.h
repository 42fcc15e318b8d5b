#pragma once
// An allocator that asks Linux for transparent huge pages on large arrays.
// A traversal of a million-triangle tree touches nodes and triangles at
// random: with 4 KiB pages nearly every access also misses the TLB. Embree
// allocates its BVH the same way, so the comparison is like for like.
#include <sys/mman.h>

#include <cstdint>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>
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

    /// Large arrays get fresh memory from mmap, aligned to a huge page and
    /// advised before anything touches it: heap memory (aligned_alloc) may
    /// already be faulted in as 4 KiB pages, and the advice then rarely
    /// takes (PERFORMANCE.md).
    T* allocate(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        if (bytes < huge_page) return static_cast<T*>(::operator new(bytes, cache_line));
        const std::size_t size = rounded(bytes);
        // Over-allocate by one huge page, then give back what lies outside
        // the aligned run.
        void* raw = mmap(nullptr, size + huge_page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (raw == MAP_FAILED) throw std::bad_alloc();
        const std::uintptr_t begin = std::uintptr_t(raw), aligned = (begin + huge_page - 1) / huge_page * huge_page;
        if (aligned > begin) munmap(raw, aligned - begin);
        if (const std::uintptr_t tail = begin + size + huge_page - (aligned + size); tail > 0)
            munmap(reinterpret_cast<void*>(aligned + size), tail);
        madvise(reinterpret_cast<void*>(aligned), size, MADV_HUGEPAGE);  // advice only: failure leaves normal pages
        return reinterpret_cast<T*>(aligned);
    }
    void deallocate(T* p, std::size_t n) {
        if (n * sizeof(T) < huge_page) return ::operator delete(p, cache_line);
        munmap(p, rounded(n * sizeof(T)));
    }
    /// resize() leaves a trivially copyable element (an implicit-lifetime
    /// type, which the allocation itself creates) as mmap gave it, so that
    /// the parallel fill after it is its first touch and the kernel clears
    /// the pages on every thread, not all on one (with zeroing, a 1M-triangle
    /// BVH build spent a third of its two-thread time there).
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        if constexpr (!(std::is_trivially_copyable_v<U> && std::is_trivially_destructible_v<U>))
            ::new (static_cast<void*>(p)) U();
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }

    template <class U>
    bool operator==(const HugePageAllocator<U>&) const { return true; }

private:
    static std::size_t rounded(std::size_t bytes) { return (bytes + huge_page - 1) / huge_page * huge_page; }
};

/// The array type of the big per-structure arrays (nodes, triangles). Sized
/// by resize(n), trivially copyable elements are unwritten: fill them all.
template <class T>
using HugeVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace raybench
