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
//
// The recursion and its parallel build: top_down.h.
#include <algorithm>

#include "accels/kdtree/builder.h"
#include "accels/kdtree/median_of_medians.h"
#include "accels/kdtree/top_down.h"

namespace raybench {
namespace {

class SpatialMedianSplitter {
public:
    using Cell = std::vector<std::uint32_t>;  ///< mesh indices
    struct Key {
        float centre;
        std::uint32_t prim;
        bool operator<(const Key& b) const { return centre < b.centre || (centre == b.centre && prim < b.prim); }
    };
    using Scratch = std::vector<Key>;  ///< for the median

    SpatialMedianSplitter(const Mesh& mesh, std::span<const std::uint32_t> prims, const KdBuildParams& params)
        : params_(params), bounds_(mesh.size()) {
        for (std::uint32_t p : prims) bounds_[p] = mesh.triangle(p).bounds();
    }

    Scratch scratch() const { return {}; }
    std::size_t size(const Cell& prims) const { return prims.size(); }
    void leaf(const Cell& prims, Scratch&, KdTreeWriter& out) const { out.leaf(prims); }

    bool split(const Cell& prims, const AABB& cell, KdChildren<Cell>& c, Scratch& keys) const {
        const std::size_t n = prims.size();
        if (n <= params_.leaf_size) return false;
        const int axis = max_axis(cell.extent());
        const float split = split_position(prims, cell, axis, keys);
        // A plane on the cell's face would leave one child the whole cell.
        if (!(split > cell.lo[axis] && split < cell.hi[axis])) return false;

        c.axis = axis;
        c.pos = split;
        c.below.clear();
        c.above.clear();
        for (std::uint32_t p : prims) {
            if (bounds_[p].lo[axis] <= split) c.below.push_back(p);
            if (bounds_[p].hi[axis] >= split) c.above.push_back(p);
        }
        // Once most triangles straddle the plane the cell is smaller than its
        // triangles: splitting on would only copy them (without this guard the
        // object median reaches the depth bound with ~100 copies of each).
        return 2 * (c.below.size() + c.above.size()) <= 3 * n;
    }

private:
    float split_position(const Cell& prims, const AABB& cell, int axis, std::vector<Key>& keys) const {
        if (params_.split == KdSplit::spatial) return cell.center()[axis];
        keys.clear();
        for (std::uint32_t p : prims) {
            const float lo = std::max(bounds_[p].lo[axis], cell.lo[axis]);
            const float hi = std::min(bounds_[p].hi[axis], cell.hi[axis]);
            keys.push_back({lo + (hi - lo) * 0.5f, p});
        }
        const auto nth = keys.begin() + std::ptrdiff_t(keys.size() / 2);
        if (params_.split == KdSplit::mom)
            median_of_medians_select(keys.begin(), nth, keys.end(), std::less<>());
        else
            std::nth_element(keys.begin(), nth, keys.end());
        return nth->centre;
    }

    const KdBuildParams& params_;
    std::vector<AABB> bounds_;  ///< by mesh index
};

}  // namespace

KdTreeData build_spatial_median(const Mesh& mesh, const KdBuildParams& params) {
    std::vector<std::uint32_t> prims = mesh.hittable_triangles();
    const AABB root = hittable_bounds(mesh, prims);
    SpatialMedianSplitter splitter(mesh, prims, params);
    return build_kd_top_down(splitter, params, std::move(prims), root);
}

}  // namespace raybench
