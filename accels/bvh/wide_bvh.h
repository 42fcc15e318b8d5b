#pragma once
// A W-wide BVH (W = 2, 4 or 8) collapsed from the binary tree, its W child
// boxes stored lane by lane so one SIMD slab test covers them all (the layout
// of Embree's BVH4/BVH8 and of Wald et al. 2008, "Getting Rid of Packets").
// Fewer, larger nodes mean fewer dependent cache misses per ray, which is
// what bounds a large scene.
//
// W = 2 is the binary BVH itself: collapsing takes each sibling pair as it
// is, so a node is one pair of the builder's tree (builder.h) in the same
// depth-first order, 64 bytes holding its two 32-byte children structure of
// arrays (12 box planes, then 2 child indices and 2 counts), and both
// children are tested by one 2-lane slab test.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <bit>
#include <span>
#include <utility>

#include "accels/bvh/builder.h"
#include "accels/bvh/bvh_spec.h"
#include "accels/bvh/slab_test.h"
#include "accels/bvh/top_down.h"
#include "accels/core/in_flight.h"
#include "accels/core/stats.h"
#include "accels/leaves/huge_page_allocator.h"
#include "accels/leaves/leaf_triangles.h"
#include "accels/leaves/prefetch.h"

namespace raybench {

template <int W>
struct alignas(64) WideNode {
    static_assert(W == 2 || W == 4 || W == 8);
    BoxLanes<W> boxes;  ///< an unused slot has an empty box (lo = +inf, hi = -inf): never entered
    std::uint32_t child[W];  ///< inner child: its node index; leaf: its first triangle pack
    std::uint32_t count[W];  ///< triangles of a leaf child; 0 for an inner child or an unused slot
};

/// The up to W binary descendants that replace inner node `n` in a wide node.
template <int W>
std::size_t open_children(std::span<const BvhNode> binary, std::uint32_t n, std::uint32_t (&out)[W]) {
    std::size_t size = 2;
    out[0] = binary[n].index, out[1] = binary[n].index + 1;
    while (size < W) {
        std::size_t widest = W;
        float widest_area = -1;
        for (std::size_t i = 0; i < size; ++i)
            if (!binary[out[i]].is_leaf() && binary[out[i]].bounds.half_area() > widest_area)
                widest = i, widest_area = binary[out[i]].bounds.half_area();
        if (widest == W) break;
        const std::uint32_t opened = out[widest];
        out[widest] = binary[opened].index;
        out[size++] = binary[opened].index + 1;
    }
    return size;
}

/// Collapses a binary tree: each wide node takes its binary node's children
/// and keeps opening the inner child of largest area until it has W.
template <int W>
HugeVector<WideNode<W>> collapse(std::span<const BvhNode> binary) {
    HugeVector<WideNode<W>> wide;
    if (binary.empty()) return wide;
    if constexpr (W == 2) {
        // Nothing to open: wide node k is the builder's pair (2k + 2, 2k + 3),
        // in the builder's order (what the walk below gives too), one node
        // per pair, every field filled in parallel.
        if (!binary[0].is_leaf()) {
            wide.resize((binary.size() - 2) / 2);
            tbb::parallel_for(tbb::blocked_range<std::size_t>(0, wide.size(), 4096),
                              [&](const tbb::blocked_range<std::size_t>& r) {
                                  for (std::size_t k = r.begin(); k < r.end(); ++k)
                                      for (int lane = 0; lane < 2; ++lane) {
                                          const BvhNode& c = binary[2 * k + 2 + std::size_t(lane)];
                                          for (int a = 0; a < 3; ++a) {
                                              wide[k].boxes.bound[0][a][lane] = c.bounds.lo[a];
                                              wide[k].boxes.bound[1][a][lane] = c.bounds.hi[a];
                                          }
                                          wide[k].child[lane] = c.is_leaf() ? c.index : (c.index - 2) / 2;
                                          wide[k].count[lane] = c.count;
                                      }
                              });
            return wide;
        }
    }
    // Emits the wide node for `children` (binary node indices), depth first.
    auto emit = [&](auto& self, std::span<const std::uint32_t> children) -> std::uint32_t {
        const std::uint32_t index = std::uint32_t(wide.size());
        wide.emplace_back();
        for (int lane = 0; lane < W; ++lane) {
            for (int a = 0; a < 3; ++a) wide[index].boxes.bound[0][a][lane] = INFINITY, wide[index].boxes.bound[1][a][lane] = -INFINITY;
            wide[index].child[lane] = wide[index].count[lane] = 0;
        }
        for (std::size_t lane = 0; lane < children.size(); ++lane) {
            const BvhNode& c = binary[children[lane]];
            for (int a = 0; a < 3; ++a) wide[index].boxes.bound[0][a][lane] = c.bounds.lo[a], wide[index].boxes.bound[1][a][lane] = c.bounds.hi[a];
            std::uint32_t child = c.index, count = c.count;
            if (!c.is_leaf()) {
                std::uint32_t grand[W];
                const std::size_t n = open_children<W>(binary, children[lane], grand);
                child = self(self, std::span<const std::uint32_t>(grand, n));
            }
            wide[index].child[lane] = child;  // the vector may have grown: index, not a reference
            wide[index].count[lane] = count;
        }
        return index;
    };
    // A binary root that is a leaf becomes the one child of the wide root.
    const std::uint32_t root = 0;
    if (binary[0].is_leaf()) {
        emit(emit, std::span<const std::uint32_t>(&root, 1));
    } else {
        std::uint32_t children[W];
        const std::size_t n = open_children<W>(binary, root, children);
        emit(emit, std::span<const std::uint32_t>(children, n));
    }
    return wide;
}

template <class Kernel, int W>
class WideBvh {
public:
    WideBvh(const Mesh& mesh, const Spec& spec)
        : robust_(bvh_robust(spec)), in_flight_(spec_in_flight(spec)), degenerate_(mesh.degenerate_count()) {
        BuiltTree tree = build_bvh(bvh_split(spec), prim_refs(mesh), bvh_build_params(spec));
        // The tree's measures, a serial walk, beside the parallel copy of the
        // leaves: the walk reads inner nodes' indices and leaves' counts and
        // bounds, the copy writes only leaves' indices.
        const auto leaves_and_nodes = [&] {
            // Leaves now name their first pack.
            triangles_ = LeafTriangles(
                mesh, std::span<BvhNode>(tree.nodes), tree.order,
                [](const BvhNode& n) { return std::pair{n.index, n.count}; },  // an inner node counts 0
                [](BvhNode& n, std::uint32_t first_pack) { n.index = first_pack; });
            nodes_ = collapse<W>(tree.nodes);
        };
        tbb::parallel_invoke([&] { binary_ = measure(tree.nodes); }, leaves_and_nodes);
    }

    template <class Count>
    Hit closest(const Ray& ray, Count& count) const {
        return closest_hit(robust_ ? walk_alone<Walk<true, false>>(*this, ray, count).best
                                   : walk_alone<Walk<false, false>>(*this, ray, count).best);
    }

    template <class Count>
    bool any(const Ray& ray, Count& count) const {
        return robust_ ? walk_alone<Walk<true, true>>(*this, ray, count).found
                       : walk_alone<Walk<false, true>>(*this, ray, count).found;
    }

    /// A batch with in_flight() rays walked at once (core/in_flight.h). The
    /// robust or plain box test is chosen once per ray or batch, outside the
    /// traversal loop.
    void closest(std::span<const Ray> rays, std::span<Hit> hits) const {
        robust_ ? closest_in_flight<Walk<true, false>>(*this, in_flight_, rays, hits)
                : closest_in_flight<Walk<false, false>>(*this, in_flight_, rays, hits);
    }
    void any(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const {
        robust_ ? any_in_flight<Walk<true, true>>(*this, in_flight_, rays, occluded)
                : any_in_flight<Walk<false, true>>(*this, in_flight_, rays, occluded);
    }
    int in_flight() const { return in_flight_; }

    BuildStats stats() const {
        BuildStats s;
        s.structure_bytes = nodes_.size() * sizeof(WideNode<W>);
        s.geometry_bytes = triangles_.bytes();
        // Width 2 is the binary tree and reports it as one (its root is a
        // node, a leaf below it has depth 1); a wider tree counts its own.
        s.nodes = W == 2 ? binary_.nodes : nodes_.size();
        s.leaves = binary_.leaves;
        s.max_depth = W == 2 ? binary_.max_depth : depth_of(0);
        s.triangle_references = triangles_.size();
        s.degenerate_triangles = degenerate_;
        s.sah_cost = binary_.sah_cost;  // of the binary tree it was collapsed from
        return s;
    }

    std::span<const WideNode<W>> nodes() const { return nodes_; }
    const LeafTriangles& triangles() const { return triangles_; }

    // The traversal, a step at a time (core/in_flight.h).

    struct Pending {
        std::uint32_t child, count;  ///< as in WideNode: count > 0 is a leaf
        float tnear;
    };

    /// One ray's traversal: closest hit (the entered children are taken
    /// nearest first) or any hit (taken unsorted, ending at the first hit).
    /// A child entered is either taken next (`current`) or pushed; leaves
    /// are tested straight from their parent's lane, never visited as nodes.
    template <bool Robust, bool AnyHit>
    struct Walk {
        // Inlined, so that a ray walked alone stays in registers.
        [[gnu::always_inline]] Walk(const WideBvh&, const Ray& ray)
            : slab_ray(ray), tmin(splat<W>(ray.tmin)), kernel_ray(Kernel::prepare(ray)), ray_tmin(ray.tmin),
              current{0, 0, ray.tmin} {  // the root is a wide node (collapse)
            best.t = ray.tmax;
        }
        /// Boxes entered up to this distance may hold a hit at best.t.
        /// Robust: its entry_limit, so a box touching the closest hit (a
        /// shared vertex on its face, computed an ulp beyond) is still
        /// entered and an equal-t hit of lower index wins, as in brute force.
        float limit() const { return Robust ? entry_limit(best.t) : best.t; }

        SlabRay<W> slab_ray;
        Lanes<W> tmin;
        typename Kernel::RayData kernel_ray;
        float ray_tmin;
        Hit best;  ///< closest hit so far, searched for in [tmin, best.t]; any hit: its t stays tmax
        bool found = false;
        Pending current;  ///< tested at the next step
        int size = 0;
        // Each wide node pushes at most W - 1 entries above the one it replaces.
        Pending stack[bvh_build::max_tree_depth * (W - 1) + 1];
    };

    bool empty() const { return nodes_.empty(); }

    /// Tests `walk.current`, a node or a leaf, and picks what the walk tests
    /// next, fetching it; false once the walk is finished. A walk `Alone` on
    /// its thread also fetches what it may test later (fetch_ahead).
    template <bool Alone, bool Robust, bool AnyHit, class Count>
    [[gnu::always_inline]] bool step(Walk<Robust, AnyHit>& walk, Count& count) const {
        Pending& current = walk.current;
        Pending* const stack = walk.stack;
        int& size = walk.size;
        if (current.count != 0) {
            if constexpr (AnyHit) {
                if (triangles_.template any<Kernel>(walk.kernel_ray, current.child, current.count, walk.ray_tmin,
                                                    walk.best.t, count))
                    return !(walk.found = true);
            } else {
                walk.found |= triangles_.template closest<Kernel>(walk.kernel_ray, current.child, current.count,
                                                                  walk.ray_tmin, walk.best, count);
            }
        } else {
            const WideNode<W>& node = nodes_[current.child];
            count.node();
            if constexpr (Alone && fetch_ahead)
                for (int lane = 0; lane < W; ++lane) fetch(node.child[lane], node.count[lane]);
            Lanes<W> tnear;
            unsigned entered =
                lane_mask<W>(slab_test<Robust, W>(walk.slab_ray, node.boxes, walk.tmin, splat<W>(walk.limit()), tnear));
            if (entered != 0) {
                // As Embree does: one child entered is taken at once, of
                // two the nearer is taken and the other pushed, and only
                // three or more go through a sort.
                current = entered_child<Alone>(node, tnear, entered);
                entered &= entered - 1;
                if (entered == 0) return true;
                Pending other = entered_child<Alone>(node, tnear, entered);
                entered &= entered - 1;
                if constexpr (!AnyHit)
                    if (other.tnear < current.tnear) std::swap(current, other);
                if (entered == 0) {
                    stack[size++] = other;
                    return true;
                }
                // The rest pushed by insertion, the nearest on top, which is
                // taken next.
                const int first = size;
                stack[size++] = other;
                stack[size++] = current;
                for (; entered != 0; entered &= entered - 1) {
                    const Pending p = entered_child<Alone>(node, tnear, entered);
                    int i = size++;
                    if constexpr (!AnyHit)
                        for (; i > first && stack[i - 1].tnear < p.tnear; --i) stack[i] = stack[i - 1];
                    stack[i] = p;
                }
                current = stack[--size];
                return true;
            }
        }
        do {
            if (size == 0) return false;
            current = stack[--size];
        } while (current.tnear > walk.limit());
        // Alone, it was fetched when entered, and is likely still cached.
        if constexpr (!Alone) fetch(current.child, current.count);
        return true;
    }

private:
    /// The traversal is bound by memory latency. Alone, a node of 2 or 4
    /// children fetches them all (a child node, or a leaf's first pack)
    /// before its boxes are tested, a step ahead. An 8-wide node fetches a
    /// child only once entered, while its siblings are sorted: all 8 ahead
    /// would be 32 lines a step, more than it gains (PERFORMANCE.md). In
    /// flight, the other rays' steps hide the latency of what is entered, and
    /// fetching the rest only takes cache from them.
    static constexpr bool fetch_ahead = W <= 4;

    /// The child of the lowest lane set in `entered`.
    template <bool Alone>
    [[gnu::always_inline]] Pending entered_child(const WideNode<W>& node, const Lanes<W>& tnear,
                                                 unsigned entered) const {
        const int lane = std::countr_zero(entered);
        const std::uint32_t child = node.child[lane], count = node.count[lane];
        if constexpr (!(Alone && fetch_ahead)) fetch(child, count);
        return {child, count, tnear[lane]};
    }
    /// A node whole, or a leaf's first pack (and more of the packs or nodes
    /// that follow it): the address is selected, not branched on, since
    /// whether a child is a leaf is what a branch predictor cannot guess.
    [[gnu::always_inline]] void fetch(std::uint32_t child, std::uint32_t count) const {
        const void* start = count != 0 ? static_cast<const void*>(triangles_.pack(child)) : &nodes_[child];
        prefetch_lines(start, std::max(sizeof(WideNode<W>), sizeof(TrianglePack)));
    }

    /// Deepest leaf below wide node `n`; a leaf in the root's slots has depth 1.
    std::size_t depth_of(std::uint32_t n) const {
        if (nodes_.empty()) return 0;
        std::size_t deepest = 0;
        for (int lane = 0; lane < W; ++lane) {
            if (!(nodes_[n].boxes.bound[0][0][lane] <= nodes_[n].boxes.bound[1][0][lane])) continue;  // unused slot
            deepest = std::max(deepest, 1 + (nodes_[n].count[lane] ? 0 : depth_of(nodes_[n].child[lane])));
        }
        return deepest;
    }

    HugeVector<WideNode<W>> nodes_;
    LeafTriangles triangles_;
    TreeMeasures binary_;  ///< of the binary tree it was collapsed from
    bool robust_;
    int in_flight_;
    std::size_t degenerate_;
};

}  // namespace raybench
