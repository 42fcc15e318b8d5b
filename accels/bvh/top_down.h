#pragma once
// The top-down recursion every BVH builder shares: it emits sibling pairs
// depth first (the layout of builder.h), decides leaves, and asks a Splitter
// only where to cut a node.
//
// A Splitter, over the PrimRef array the builder partitions, provides
//   std::optional<std::uint32_t> split(begin, end, const NodeBounds&, bool may_stop);
//     partitions refs[begin, end) and returns the cut (begin < cut < end), or
//     nullopt: a leaf is cheaper (only when may_stop) or no cut exists;
//   std::uint32_t median(begin, end, const NodeBounds&);
//     the object median cut on the longest centroid axis.
#include <algorithm>
#include <optional>
#include <span>
#include <vector>

#include "accels/bvh/builder.h"

namespace raybench::bvh_build {

/// Beyond this depth a builder takes object medians only, which at most halve
/// a node: a tree over fewer than 2^32 triangles is then at most 64 deep, the
/// size of the traversal stack.
inline constexpr int max_cost_driven_depth = 32;
inline constexpr int max_tree_depth = max_cost_driven_depth + 32;

struct NodeBounds {
    AABB bounds;     ///< of the primitives
    AABB centroids;  ///< of their centroids
};

inline NodeBounds bounds_of(std::span<const PrimRef> refs) {
    NodeBounds b;
    for (const PrimRef& r : refs) {
        b.bounds.extend(r.bounds);
        b.centroids.extend(Vec3f{r.centroid(0), r.centroid(1), r.centroid(2)});
    }
    return b;
}

/// Object median of refs[begin, end) on the longest axis of its centroid
/// bounds: the lower half by centroid goes left.
inline std::uint32_t median_partition(std::span<PrimRef> refs, std::uint32_t begin, std::uint32_t end,
                                      const NodeBounds& b) {
    const int axis = max_axis(b.centroids.extent());
    const std::uint32_t mid = begin + (end - begin) / 2;
    std::nth_element(refs.begin() + begin, refs.begin() + mid, refs.begin() + end,
                     [axis](const PrimRef& x, const PrimRef& y) { return x.centroid(axis) < y.centroid(axis); });
    return mid;
}

template <class Splitter>
class TopDownBuilder {
public:
    TopDownBuilder(std::vector<PrimRef>& refs, const BuildParams& params, Splitter& splitter)
        : refs_(refs), params_(params), splitter_(splitter) {}

    BuiltTree run() {
        BuiltTree tree;
        if (refs_.empty()) return tree;
        nodes_.reserve(2 * refs_.size());
        nodes_.emplace_back();
        build(0, 0, std::uint32_t(refs_.size()), 0);
        tree.nodes = std::vector<BvhNode>(nodes_.begin(), nodes_.end());  // exact size, not the reserve
        tree.order.reserve(refs_.size());
        for (const PrimRef& r : refs_) tree.order.push_back(r.id);
        return tree;
    }

private:
    /// Fills node `index` (already allocated) with refs[begin, end).
    void build(std::uint32_t index, std::uint32_t begin, std::uint32_t end, int depth) {
        const NodeBounds b = bounds_of(std::span<const PrimRef>(refs_).subspan(begin, end - begin));
        nodes_[index].bounds = b.bounds;

        const std::uint32_t count = end - begin;
        std::optional<std::uint32_t> cut;
        if (count > 1) {
            const bool may_stop = count <= params_.max_leaf;
            if (depth < max_cost_driven_depth) cut = splitter_.split(begin, end, b, may_stop);
            if (!cut && !may_stop) cut = splitter_.median(begin, end, b);
        }
        if (!cut) {
            nodes_[index].index = begin;
            nodes_[index].count = count;
            return;
        }
        if (nodes_.size() % 2 != 0) nodes_.emplace_back();  // only after the root: the unused slot 1
        const std::uint32_t first = std::uint32_t(nodes_.size());
        nodes_.resize(first + 2);
        nodes_[index].index = first;
        build(first, begin, *cut, depth + 1);
        build(first + 1, *cut, end, depth + 1);
    }

    std::vector<PrimRef>& refs_;
    const BuildParams& params_;
    Splitter& splitter_;
    std::vector<BvhNode> nodes_;
};

template <class Splitter>
BuiltTree build_top_down(std::vector<PrimRef>& refs, const BuildParams& params, Splitter& splitter) {
    return TopDownBuilder<Splitter>(refs, params, splitter).run();
}

/// What a leaf of `count` primitives costs to test, in units of
/// sah_intersection_cost: its blocks (BuildParams::block).
inline float leaf_blocks(std::uint32_t count, std::uint32_t block) { return float((count + block - 1) / block); }

/// The SAH cost of cutting a node of half-area `node_area` into two sides
/// given as sum(half-area * blocks), against making it a leaf of `blocks`.
inline bool leaf_is_cheaper(float node_area, float split_area_blocks, float blocks) {
    const float split_cost = sah_traversal_cost + sah_intersection_cost * split_area_blocks / node_area;
    return !(node_area > 0) || blocks * sah_intersection_cost <= split_cost;
}

}  // namespace raybench::bvh_build
