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
//
// N counts a leaf's packs of four (the kernel's leaf_block: SahCost::blocks),
// tested at once, not its triangles: against such a test a traversal step
// costs more than Wald & Havran's K_T = 15 to K_I = 20 says, and the default
// K_T is 40 (measured: PERFORMANCE.md).
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <utility>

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

/// A convex polygon in double precision: a triangle clipped by planes.
class ClipPolygon {
public:
    explicit ClipPolygon(const Triangle& tri) : v_{Vec3d(tri.p0), Vec3d(tri.p1), Vec3d(tri.p2)}, n_(3) {}

    /// Keeps the part with lo <= x_A <= hi, where the polygon reaches past
    /// either (Sutherland–Hodgman, one plane at a time).
    template <int A>
    void clip_to_slab(double lo, double hi, bool past_lo, bool past_hi) {
        if (past_lo) clip<A>(lo, true);
        if (past_hi) clip<A>(hi, false);
    }

    /// The bounds of the parts below and above x_A = pos: each vertex on a
    /// side or in the plane, and each edge's crossing of it.
    template <int A>
    std::array<std::pair<Vec3d, Vec3d>, 2> halves(double pos, bool& below, bool& above) const {
        const Vec3d inf{INFINITY, INFINITY, INFINITY};
        std::array<std::pair<Vec3d, Vec3d>, 2> b = {{{inf, -inf}, {inf, -inf}}};
        below = above = false;
        const auto add = [&](int side, const Vec3d& p) {
            b[side].first = min(b[side].first, p);
            b[side].second = max(b[side].second, p);
        };
        for (int i = 0; i < n_; ++i) {
            const Vec3d& p = v_[i];
            const Vec3d& q = v_[i + 1 == n_ ? 0 : i + 1];
            const double pa = coord<A>(p), qa = coord<A>(q);
            if (pa <= pos) add(0, p), below = true;
            if (pa >= pos) add(1, p), above = true;
            if ((pa < pos && qa > pos) || (pa > pos && qa < pos)) {
                const Vec3d x = crossing<A>(p, q, pos);
                add(0, x);
                add(1, x);
            }
        }
        return b;
    }

    bool empty() const { return n_ == 0; }

private:
    template <int A>
    static double coord(const Vec3d& p) {  // not operator[]: that is a chain of selects
        if constexpr (A == 0) return p.x;
        else if constexpr (A == 1) return p.y;
        else return p.z;
    }
    template <int A>
    static Vec3d crossing(const Vec3d& p, const Vec3d& q, double plane) {
        Vec3d x = p + (q - p) * ((plane - coord<A>(p)) / (coord<A>(q) - coord<A>(p)));
        if constexpr (A == 0) x.x = plane;
        else if constexpr (A == 1) x.y = plane;
        else x.z = plane;
        return x;
    }
    template <int A>
    void clip(double plane, bool keep_above) {
        Vec3d next[9];
        int m = 0;
        for (int i = 0; i < n_; ++i) {
            const Vec3d& p = v_[i];
            const Vec3d& q = v_[i + 1 == n_ ? 0 : i + 1];
            const bool p_in = keep_above ? coord<A>(p) >= plane : coord<A>(p) <= plane;
            const bool q_in = keep_above ? coord<A>(q) >= plane : coord<A>(q) <= plane;
            if (p_in) next[m++] = p;
            if (p_in != q_in) next[m++] = crossing<A>(p, q, plane);
        }
        std::copy(next, next + m, v_);
        n_ = m;
    }

    Vec3d v_[9];  ///< a triangle cut by six planes has at most nine corners
    int n_;
};

/// Bounds of the parts of `tri` below and above the plane x_axis = pos
/// inside `cell` (an AABB is empty where they do not meet): the triangle
/// clipped by the cell's faces it reaches past and split by the plane
/// (Sutherland–Hodgman) in double precision, rounded outwards to float and
/// kept inside each side's cell. One clip serves both sides.
template <int A>
std::array<AABB, 2> clipped_halves(const Triangle& tri, const AABB& cell, float pos) {
    const AABB b = tri.bounds();
    ClipPolygon poly(tri);
    poly.clip_to_slab<0>(cell.lo.x, cell.hi.x, b.lo.x < cell.lo.x, b.hi.x > cell.hi.x);
    poly.clip_to_slab<1>(cell.lo.y, cell.hi.y, b.lo.y < cell.lo.y, b.hi.y > cell.hi.y);
    poly.clip_to_slab<2>(cell.lo.z, cell.hi.z, b.lo.z < cell.lo.z, b.hi.z > cell.hi.z);
    std::array<AABB, 2> out;
    if (poly.empty()) return out;
    bool meets[2];
    const std::array<std::pair<Vec3d, Vec3d>, 2> parts = poly.halves<A>(pos, meets[0], meets[1]);
    for (int side = 0; side < 2; ++side) {
        if (!meets[side]) continue;
        AABB side_cell = cell;
        (side == 0 ? side_cell.hi : side_cell.lo)[A] = pos;
        for (int a = 0; a < 3; ++a) {
            out[side].lo[a] = std::max(round_down(parts[side].first[a]), side_cell.lo[a]);
            out[side].hi[a] = std::min(round_up(parts[side].second[a]), side_cell.hi[a]);
        }
    }
    return out;
}

inline std::array<AABB, 2> clipped_halves(const Triangle& tri, const AABB& cell, int axis, float pos) {
    return axis == 0 ? clipped_halves<0>(tri, cell, pos)
           : axis == 1 ? clipped_halves<1>(tri, cell, pos)
                       : clipped_halves<2>(tri, cell, pos);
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
    double blocks(std::size_t n) const { return blocks_of(n, params_.block - 1, block_shift_); }
    double leaf(std::size_t n) const { return params_.intersection_cost * blocks(n); }

private:
    /// n / 2^shift rounded up (round = 2^shift - 1), converted from a
    /// signed integer: from an unsigned 64-bit one x86 takes a branch and
    /// several instructions.
    static double blocks_of(std::size_t n, std::size_t round, int shift) {
        return double(std::int64_t((n + round) >> shift));
    }

public:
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
                const double c = traversal_ + intersection_ * (p_left * blocks(nl) + p_right * blocks(nr));
                return (nl == 0 || nr == 0) ? empty_factor_ * c : c;
            };
            const double with_left = cost(n_left + planar, n_right);
            const double with_right = planar == 0 ? with_left : cost(n_left, n_right + planar);
            const Side side = with_left < with_right ? Side::left : Side::right;
            const double c = std::min(with_left, with_right);
            if (c < best.cost || (c == best.cost && pos < best.pos)) best = {c, axis, pos, side};
        }

    private:
        friend class SahCost;
        // The costs copied in: offer runs for every candidate, and reading
        // them through the parameters costs two loads each.
        CellPrices(const SahCost& cost, const AABB& cell)
            : traversal_(cost.params_.traversal_cost),
              intersection_(cost.params_.intersection_cost),
              empty_factor_(cost.params_.empty_factor),
              block_round_(cost.params_.block - 1),
              block_shift_(cost.block_shift_) {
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
        double blocks(std::size_t n) const { return blocks_of(n, block_round_, block_shift_); }
        double traversal_, intersection_, empty_factor_;
        std::size_t block_round_;
        int block_shift_;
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
