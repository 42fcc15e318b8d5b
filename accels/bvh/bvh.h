#pragma once
// The binary BVH over a mesh, templated on the triangle kernel: ordered,
// stack-based traversal with the nearer child first and pruning by the
// current closest hit.
#include <span>
#include <utility>

#include "bvh/builder.h"
#include "bvh/huge_page_allocator.h"
#include "bvh/bvh_spec.h"
#include "bvh/leaf_triangles.h"
#include "bvh/queries.h"
#include "bvh/slab_test.h"
#include "bvh/top_down.h"
#include "core/stats.h"

namespace raybench {

template <class Kernel>
class Bvh {
public:
    Bvh(const Mesh& mesh, const Spec& spec) : robust_(bvh_robust(spec)), degenerate_(mesh.degenerate_count()) {
        BuiltTree tree = build_bvh(bvh_split(spec), prim_refs(mesh), bvh_build_params(spec));
        nodes_.assign(tree.nodes.begin(), tree.nodes.end());
        triangles_ = LeafTriangles(mesh, tree.order);
    }

    template <class Count>
    Hit closest(const Ray& ray, Count& count) const {
        return BvhQueries::closest(*this, robust_, ray, count);
    }

    template <class Count>
    bool any(const Ray& ray, Count& count) const {
        return BvhQueries::any(*this, robust_, ray, count);
    }

    BuildStats stats() const {
        BuildStats s;
        s.memory_bytes = nodes_.size() * sizeof(BvhNode);
        s.geometry_bytes = triangles_.bytes();
        const TreeMeasures m = measure(nodes_);
        s.nodes = m.nodes;
        s.leaves = m.leaves;
        s.max_depth = m.max_depth;
        s.triangle_references = triangles_.size();
        s.degenerate_triangles = degenerate_;
        s.sah_cost = m.sah_cost;
        return s;
    }

    std::span<const BvhNode> nodes() const { return nodes_; }
    const LeafTriangles& triangles() const { return triangles_; }

private:
    friend struct BvhQueries;
    /// Closest hit (AnyHit = false: `best` is updated, best.t bounds the
    /// search) or any hit (returns at the first one). Ties stay correct
    /// because a node is pruned only when it starts strictly beyond best.t.
    template <bool Robust, bool AnyHit, class Count>
    bool traverse(const Ray& ray, Hit& best, Count& count) const {
        if (nodes_.empty()) return false;
        const SlabRay slab_ray(ray);
        const typename Kernel::RayData kernel_ray = Kernel::prepare(ray);
        float tnear;
        if (!slab_test<Robust>(slab_ray, box_lanes(nodes_[0].bounds), ray.tmin, best.t, tnear)) return false;

        struct Pending {
            std::uint32_t node;
            float tnear;
        };
        Pending stack[bvh_build::max_tree_depth];
        int size = 0;
        std::uint32_t current = 0;
        bool found = false;
        for (;;) {
            const BvhNode& node = nodes_[current];
            count.node();
            if (!node.is_leaf()) {
                // Both children's slabs first, then the order.
                // Both children lie in one cache line (node.h).
                std::uint32_t near = node.index, far = node.index + 1;
                // The tree is latency bound: start fetching the children's
                // children (one line per pair) or their triangles while the
                // boxes are tested.
                for (const std::uint32_t child : {near, far}) {
                    const BvhNode& c = nodes_[child];
                    c.is_leaf() ? triangles_.prefetch(c.index, c.count) : prefetch_lines(&nodes_[c.index], 2 * sizeof(BvhNode));
                }
                float t_near, t_far;
                const bool hit_near = slab_test<Robust>(slab_ray, box_lanes(nodes_[near].bounds), ray.tmin, best.t, t_near);
                const bool hit_far = slab_test<Robust>(slab_ray, box_lanes(nodes_[far].bounds), ray.tmin, best.t, t_far);
                if (hit_near && hit_far) {
                    if (t_far < t_near) std::swap(near, far), std::swap(t_near, t_far);
                    stack[size++] = {far, t_far};
                    current = near;
                    continue;
                }
                if (hit_near || hit_far) {
                    current = hit_near ? near : far;
                    continue;
                }
            } else {
                const TriangleRange leaf = triangles_.range(node.index, node.count);
                if constexpr (AnyHit) {
                    if (any_in<Kernel>(kernel_ray, leaf, ray.tmin, ray.tmax, count)) return true;
                } else {
                    found |= closest_in<Kernel>(kernel_ray, leaf, ray.tmin, best, count);
                }
            }
            do {
                if (size == 0) return found;
                --size;
            } while (stack[size].tnear > best.t);
            current = stack[size].node;
        }
    }

    HugeVector<BvhNode> nodes_;
    LeafTriangles triangles_;
    bool robust_;
    std::size_t degenerate_;
};

}  // namespace raybench
