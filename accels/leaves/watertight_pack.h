#pragma once
// The watertight test (kernels/watertight.h) on the triangles of a pack (or
// of two: PackRun) at once, in float or double. Its arithmetic is the scalar
// kernel's own steps (shear, edge_functions, distance_times_det) on lanes
// instead of numbers, in the same precision (a pack's floats widened to
// double as the scalar kernel widens a triangle's), so a lane's t, u, v are
// bit-identical to WatertightT<Real>'s on that triangle. An edge function of
// exactly 0 (a ray through an edge or a vertex) is decided again in the
// wider precision as the scalar kernel decides it, lane by lane: off edges
// and vertices that branch is not taken.
#include <bit>

#include "accels/kernels/watertight.h"
#include "accels/leaves/lanes.h"
#include "accels/leaves/triangle_pack.h"

namespace raybench {

namespace watertight_pack {

/// Decides again the edge functions `e` of the lanes in `lanes` from their
/// triangles as the scalar kernel decides an exact zero. Out of line and
/// from the pack's memory, so that the test's registers need not be kept
/// for it.
template <class Real, class L, int Packs>
[[gnu::cold, gnu::noinline]] void decide_exactly(const typename WatertightT<Real>::RayData& r,
                                                 const PackRun<Packs>& run, unsigned lanes,
                                                 typename WatertightT<Real>::template Edges<L>& e) {
    using K = WatertightT<Real>;
    for (; lanes != 0; lanes &= lanes - 1) {
        const int i = std::countr_zero(lanes);
        const Triangle t = run.triangle(i);
        const auto sheared = [&](const Vec3f& vertex) {
            const Vec3<Real> a = K::relative(r, vertex);
            return K::shear(a.x, a.y, a.z, r.sx, r.sy);
        };
        const typename K::template Edges<Real> exact =
            K::exact_edge_functions(sheared(t.p0), sheared(t.p1), sheared(t.p2));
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

template <class Real, int Packs>
[[gnu::always_inline]] inline LaneHits<PackRun<Packs>::lanes> intersect(const typename WatertightT<Real>::RayData& r,
                                                                        const PackRun<Packs>& run, float tmin,
                                                                        float tmax) {
    constexpr int W = PackRun<Packs>::lanes;
    using L = Lanes<W, Real>;
    using K = WatertightT<Real>;

    const L sx = splat<W, Real>(r.sx), sy = splat<W, Real>(r.sy), sz = splat<W, Real>(r.sz);
    const L ox = splat<W, Real>(r.ox), oy = splat<W, Real>(r.oy), oz = splat<W, Real>(r.oz);
    typename K::template Sheared<L> s[3];
    L z[3];  // each vertex's distance from the origin along the ray's axis kz
    for (int k = 0; k < 3; ++k) {
        z[k] = widen<Real>(run.vertex(k, r.kz)) - oz;
        s[k] = K::shear(widen<Real>(run.vertex(k, r.kx)) - ox, widen<Real>(run.vertex(k, r.ky)) - oy, z[k], sx, sy);
    }
    typename K::template Edges<L> e = K::edge_functions(s[0], s[1], s[2]);
    if (const unsigned zero = lane_mask<W>((e.u == 0) | (e.v == 0) | (e.w == 0)); zero != 0) [[unlikely]]
        decide_exactly<Real, L>(r, run, zero, e);
    // The scalar kernel's conditions: edge functions of one sign (for a lane
    // without NaN, what the scalar kernel's six comparisons decide; a NaN
    // lane has a NaN det and t and fails either way), det != 0 and t in range.
    const auto one_sign = (min(min(e.u, e.v), e.w) >= 0) | (max(max(e.u, e.v), e.w) <= 0);
    const L det = e.u + e.v + e.w;
    const L inv_det = splat<W, Real>(1) / det;  // det == 0 lanes give inf or NaN: masked below
    LaneHits<W> h;
    // The range test is on the reported float t, as in the scalar kernel.
    h.t = to_float(K::distance_times_det(e, sz * z[0], sz * z[1], sz * z[2]) * inv_det);
    h.u = to_float(e.v * inv_det);
    h.v = to_float(e.w * inv_det);
    // The conditions in Real's lanes, narrowed to the float lanes' width (for float, themselves).
    const auto solid = __builtin_convertvector(one_sign & (det != 0), typename LanesOf<W>::bits);
    h.mask = lane_mask<W>(solid & (h.t >= splat<W>(tmin)) & (h.t <= splat<W>(tmax)));
    return h;
}

}  // namespace watertight_pack

/// WatertightT<Real>::intersect on the triangles of `run`, lane-wise.
template <int Packs>
[[gnu::always_inline]] inline LaneHits<PackRun<Packs>::lanes> intersect(const Watertight::RayData& r,
                                                                        const PackRun<Packs>& run, float tmin,
                                                                        float tmax) {
    return watertight_pack::intersect<float>(r, run, tmin, tmax);
}
template <int Packs>
[[gnu::always_inline]] inline LaneHits<PackRun<Packs>::lanes> intersect(const WatertightDouble::RayData& r,
                                                                        const PackRun<Packs>& run, float tmin,
                                                                        float tmax) {
    return watertight_pack::intersect<double>(r, run, tmin, tmax);
}

}  // namespace raybench
