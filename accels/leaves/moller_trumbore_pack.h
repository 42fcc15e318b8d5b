#pragma once
// The Möller–Trumbore test (kernels/moller_trumbore.h) on the triangles of a
// pack (or of two: PackRun) at once, in float or double: operation for
// operation what the scalar kernel computes, in the same order and precision
// (a pack's floats widened to double as the scalar kernel widens a
// triangle's), so a lane's t, u, v are bit-identical to
// MollerTrumbore<Real>'s on that triangle.
#include "accels/kernels/moller_trumbore.h"
#include "accels/leaves/lanes.h"
#include "accels/leaves/triangle_pack.h"

namespace raybench {

namespace moller_trumbore_pack {

template <class Real, int Packs>
[[gnu::always_inline]] inline LaneHits<PackRun<Packs>::lanes> intersect(const typename MollerTrumbore<Real>::RayData& r,
                                                                        const PackRun<Packs>& run, float tmin,
                                                                        float tmax) {
    constexpr int W = PackRun<Packs>::lanes;
    using L = Lanes<W, Real>;
    using V = L[3];
    const auto cross = [](const V& a, const V& b, V& out) {
        out[0] = a[1] * b[2] - a[2] * b[1];
        out[1] = a[2] * b[0] - a[0] * b[2];
        out[2] = a[0] * b[1] - a[1] * b[0];
    };
    const auto dot = [](const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };

    V p0, e1, e2, dir, c;
    for (int a = 0; a < 3; ++a) {
        p0[a] = widen<Real>(run.vertex(0, a));
        e1[a] = widen<Real>(run.vertex(1, a)) - p0[a];
        e2[a] = widen<Real>(run.vertex(2, a)) - p0[a];
        dir[a] = splat<W, Real>(r.dir[a]);
        c[a] = p0[a] - splat<W, Real>(r.org[a]);
    }
    V ng, rr;
    cross(e1, e2, ng);
    const L den = dot(dir, ng);
    const L inv_den = splat<W, Real>(1) / den;  // den == 0 lanes give inf or NaN: masked below
    cross(c, dir, rr);
    const L u = dot(rr, e2) * inv_den;
    const L v = -dot(rr, e1) * inv_den;
    LaneHits<W> h;
    h.t = to_float(dot(c, ng) * inv_den);  // the range test is on the reported float t, as in the scalar kernel
    h.u = to_float(u);
    h.v = to_float(v);
    // The scalar kernel's conditions, each false on a NaN.
    const auto inside = (den != 0) & (u >= 0) & (u <= 1) & (v >= 0) & (u + v <= 1);
    const auto in_range = (h.t >= splat<W>(tmin)) & (h.t <= splat<W>(tmax));
    // `inside` has lanes of Real's width: narrowed to the float lanes' (for float, itself).
    h.mask = lane_mask<W>(__builtin_convertvector(inside, typename LanesOf<W>::bits) & in_range);
    return h;
}

}  // namespace moller_trumbore_pack

/// MollerTrumbore<Real>::intersect on the triangles of `run`, lane-wise.
template <int Packs>
[[gnu::always_inline]] inline LaneHits<PackRun<Packs>::lanes> intersect(const MollerTrumboreFloat::RayData& r,
                                                                        const PackRun<Packs>& run, float tmin,
                                                                        float tmax) {
    return moller_trumbore_pack::intersect<float>(r, run, tmin, tmax);
}
template <int Packs>
[[gnu::always_inline]] inline LaneHits<PackRun<Packs>::lanes> intersect(const MollerTrumboreDouble::RayData& r,
                                                                        const PackRun<Packs>& run, float tmin,
                                                                        float tmax) {
    return moller_trumbore_pack::intersect<double>(r, run, tmin, tmax);
}

}  // namespace raybench
