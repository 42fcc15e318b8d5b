#pragma once
// Akenine-Möller 2001, "Fast 3D Triangle-Box Overlap Testing": a triangle and
// an axis-aligned box are disjoint exactly when their projections onto one of
// 13 axes are disjoint (separating axis theorem for two convex polytopes):
//   the 3 box face normals e_x, e_y, e_z,
//   the triangle normal n = f0 x f1,
//   the 9 cross products e_i x f_j of a box axis and a triangle edge.
// With the box centred at the origin (half extents h), the box projects onto
// an axis a as [-r, r] with r = h . |a|, and the triangle as [min_k a.v_k,
// max_k a.v_k]. Touching counts as overlapping (the closed sets intersect).
//
// Evaluated in double: the grid builder calls it with float coordinates, whose
// differences and products of two are then exact, so the test decides on the
// geometry and not on rounding (the builder adds its own safety margin).
#include <algorithm>

#include "accels/core/aabb.h"
#include "accels/core/vec.h"

namespace raybench {

namespace detail {
/// Whether `axis` separates the triangle `v` from the origin-centred box of
/// half extents `h`. A zero axis (an edge parallel to a box axis) separates
/// nothing: both projections are then the single point 0.
inline bool separates(const Vec3d& axis, const Vec3d v[3], const Vec3d& h) {
    const double p0 = dot(axis, v[0]), p1 = dot(axis, v[1]), p2 = dot(axis, v[2]);
    const double r = dot(h, abs(axis));
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}
}  // namespace detail

/// Whether the closed triangle (a, b, c) and the closed box overlap.
inline bool triangle_box_overlap(const Vec3d& a, const Vec3d& b, const Vec3d& c, const AABBT<double>& box) {
    const Vec3d center = box.center();
    const Vec3d h = box.extent() * 0.5;
    const Vec3d v[3] = {a - center, b - center, c - center};
    const Vec3d f[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    const Vec3d e[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (const Vec3d& ei : e)
        if (detail::separates(ei, v, h)) return false;
    if (detail::separates(cross(f[0], f[1]), v, h)) return false;
    for (const Vec3d& ei : e)
        for (const Vec3d& fj : f)
            if (detail::separates(cross(ei, fj), v, h)) return false;
    return true;
}

}  // namespace raybench
