#pragma once
// What a BVH or a kd-tree keeps of the mesh: each leaf's triangles copied
// into a run of triangle packs (triangle_pack.h), four to a pack, and the
// leaf loops over them. A leaf test then reads its triangles in one run, not
// through an index per triangle, and tests a pack at once through the
// kernel's overload of `intersect(ray data, pack, tmin, tmax)`
// (moller_trumbore_pack.h, watertight_pack.h).
#include <algorithm>
#include <bit>
#include <concepts>
#include <span>
#include <utility>

#include "accels/core/hit.h"
#include "accels/core/mesh.h"
#include "accels/kernels/kernel.h"
#include "accels/leaves/huge_page_allocator.h"
#include "accels/leaves/moller_trumbore_pack.h"
#include "accels/leaves/triangle_pack.h"
#include "accels/leaves/watertight_pack.h"

namespace raybench {

/// The `count` triangles of a leaf, from its first pack, one by one (as the
/// tests see them).
struct PackedTriangles {
    const TrianglePack* packs;
    std::uint32_t count;

    Triangle triangle(std::uint32_t i) const { return packs[i / TrianglePack::size].triangle(int(i % TrianglePack::size)); }
    std::uint32_t prim(std::uint32_t i) const { return packs[i / TrianglePack::size].prim[i % TrianglePack::size]; }
};

inline std::uint32_t packs_for(std::uint32_t triangles) {
    return (triangles + TrianglePack::size - 1) / TrianglePack::size;
}

/// Every kernel tests a leaf a pack at once, and the SAH builders price
/// leaves in the same blocks, so the two cannot disagree.
template <class Kernel>
inline constexpr bool has_pack_test = requires(const typename Kernel::RayData& r, const TrianglePack& p) {
    { intersect(r, p, 0.0f, 0.0f) } -> std::same_as<PackHits>;
};
static_assert(std::ranges::all_of(kernel_table,
                                  [](const KernelInfo& k) {
                                      return k.leaf_block == std::uint32_t(TrianglePack::size) &&
                                             with_kernel(k.kind, []<class K>() { return has_pack_test<K>; });
                                  }),
              "every kernel tests a pack at once and is priced in packs");

/// Updates `best` with any hit among the `count` triangles packed from
/// `packs` in [tmin, best.t] that is closer by `is_closer`; returns whether
/// it did.
template <class Kernel, class Count>
bool closest_in_packs(const typename Kernel::RayData& ray, const TrianglePack* packs, std::uint32_t count, float tmin,
                      Hit& best, Count& counter) {
    for (std::uint32_t i = 0; i < count; ++i) counter.triangle();
    bool found = false;
    for (const TrianglePack *p = packs, *end = packs + packs_for(count); p != end; ++p) {
        // All lanes are tested against the best.t of the pack's start;
        // taking them in turn through is_closer then gives what the
        // scalar loop gives (is_closer is a total order on (t, prim)).
        const PackHits h = intersect(ray, *p, tmin, best.t);
        for (unsigned m = h.mask; m != 0; m &= m - 1) {
            const int lane = std::countr_zero(m);
            if (!is_closer(h.t[lane], std::int32_t(p->prim[lane]), best)) continue;
            best = {h.t[lane], std::int32_t(p->prim[lane]), h.u[lane], h.v[lane]};
            found = true;
        }
    }
    return found;
}

/// Whether any of the `count` triangles packed from `packs` is hit in [tmin, tmax].
template <class Kernel, class Count>
bool any_in_packs(const typename Kernel::RayData& ray, const TrianglePack* packs, std::uint32_t count, float tmin,
                  float tmax, Count& counter) {
    for (std::uint32_t i = 0; i < count; ++i) counter.triangle();
    for (const TrianglePack *p = packs, *end = packs + packs_for(count); p != end; ++p)
        if (intersect(ray, *p, tmin, tmax).mask != 0) return true;
    return false;
}

/// The packs of every leaf of a tree, leaf after leaf.
class LeafTriangles {
public:
    LeafTriangles() = default;
    /// Copies every leaf's triangles into packs, four to a pack and the last
    /// one padded (TrianglePack::padding's lanes), and points each leaf at its
    /// first pack: afterwards a leaf names a pack index. `run(node)` is the
    /// node's (first index into `ids`, count), the count 0 for an inner node;
    /// `point(node, first_pack)` repoints a leaf.
    template <class Node, class Run, class Point>
    LeafTriangles(const Mesh& mesh, std::span<Node> nodes, std::span<const std::uint32_t> ids, Run&& run,
                  Point&& point)
        : triangles_(ids.size()) {
        std::size_t total = 0;
        for (const Node& n : nodes) total += packs_for(run(n).second);
        packs_.assign(total, TrianglePack::padding());
        std::uint32_t next = 0;
        for (Node& n : nodes) {
            const auto [first, count] = run(n);
            if (count == 0) continue;
            for (std::uint32_t i = 0; i < count; ++i) {
                const std::uint32_t id = ids[first + i];
                packs_[next + i / TrianglePack::size].set(int(i % TrianglePack::size), mesh.triangle(id), id);
            }
            point(n, next);
            next += packs_for(count);
        }
    }

    PackedTriangles leaf(std::uint32_t first_pack, std::uint32_t count) const {
        return {packs_.data() + first_pack, count};
    }

    /// The leaf loops above on the leaf that starts at `first_pack`.
    template <class Kernel, class Count>
    bool closest(const typename Kernel::RayData& ray, std::uint32_t first_pack, std::uint32_t count, float tmin,
                 Hit& best, Count& counter) const {
        return closest_in_packs<Kernel>(ray, pack(first_pack), count, tmin, best, counter);
    }
    template <class Kernel, class Count>
    bool any(const typename Kernel::RayData& ray, std::uint32_t first_pack, std::uint32_t count, float tmin,
             float tmax, Count& counter) const {
        return any_in_packs<Kernel>(ray, pack(first_pack), count, tmin, tmax, counter);
    }

    const TrianglePack* pack(std::uint32_t index) const { return packs_.data() + index; }
    /// Triangle references stored (padding lanes not counted).
    std::size_t size() const { return triangles_; }
    std::size_t bytes() const { return packs_.size() * sizeof(TrianglePack); }

private:
    HugeVector<TrianglePack> packs_;
    std::size_t triangles_ = 0;
};

}  // namespace raybench
