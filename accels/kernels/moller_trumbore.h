#pragma once
// Möller & Trumbore 1997, "Fast, Minimum Storage Ray/Triangle Intersection",
// in the arrangement Embree uses: the geometric normal Ng = e1 x e2 is formed
// first, so a triangle with a repeated vertex gives den == 0 exactly and is
// rejected without relying on rounding.
//
// Solving o + t d = p0 + u e1 + v e2 by Cramer's rule with c = p0 - o:
//   den = d . Ng,  R = c x d,
//   u = (R . e2) / den,  v = -(R . e1) / den,  t = (c . Ng) / den.
// Two-sided: the sign of den is not tested. Conditions are written so that a
// NaN fails them.
#include "accels/core/mesh.h"
#include "accels/core/ray.h"
#include "accels/kernels/triangle_hit.h"

namespace raybench {

template <class Real>
struct MollerTrumbore {
    struct RayData {
        Vec3<Real> org, dir;
    };

    static RayData prepare(const Ray& r) { return {Vec3<Real>(r.org), Vec3<Real>(r.dir)}; }

    static bool intersect(const RayData& r, const Triangle& tri, float tmin, float tmax, TriangleHit& hit) {
        const Vec3<Real> p0(tri.p0);
        const Vec3<Real> e1 = Vec3<Real>(tri.p1) - p0;
        const Vec3<Real> e2 = Vec3<Real>(tri.p2) - p0;
        const Vec3<Real> ng = cross(e1, e2);
        const Real den = dot(r.dir, ng);
        if (den == Real(0)) return false;
        const Real inv_den = Real(1) / den;
        const Vec3<Real> c = p0 - r.org;
        const Vec3<Real> rr = cross(c, r.dir);
        const Real u = dot(rr, e2) * inv_den;
        if (!(u >= Real(0) && u <= Real(1))) return false;
        const Real v = -dot(rr, e1) * inv_den;
        if (!(v >= Real(0) && u + v <= Real(1))) return false;
        // The range test is on the float t that is reported: in double, two
        // hits that round to the same float t would otherwise pass or fail
        // depending on which triangle set tmax first, and the tie rule would
        // then depend on the order a structure tests triangles in.
        const float t = float(dot(c, ng) * inv_den);
        if (!(t >= tmin && t <= tmax)) return false;
        hit = {t, float(u), float(v)};
        return true;
    }
};

using MollerTrumboreFloat = MollerTrumbore<float>;
using MollerTrumboreDouble = MollerTrumbore<double>;

}  // namespace raybench
