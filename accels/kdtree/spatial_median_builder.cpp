// Top-down kd-tree builds with a fixed rule for the split plane, always on
// the longest axis of the cell:
//   spatial  the middle of the cell;
//   median   the object median: the k-th smallest (k = n/2) triangle centre
//            in the order (coordinate, triangle index), found by
//            std::nth_element;
//   mom      the same element found by median-of-medians selection.
// A triangle's centre is the centre of its bounding box clipped to the cell,
// so the plane always lies in the cell. The order is total, so median and mom
// pick the same plane and build identical trees.
//
// A triangle goes below when its box reaches the plane from below (lo <= s)
// and above when it reaches it from above (hi >= s): one touching or lying
// in the plane goes to both sides, so a ray through any point of the plane
// finds it whichever cell the traversal assigns that point to.
#include <algorithm>

#include "accels/kdtree/builder.h"
#include "accels/kdtree/median_of_medians.h"

namespace raybench {
namespace {

class SpatialMedianBuilder {
public:
    SpatialMedianBuilder(const Mesh& mesh, const KdBuildParams& params) : params_(params) {
        const std::vector<std::uint32_t> prims = mesh.hittable_triangles();
        bounds_.resize(mesh.size());
        for (std::uint32_t p : prims) bounds_[p] = mesh.triangle(p).bounds();
        root_ = hittable_bounds(mesh, prims);
        max_depth_ = max_depth_for(params, prims.size());
        build(prims, root_, 0);
    }

    KdTreeData finish() && { return std::move(writer_).finish(root_); }

private:
    struct Key {
        float centre;
        std::uint32_t prim;
        bool operator<(const Key& b) const { return centre < b.centre || (centre == b.centre && prim < b.prim); }
    };

    void build(std::vector<std::uint32_t> prims, const AABB& cell, int depth) {
        const std::size_t n = prims.size();
        if (n <= params_.leaf_size || depth >= max_depth_) return writer_.leaf(prims);
        const int axis = max_axis(cell.extent());
        const float split = split_position(prims, cell, axis);
        // A plane on the cell's face would leave one child the whole cell.
        if (!(split > cell.lo[axis] && split < cell.hi[axis])) return writer_.leaf(prims);

        std::vector<std::uint32_t> below, above;
        for (std::uint32_t p : prims) {
            if (bounds_[p].lo[axis] <= split) below.push_back(p);
            if (bounds_[p].hi[axis] >= split) above.push_back(p);
        }
        // Once most triangles straddle the plane the cell is smaller than its
        // triangles: splitting on would only copy them (without this guard the
        // object median reaches the depth bound with ~100 copies of each).
        if (2 * (below.size() + above.size()) > 3 * n) return writer_.leaf(prims);
        prims = {};

        AABB below_cell = cell, above_cell = cell;
        below_cell.hi[axis] = above_cell.lo[axis] = split;
        const std::uint32_t node = writer_.inner(axis, split);
        build(std::move(below), below_cell, depth + 1);
        writer_.start_above(node);
        build(std::move(above), above_cell, depth + 1);
    }

    float split_position(const std::vector<std::uint32_t>& prims, const AABB& cell, int axis) {
        if (params_.split == KdSplit::spatial) return cell.center()[axis];
        keys_.clear();
        for (std::uint32_t p : prims) {
            const float lo = std::max(bounds_[p].lo[axis], cell.lo[axis]);
            const float hi = std::min(bounds_[p].hi[axis], cell.hi[axis]);
            keys_.push_back({lo + (hi - lo) * 0.5f, p});
        }
        const auto nth = keys_.begin() + std::ptrdiff_t(keys_.size() / 2);
        if (params_.split == KdSplit::mom)
            median_of_medians_select(keys_.begin(), nth, keys_.end(), std::less<>());
        else
            std::nth_element(keys_.begin(), nth, keys_.end());
        return nth->centre;
    }

    const KdBuildParams& params_;
    std::vector<AABB> bounds_;  ///< by mesh index
    std::vector<Key> keys_;     ///< scratch for the median
    AABB root_;
    int max_depth_ = 0;
    KdTreeWriter writer_;
};

}  // namespace

KdTreeData build_spatial_median(const Mesh& mesh, const KdBuildParams& params) {
    return SpatialMedianBuilder(mesh, params).finish();
}

}  // namespace raybench
