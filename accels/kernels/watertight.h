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
        Vec3<Real> org;
        int kx, ky, kz;
        Real sx, sy, sz;
    };

    static RayData prepare(const Ray& r) {
        RayData d;
        d.org = Vec3<Real>(r.org);
        const Vec3<Real> dir(r.dir);
        d.kz = max_axis(abs(dir));
        d.kx = d.kz == 2 ? 0 : d.kz + 1;
        d.ky = d.kx == 2 ? 0 : d.kx + 1;
        // Keep the winding of the sheared triangle independent of the sign of
        // the dominant direction component.
        if (dir[d.kz] < 0) std::swap(d.kx, d.ky);
        d.sx = dir[d.kx] / dir[d.kz];
        d.sy = dir[d.ky] / dir[d.kz];
        d.sz = Real(1) / dir[d.kz];
        return d;
    }

    static bool intersect(const RayData& r, const Triangle& tri, float tmin, float tmax, TriangleHit& hit) {
        const Vec3<Real> a = Vec3<Real>(tri.p0) - r.org, b = Vec3<Real>(tri.p1) - r.org,
                         c = Vec3<Real>(tri.p2) - r.org;
        const Real ax = a[r.kx] - r.sx * a[r.kz], ay = a[r.ky] - r.sy * a[r.kz];
        const Real bx = b[r.kx] - r.sx * b[r.kz], by = b[r.ky] - r.sy * b[r.kz];
        const Real cx = c[r.kx] - r.sx * c[r.kz], cy = c[r.ky] - r.sy * c[r.kz];

        Real u = cx * by - cy * bx;  // edge b-c: weight of p0
        Real v = ax * cy - ay * cx;  // edge c-a: weight of p1
        Real w = bx * ay - by * ax;  // edge a-b: weight of p2
        if (u == 0 || v == 0 || w == 0) {
            u = Real(Wider(cx) * Wider(by) - Wider(cy) * Wider(bx));
            v = Real(Wider(ax) * Wider(cy) - Wider(ay) * Wider(cx));
            w = Real(Wider(bx) * Wider(ay) - Wider(by) * Wider(ax));
        }
        // Two-sided: all edge functions of one sign (zeros allowed, so edges
        // and vertices count as inside).
        if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
        const Real det = u + v + w;
        if (det == 0) return false;

        const Real az = r.sz * a[r.kz], bz = r.sz * b[r.kz], cz = r.sz * c[r.kz];
        const Real inv_det = Real(1) / det;
        // Range test on the reported float t (see moller_trumbore.h): keeps
        // the tie rule independent of the order triangles are tested in.
        const float t = float((u * az + v * bz + w * cz) * inv_det);
        if (!(t >= tmin && t <= tmax)) return false;
        hit = {t, float(v * inv_det), float(w * inv_det)};
        return true;
    }
};

using Watertight = WatertightT<float>;
using WatertightDouble = WatertightT<double>;

}  // namespace raybench
