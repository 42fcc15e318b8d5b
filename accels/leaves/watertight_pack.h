#pragma once
// The watertight test in float (kernels/watertight.h) on the four triangles
// of a pack at once. Its arithmetic is the scalar kernel's own steps
// (shear, edge_functions, distance_times_det) on lanes instead of floats, so
// a lane's t, u, v are bit-identical to Watertight's on that triangle. An
// edge function of exactly 0 (a ray through an edge or a vertex) is decided
// again in double as the scalar kernel decides it, lane by lane: off edges
// and vertices that branch is not taken.
#include <bit>

#include "accels/kernels/watertight.h"
#include "accels/leaves/lanes.h"
#include "accels/leaves/triangle_pack.h"

namespace raybench {

namespace watertight_pack {

/// Decides again the edge functions `e` of the lanes in `lanes` from their
/// triangles as the scalar kernel decides an exact zero: in double. Out of
/// line and from the pack's memory, so that the test's registers need not be
/// kept for it.
[[gnu::cold, gnu::noinline]] inline void decide_exactly(const Watertight::RayData& r, const TrianglePack& p,
                                                        unsigned lanes, Watertight::Edges<TrianglePack::L>& e) {
    using K = Watertight;
    for (; lanes != 0; lanes &= lanes - 1) {
        const int i = std::countr_zero(lanes);
        const Triangle t = p.triangle(i);
        const auto sheared = [&](const Vec3f& vertex) {
            const Vec3f a = K::relative(r, vertex);
            return K::shear(a.x, a.y, a.z, r.sx, r.sy);
        };
        const K::Edges<float> exact = K::exact_edge_functions(sheared(t.p0), sheared(t.p1), sheared(t.p2));
        e.u[i] = exact.u;
        e.v[i] = exact.v;
        e.w[i] = exact.w;
    }
}

/// The lane-wise minimum and maximum as minps and maxps compute them.
template <class L>
[[gnu::always_inline]] inline L min(const L& a, const L& b) {
    return a < b ? a : b;
}
template <class L>
[[gnu::always_inline]] inline L max(const L& a, const L& b) {
    return a > b ? a : b;
}

}  // namespace watertight_pack

/// Watertight::intersect on the four triangles of `p`, lane-wise.
[[gnu::always_inline]] inline PackHits intersect(const Watertight::RayData& r, const TrianglePack& p, float tmin,
                                                 float tmax) {
    constexpr int W = TrianglePack::size;
    using L = TrianglePack::L;
    using K = Watertight;
    using watertight_pack::max;
    using watertight_pack::min;

    const L sx = splat<W>(r.sx), sy = splat<W>(r.sy), sz = splat<W>(r.sz);
    const L ox = splat<W>(r.ox), oy = splat<W>(r.oy), oz = splat<W>(r.oz);
    K::Sheared<L> s[3];
    L z[3];  // each vertex's distance from the origin along the ray's axis kz
    for (int k = 0; k < 3; ++k) {
        z[k] = p.vertex[k][r.kz] - oz;
        s[k] = K::shear(p.vertex[k][r.kx] - ox, p.vertex[k][r.ky] - oy, z[k], sx, sy);
    }
    K::Edges<L> e = K::edge_functions(s[0], s[1], s[2]);
    if (const unsigned zero = lane_mask<W>((e.u == 0) | (e.v == 0) | (e.w == 0)); zero != 0) [[unlikely]]
        watertight_pack::decide_exactly(r, p, zero, e);
    // The scalar kernel's conditions: edge functions of one sign (for a lane
    // without NaN, what the scalar kernel's six comparisons decide; a NaN
    // lane has a NaN det and t and fails either way), det != 0 and t in range.
    const auto one_sign = (min(min(e.u, e.v), e.w) >= 0) | (max(max(e.u, e.v), e.w) <= 0);
    const L det = e.u + e.v + e.w;
    const L inv_det = splat<W>(1.0f) / det;  // det == 0 lanes give inf or NaN: masked below
    PackHits h;
    h.t = K::distance_times_det(e, sz * z[0], sz * z[1], sz * z[2]) * inv_det;
    h.u = e.v * inv_det;
    h.v = e.w * inv_det;
    const auto hit = one_sign & (det != 0) & (h.t >= splat<W>(tmin)) & (h.t <= splat<W>(tmax));
    h.mask = lane_mask<W>(hit);
    return h;
}

}  // namespace raybench
