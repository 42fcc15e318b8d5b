// The builders' input, the dispatch over the builders, and the measures
// every BVH reports of its tree.
#include "accels/bvh/builder.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "accels/core/mesh.h"

namespace raybench {

std::vector<PrimRef> prim_refs(const Mesh& mesh) {
    const std::vector<std::uint32_t> ids = mesh.hittable_triangles();
    std::vector<PrimRef> refs(ids.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, ids.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) refs[i] = {mesh.triangle(ids[i]).bounds(), ids[i]};
    });
    return refs;
}

BuiltTree build_bvh(BvhSplit split, std::vector<PrimRef> refs, const BuildParams& params) {
    switch (split) {
        case BvhSplit::median: return build_median_bvh(std::move(refs), params);
        case BvhSplit::sah_sweep: return build_sweep_sah_bvh(std::move(refs), params);
        case BvhSplit::sah_binned: break;
    }
    return build_binned_sah_bvh(std::move(refs), params);
}

TreeMeasures measure(std::span<const BvhNode> nodes) {
    TreeMeasures m;
    if (nodes.empty()) return m;
    const double root_area = nodes[0].bounds.half_area();
    const auto walk = [&](auto& self, std::uint32_t i, std::size_t depth) -> void {
        const BvhNode& n = nodes[i];
        ++m.nodes;
        m.max_depth = std::max(m.max_depth, depth);
        const double relative_area = root_area > 0 ? double(n.bounds.half_area()) / root_area : 0.0;
        if (n.is_leaf()) {
            ++m.leaves;
            m.sah_cost += relative_area * sah_intersection_cost * double(n.count);
            return;
        }
        m.sah_cost += relative_area * sah_traversal_cost;
        self(self, n.index, depth + 1);
        self(self, n.index + 1, depth + 1);
    };
    walk(walk, 0, 0);
    return m;
}

}  // namespace raybench
