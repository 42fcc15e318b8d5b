#pragma once
// The Möller–Trumbore test in float (kernels/moller_trumbore.h) on the four
// triangles of a pack at once: operation for operation what the scalar kernel
// computes, in the same order, so a lane's t, u, v are bit-identical to
// MollerTrumboreFloat's on that triangle.
#include "accels/kernels/moller_trumbore.h"
#include "accels/leaves/lanes.h"
#include "accels/leaves/triangle_pack.h"

namespace raybench {

/// MollerTrumboreFloat::intersect on the four triangles of `p`, lane-wise.
[[gnu::always_inline]] inline PackHits intersect(const MollerTrumboreFloat::RayData& r, const TrianglePack& p,
                                                 float tmin, float tmax) {
    using L = TrianglePack::L;
    using V = L[3];
    const auto cross = [](const V& a, const V& b, V& out) {
        out[0] = a[1] * b[2] - a[2] * b[1];
        out[1] = a[2] * b[0] - a[0] * b[2];
        out[2] = a[0] * b[1] - a[1] * b[0];
    };
    const auto dot = [](const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };

    const V& p0 = p.vertex[0];
    V e1, e2, dir, c;
    for (int a = 0; a < 3; ++a) {
        e1[a] = p.vertex[1][a] - p0[a];
        e2[a] = p.vertex[2][a] - p0[a];
        dir[a] = splat<4>(r.dir[a]);
        c[a] = p0[a] - splat<4>(r.org[a]);
    }
    V ng, rr;
    cross(e1, e2, ng);
    const L den = dot(dir, ng);
    const L inv_den = splat<4>(1.0f) / den;  // den == 0 lanes give inf or NaN: masked below
    cross(c, dir, rr);
    PackHits h;
    h.u = dot(rr, e2) * inv_den;
    h.v = -dot(rr, e1) * inv_den;
    h.t = dot(c, ng) * inv_den;
    // The scalar kernel's conditions, each false on a NaN.
    const auto hit = (den != 0) & (h.u >= 0) & (h.u <= 1) & (h.v >= 0) & (h.u + h.v <= 1) &
                     (h.t >= splat<4>(tmin)) & (h.t <= splat<4>(tmax));
    h.mask = lane_mask<4>(hit);
    return h;
}

}  // namespace raybench
