#pragma once
// Woop, Benthin & Wald 2013, "Watertight Ray/Triangle Intersection" (JCGT 2:1).
//
// The ray is turned into the +z axis by a permutation (kz = dominant axis) and
// a shear; the triangle's projected vertices then give three 2D edge
// functions U, V, W whose signs decide the hit. Each edge function depends
// only on its edge's two vertices and the ray, so two triangles sharing an
// edge compute the same value for it with opposite sign: a ray can fall
// through neither (no cracks) — provided an exact zero is decided exactly,
// which is why a zero edge function is re-evaluated in double precision
// (section 4.3 of the paper: the float products then carry no rounding).
//
// `Real` is the working precision: float is the kernel of the paper, double
// (`wt64`) serves as raybench's accuracy reference, its zero case re-evaluated
// in long double.
#include <cmath>
#include <type_traits>
#include <utility>

#include "accels/core/mesh.h"
#include "accels/core/ray.h"
#include "accels/kernels/triangle_hit.h"

namespace raybench {

template <class Real>
struct WatertightT {
    /// Where a zero edge function is decided again.
    using Wider = std::conditional_t<std::is_same_v<Real, float>, double, long double>;

    struct RayData {
        int kx, ky, kz;
        Real ox, oy, oz;  ///< the origin on the axes kx, ky, kz
        Real sx, sy, sz;
    };

    static RayData prepare(const Ray& r) {
        // Arrays, which the axes chosen below index without a branch each.
        const Real org[3] = {Real(r.org.x), Real(r.org.y), Real(r.org.z)};
        const Real dir[3] = {Real(r.dir.x), Real(r.dir.y), Real(r.dir.z)};
        RayData d;
        d.kz = max_axis(abs(Vec3<Real>(r.dir)));
        d.kx = d.kz == 2 ? 0 : d.kz + 1;
        d.ky = d.kx == 2 ? 0 : d.kx + 1;
        // Keep the winding of the sheared triangle independent of the sign of
        // the dominant direction component.
        if (dir[d.kz] < 0) std::swap(d.kx, d.ky);
        d.ox = org[d.kx];
        d.oy = org[d.ky];
        d.oz = org[d.kz];
        d.sx = dir[d.kx] / dir[d.kz];
        d.sy = dir[d.ky] / dir[d.kz];
        d.sz = Real(1) / dir[d.kz];
        return d;
    }

    /// A vertex relative to the ray's origin, on the ray's axes kx, ky, kz.
    static Vec3<Real> relative(const RayData& r, const Vec3f& p) {
        return {Real(p[r.kx]) - r.ox, Real(p[r.ky]) - r.oy, Real(p[r.kz]) - r.oz};
    }
    /// A relative vertex sheared onto the plane across the ray.
    template <class T>
    struct Sheared {
        T x, y;
    };
    /// The edge functions of a sheared triangle (a, b, c): u of the edge b-c
    /// (the weight of p0), v of c-a (p1), w of a-b (p2).
    template <class T>
    struct Edges {
        T u, v, w;
    };

    // The test's arithmetic, written once for `T` = Real and for the lanes of
    // a triangle pack (leaves/watertight_pack.h): a lane then computes what
    // this kernel computes, operation for operation (the build forbids FMA
    // contraction), and is bit-identical to it.
    template <class T>
    static Sheared<T> shear(const T& x, const T& y, const T& z, const T& sx, const T& sy) {
        return {x - sx * z, y - sy * z};
    }
    template <class T>
    static Edges<T> edge_functions(const Sheared<T>& a, const Sheared<T>& b, const Sheared<T>& c) {
        return {c.x * b.y - c.y * b.x, a.x * c.y - a.y * c.x, b.x * a.y - b.y * a.x};
    }
    /// The edge functions again in Wider, where the products of Real carry
    /// no rounding: what decides one that came out exactly 0.
    static Edges<Real> exact_edge_functions(const Sheared<Real>& a, const Sheared<Real>& b, const Sheared<Real>& c) {
        const auto wider = [](const Sheared<Real>& p) { return Sheared<Wider>{Wider(p.x), Wider(p.y)}; };
        const Edges<Wider> e = edge_functions(wider(a), wider(b), wider(c));
        return {Real(e.u), Real(e.v), Real(e.w)};
    }
    /// t times det, from the vertices' scaled distances along the ray.
    template <class T>
    static T distance_times_det(const Edges<T>& e, const T& az, const T& bz, const T& cz) {
        return e.u * az + e.v * bz + e.w * cz;
    }

    static bool intersect(const RayData& r, const Triangle& tri, float tmin, float tmax, TriangleHit& hit) {
        const Vec3<Real> a = relative(r, tri.p0), b = relative(r, tri.p1), c = relative(r, tri.p2);
        const auto sheared = [&](const Vec3<Real>& p) { return shear(p.x, p.y, p.z, r.sx, r.sy); };
        const Sheared<Real> sa = sheared(a), sb = sheared(b), sc = sheared(c);
        Edges<Real> e = edge_functions(sa, sb, sc);
        if (e.u == 0 || e.v == 0 || e.w == 0) e = exact_edge_functions(sa, sb, sc);
        // Two-sided: all edge functions of one sign (zeros allowed, so edges
        // and vertices count as inside).
        if ((e.u < 0 || e.v < 0 || e.w < 0) && (e.u > 0 || e.v > 0 || e.w > 0)) return false;
        const Real det = e.u + e.v + e.w;
        if (det == 0) return false;

        const Real inv_det = Real(1) / det;
        // Range test on the reported float t (see moller_trumbore.h): keeps
        // the tie rule independent of the order triangles are tested in.
        const float t = float(distance_times_det(e, r.sz * a.z, r.sz * b.z, r.sz * c.z) * inv_det);
        if (!(t >= tmin && t <= tmax)) return false;
        hit = {t, float(e.v * inv_det), float(e.w * inv_det)};
        return true;
    }
};

using Watertight = WatertightT<float>;
using WatertightDouble = WatertightT<double>;

}  // namespace raybench
