#pragma once
// Four triangles of a leaf (BVH or kd-tree) stored coordinate by coordinate,
// and the Möller–Trumbore test of a ray against all four at once (the idea
// of Embree's Triangle4 leaves): one pass of SIMD arithmetic and one branch
// per pack instead of a chain of branches per triangle.
//
// The lanes compute exactly what kernels/moller_trumbore.h computes in float,
// operation for operation in the same order (the build forbids FMA
// contraction, and x86 SIMD arithmetic rounds as the scalar one does), so a
// lane's t, u, v are bit-identical to MollerTrumboreFloat's on that triangle.
#include <cstdint>
#include <limits>

#include "accels/core/mesh.h"
#include "accels/kernels/moller_trumbore.h"
#include "accels/leaves/lanes.h"

namespace raybench {

struct TrianglePack {
    static constexpr int size = 4;
    using L = Lanes<size>;

    L vertex[3][3];  ///< [vertex][axis]: lane i is triangle i
    /// Mesh index of each lane. A lane past the end of its leaf is padding: a
    /// zero-area triangle (never hit, den == 0) with `no_prim`.
    std::uint32_t prim[size];

    static constexpr std::uint32_t no_prim = std::numeric_limits<std::uint32_t>::max();

    Triangle triangle(int lane) const {
        Triangle t;
        Vec3f* corners[3] = {&t.p0, &t.p1, &t.p2};
        for (int k = 0; k < 3; ++k) *corners[k] = {vertex[k][0][lane], vertex[k][1][lane], vertex[k][2][lane]};
        return t;
    }
    void set(int lane, const Triangle& t, std::uint32_t id) {
        const Vec3f corners[3] = {t.p0, t.p1, t.p2};
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) vertex[k][a][lane] = corners[k][a];
        prim[lane] = id;
    }
};

/// The lanes' hits: bit i of `mask` says triangle i is hit in [tmin, tmax].
struct PackHits {
    TrianglePack::L t, u, v;
    unsigned mask;
};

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
