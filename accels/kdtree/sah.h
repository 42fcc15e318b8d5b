#pragma once
// What the two SAH builders (the exact event sweep and the binned one) share,
// so that they differ only in which planes they try: perfect splits (the
// bounds of a triangle's part inside a cell), the cost of a split, and the
// choice among equal costs.
//
// Cost of a split (Wald & Havran 2006, section 4.1, their equation 5):
//   C(p) = lambda(p) (K_T + K_I (P_L N_L + P_R N_R)),  P = SA(child) / SA(cell),
// lambda = `empty` when one side holds no triangle, else 1. Triangles lying in
// the plane go to the side that gives the lower cost. A cell becomes a leaf
// when no plane costs less than K_I N, or at the depth bound. Planes on the
// cell's faces are not candidates (they would cut off a flat empty slab
// forever, each time earning the empty bonus).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "accels/kdtree/kdtree.h"

namespace raybench {

enum class Side : std::uint8_t { both, left, right };

inline float round_down(double x) {
    const float f = float(x);
    return double(f) > x ? std::nextafter(f, -INFINITY) : f;
}
inline float round_up(double x) {
    const float f = float(x);
    return double(f) < x ? std::nextafter(f, INFINITY) : f;
}

/// Bounds of the part of `tri` inside `cell` (empty when they do not meet):
/// the triangle clipped by the cell's six planes (Sutherland–Hodgman) in
/// double precision, rounded outwards to float and kept inside the cell.
inline AABB clipped_bounds(const Triangle& tri, const AABB& cell) {
    const AABB b = tri.bounds();
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && b.lo[a] >= cell.lo[a] && b.hi[a] <= cell.hi[a];
    if (inside) return b;

    Vec3d poly[9] = {Vec3d(tri.p0), Vec3d(tri.p1), Vec3d(tri.p2)}, next[9];
    int n = 3;
    for (int a = 0; a < 3 && n > 0; ++a) {
        for (int side = 0; side < 2 && n > 0; ++side) {
            const double plane = side == 0 ? cell.lo[a] : cell.hi[a];
            // A plane the whole triangle is inside leaves the polygon as it is.
            if (side == 0 ? b.lo[a] >= cell.lo[a] : b.hi[a] <= cell.hi[a]) continue;
            const auto in = [&](const Vec3d& p) { return side == 0 ? p[a] >= plane : p[a] <= plane; };
            int m = 0;
            for (int i = 0; i < n; ++i) {
                const Vec3d& p = poly[i];
                const Vec3d& q = poly[(i + 1) % n];
                if (in(p)) next[m++] = p;
                if (in(p) != in(q)) {
                    Vec3d x = p + (q - p) * ((plane - p[a]) / (q[a] - p[a]));
                    x[a] = plane;
                    next[m++] = x;
                }
            }
            std::copy(next, next + m, poly);
            n = m;
        }
    }
    AABB out;
    if (n == 0) return out;
    Vec3d lo = poly[0], hi = poly[0];
    for (int i = 1; i < n; ++i) lo = min(lo, poly[i]), hi = max(hi, poly[i]);
    for (int a = 0; a < 3; ++a) {
        out.lo[a] = std::max(round_down(lo[a]), cell.lo[a]);
        out.hi[a] = std::min(round_up(hi[a]), cell.hi[a]);
    }
    return out;
}

struct Plane {
    double cost = INFINITY;
    int axis = 0;
    float pos = 0;
    Side planar_side = Side::left;
};

/// The cost model above for one build's parameters.
class SahCost {
public:
    explicit SahCost(const KdBuildParams& params) : params_(params), block_shift_(std::countr_zero(params.block)) {
        if (!std::has_single_bit(params.block)) throw std::invalid_argument("kd-tree: the leaf block is no power of two");
    }

    /// What testing n triangles costs, in triangle tests (KdBuildParams::block):
    /// n / block rounded up.
    double blocks(std::size_t n) const { return double((n + params_.block - 1) >> block_shift_); }
    double leaf(std::size_t n) const { return params_.intersection_cost * blocks(n); }

    /// The prices of the planes through one cell.
    class CellPrices {
    public:
        /// Prices the plane at `pos` on `axis` with `n_left` triangles only
        /// below it, `n_right` only above and `planar` lying in it, and keeps
        /// it in `best` if it is cheaper. Of equal costs the lowest position
        /// wins, in whatever order an axis' planes come, so a builder that
        /// offers the axes in turn keeps the lowest (cost, position, axis).
        void offer(int axis, float pos, std::size_t n_left, std::size_t n_right, std::size_t planar,
                   Plane& best) const {
            if (!(pos > lo_[axis] && pos < hi_[axis])) return;
            // A child's half area is linear in its extent along the axis.
            const double p_left = (across_[axis] + along_[axis] * (double(pos) - lo_[axis])) * inv_area_;
            const double p_right = (across_[axis] + along_[axis] * (double(hi_[axis]) - pos)) * inv_area_;
            const auto cost = [&](std::size_t nl, std::size_t nr) {
                const double c = cost_.params_.traversal_cost +
                                 cost_.params_.intersection_cost * (p_left * cost_.blocks(nl) + p_right * cost_.blocks(nr));
                return (nl == 0 || nr == 0) ? cost_.params_.empty_factor * c : c;
            };
            const double with_left = cost(n_left + planar, n_right);
            const double with_right = planar == 0 ? with_left : cost(n_left, n_right + planar);
            const Side side = with_left < with_right ? Side::left : Side::right;
            const double c = std::min(with_left, with_right);
            if (c < best.cost || (c == best.cost && pos < best.pos)) best = {c, axis, pos, side};
        }

    private:
        friend class SahCost;
        CellPrices(const SahCost& cost, const AABB& cell) : cost_(cost) {
            const Vec3d e = Vec3d(cell.extent());
            for (int a = 0; a < 3; ++a) {
                lo_[a] = cell.lo[a];
                hi_[a] = cell.hi[a];
                const double b = e[(a + 1) % 3], c = e[(a + 2) % 3];
                across_[a] = b * c;
                along_[a] = b + c;
            }
            inv_area_ = 1 / (e.x * e.y + e.y * e.z + e.z * e.x);
        }
        const SahCost& cost_;
        float lo_[3], hi_[3];          ///< the cell's
        double across_[3], along_[3];  ///< per axis: a child's half area is across + along * its extent
        double inv_area_;
    };
    /// For a cell of positive area.
    CellPrices prices(const AABB& cell) const { return CellPrices(*this, cell); }

private:
    const KdBuildParams& params_;
    int block_shift_;
};

}  // namespace raybench
