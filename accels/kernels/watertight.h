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
#include <cmath>
#include <utility>

#include "core/mesh.h"
#include "core/ray.h"
#include "kernels/triangle_hit.h"

namespace raybench {

struct Watertight {
    struct RayData {
        Vec3f org;
        int kx, ky, kz;
        float sx, sy, sz;
    };

    static RayData prepare(const Ray& r) {
        RayData d;
        d.org = r.org;
        d.kz = max_axis(abs(r.dir));
        d.kx = d.kz == 2 ? 0 : d.kz + 1;
        d.ky = d.kx == 2 ? 0 : d.kx + 1;
        // Keep the winding of the sheared triangle independent of the sign of
        // the dominant direction component.
        if (r.dir[d.kz] < 0) std::swap(d.kx, d.ky);
        d.sx = r.dir[d.kx] / r.dir[d.kz];
        d.sy = r.dir[d.ky] / r.dir[d.kz];
        d.sz = 1.0f / r.dir[d.kz];
        return d;
    }

    static bool intersect(const RayData& r, const Triangle& tri, float tmin, float tmax, TriangleHit& hit) {
        const Vec3f a = tri.p0 - r.org, b = tri.p1 - r.org, c = tri.p2 - r.org;
        const float ax = a[r.kx] - r.sx * a[r.kz], ay = a[r.ky] - r.sy * a[r.kz];
        const float bx = b[r.kx] - r.sx * b[r.kz], by = b[r.ky] - r.sy * b[r.kz];
        const float cx = c[r.kx] - r.sx * c[r.kz], cy = c[r.ky] - r.sy * c[r.kz];

        float u = cx * by - cy * bx;  // edge b-c: weight of p0
        float v = ax * cy - ay * cx;  // edge c-a: weight of p1
        float w = bx * ay - by * ax;  // edge a-b: weight of p2
        if (u == 0.0f || v == 0.0f || w == 0.0f) {
            u = float(double(cx) * double(by) - double(cy) * double(bx));
            v = float(double(ax) * double(cy) - double(ay) * double(cx));
            w = float(double(bx) * double(ay) - double(by) * double(ax));
        }
        // Two-sided: all edge functions of one sign (zeros allowed, so edges
        // and vertices count as inside).
        if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return false;
        const float det = u + v + w;
        if (det == 0.0f) return false;

        const float az = r.sz * a[r.kz], bz = r.sz * b[r.kz], cz = r.sz * c[r.kz];
        const float inv_det = 1.0f / det;
        const float t = (u * az + v * bz + w * cz) * inv_det;
        if (!(t >= tmin && t <= tmax)) return false;
        hit = {t, v * inv_det, w * inv_det};
        return true;
    }
};

}  // namespace raybench
