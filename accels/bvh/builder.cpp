// Dispatch over the builders, and the measures every BVH reports of its tree.
#include "bvh/builder.h"

namespace raybench {

BuiltTree build_bvh(BvhSplit split, std::vector<PrimRef> refs, const BuildParams& params) {
    switch (split) {
        case BvhSplit::median: return build_median_bvh(std::move(refs), params);
        case BvhSplit::sah_sweep: return build_sweep_sah_bvh(std::move(refs), params);
        case BvhSplit::sah_binned: break;
    }
    return build_binned_sah_bvh(std::move(refs), params);
}

double sah_cost(std::span<const BvhNode> nodes) {
    if (nodes.empty() || !(nodes[0].bounds.half_area() > 0)) return 0;
    const double root_area = nodes[0].bounds.half_area();
    double cost = 0;
    for (const BvhNode& n : nodes) {
        const double relative_area = double(n.bounds.half_area()) / root_area;
        cost += relative_area * (n.is_leaf() ? sah_intersection_cost * double(n.count) : sah_traversal_cost);
    }
    return cost;
}

std::size_t max_depth(std::span<const BvhNode> nodes) {
    if (nodes.empty()) return 0;
    // Depth first: walking the array in order, a right child is reached after
    // its parent, so a per-node depth fills in one pass.
    std::vector<std::size_t> depth(nodes.size(), 0);
    std::size_t deepest = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        deepest = std::max(deepest, depth[i]);
        if (!nodes[i].is_leaf()) depth[i + 1] = depth[nodes[i].index] = depth[i] + 1;
    }
    return deepest;
}

}  // namespace raybench
