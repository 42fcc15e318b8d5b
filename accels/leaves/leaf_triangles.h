#pragma once
// What a BVH or a kd-tree keeps of the mesh: each leaf's triangles copied
// into a run of triangle packs (triangle_pack.h), four to a pack, and the
// leaf loops over them. A leaf test then reads its triangles in one run, not
// through an index per triangle, and tests a pack at once through the
// kernel's overload of `intersect(ray data, pack, tmin, tmax)`
// (moller_trumbore_pack.h, watertight_pack.h).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <concepts>
#include <numeric>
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

inline std::uint32_t packs_for(std::uint32_t triangles) {
    return (triangles + TrianglePack::size - 1) / TrianglePack::size;
}

/// Every kernel tests a leaf a pack (or two) at once, and the SAH builders
/// price leaves in the same blocks, so the two cannot disagree.
template <class Kernel>
inline constexpr bool has_pack_test = requires(const typename Kernel::RayData& r, const TrianglePack* p) {
    { intersect(r, PackRun<1>{p}, 0.0f, 0.0f) } -> std::same_as<PackHits>;
    { intersect(r, PackRun<2>{p}, 0.0f, 0.0f) } -> std::same_as<LaneHits<8>>;
};

/// Calls `test(PackRun)` on the `count` packs from `packs`: two at a time,
/// then the last one alone (a leaf of five to eight triangles is one test of
/// eight lanes); stops at the first call that returns true, and returns
/// whether one did.
template <class Test>
[[gnu::always_inline]] inline bool for_pack_runs(const TrianglePack* packs, std::uint32_t count, const Test& test) {
    const TrianglePack* p = packs;
    for (const TrianglePack* const end = packs + count; p + 1 < end; p += 2)
        if (test(PackRun<2>{p})) return true;
    return count % 2 != 0 && test(PackRun<1>{p});
}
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
    for_pack_runs(packs, packs_for(count), [&]<int Packs>(const PackRun<Packs>& run) __attribute__((always_inline)) {
        // All lanes are tested against the best.t of the run's start;
        // taking them in turn through is_closer then gives what the
        // scalar loop gives (is_closer is a total order on (t, prim)).
        const LaneHits<PackRun<Packs>::lanes> h = intersect(ray, run, tmin, best.t);
        for (unsigned m = h.mask; m != 0; m &= m - 1) {
            const int lane = std::countr_zero(m);
            const std::int32_t prim = std::int32_t(run.prim(lane));
            if (!is_closer(h.t[lane], prim, best)) continue;
            best = {h.t[lane], prim, h.u[lane], h.v[lane]};
            found = true;
        }
        return false;
    });
    return found;
}

/// Whether any of the `count` triangles packed from `packs` is hit in [tmin, tmax].
template <class Kernel, class Count>
bool any_in_packs(const typename Kernel::RayData& ray, const TrianglePack* packs, std::uint32_t count, float tmin,
                  float tmax, Count& counter) {
    for (std::uint32_t i = 0; i < count; ++i) counter.triangle();
    return for_pack_runs(packs, packs_for(count), [&](const auto& run) __attribute__((always_inline)) {
        return intersect(ray, run, tmin, tmax).mask != 0;
    });
}

/// The packs of every leaf of a tree, leaf after leaf.
class LeafTriangles {
public:
    LeafTriangles() = default;
    /// Copies every leaf's triangles into packs, four to a pack and the last
    /// one padded (TrianglePack::padding's lanes), and points each leaf at its
    /// first pack: afterwards a leaf names a pack index. `run(node)` is the
    /// node's (first index into `ids`, count), the count 0 for an inner node;
    /// `point(node, first_pack)` repoints a leaf and keeps its count.
    ///
    /// A leaf's first pack is the sum of the packs before it: counted per
    /// chunk of nodes in parallel, summed over the chunks, then each chunk's
    /// leaves copied in parallel from its first pack on. The packs, sized
    /// untouched, are first touched there, on every thread.
    template <class Node, class Run, class Point>
    LeafTriangles(const Mesh& mesh, std::span<Node> nodes, std::span<const std::uint32_t> ids, Run&& run,
                  Point&& point)
        : triangles_(ids.size()) {
        constexpr std::size_t chunk = 4096;
        const std::size_t chunks = (nodes.size() + chunk - 1) / chunk;
        const auto chunk_nodes = [&](std::size_t c) {
            return nodes.subspan(c * chunk, std::min(chunk, nodes.size() - c * chunk));
        };
        std::vector<std::size_t> first_pack(chunks + 1, 0);
        tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
            for (const Node& n : chunk_nodes(c)) first_pack[c + 1] += packs_for(run(n).second);
        });
        std::partial_sum(first_pack.begin(), first_pack.end(), first_pack.begin());
        packs_.resize(first_pack.back());
        tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
            std::uint32_t next = std::uint32_t(first_pack[c]);
            for (Node& n : chunk_nodes(c)) {
                const auto [first, count] = run(n);
                if (count == 0) continue;
                copy_leaf(mesh, ids.subspan(first, count), next);
                point(n, next);
                next += packs_for(count);
            }
        });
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
    void copy_leaf(const Mesh& mesh, std::span<const std::uint32_t> leaf, std::uint32_t first_pack) {
        for (std::uint32_t p = 0; p < packs_for(std::uint32_t(leaf.size())); ++p)
            packs_[first_pack + p] = TrianglePack::padding();
        for (std::size_t i = 0; i < leaf.size(); ++i) {
            TrianglePack& pack = packs_[first_pack + i / TrianglePack::size];
            pack.set(int(i % TrianglePack::size), mesh.triangle(leaf[i]), leaf[i]);
        }
    }

    HugeVector<TrianglePack> packs_;
    std::size_t triangles_ = 0;
};

}  // namespace raybench
