#pragma once
// Checking one accelerator against another on the same rays, for the tests of
// every structure: the reference is brute:kernel=mt64 (brute force, double).
//
// Two answers agree when both miss, or both hit the same primitive, or both
// hit at the same t to within `rel_t_tolerance` (shared edges and duplicate
// triangles tie). A float kernel may legitimately disagree with the double
// reference for a ray that passes within rounding distance of an edge;
// `edge_distance` measures that so a test can check it, not just count it.
#include <gtest/gtest.h>

#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "accels/accelerator.h"

namespace raybench::testing {

/// One structure's closest-hit and any-hit answers on a set of rays. A
/// reference (brute force above all, the costliest structure to trace) is
/// traced once and compared with every candidate.
struct Answers {
    std::vector<Hit> closest;
    std::vector<std::uint8_t> any;
};

inline Answers answers(const Accelerator& accel, std::span<const Ray> rays) {
    Answers a{std::vector<Hit>(rays.size()), std::vector<std::uint8_t>(rays.size())};
    accel.intersect(rays, a.closest);
    accel.occluded(rays, a.any);
    return a;
}

/// Same primitive, bit-identical t, u, v; and the same occlusion answer.
inline void expect_identical(const Answers& expected, const Answers& got, std::span<const Ray> rays,
                             const std::string& what) {
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < rays.size() && wrong < 10; ++i) {
        const Hit &e = expected.closest[i], &g = got.closest[i];
        const bool same = e.prim == g.prim && (!e.found() || (e.t == g.t && e.u == g.u && e.v == g.v));
        if (!same || expected.any[i] != got.any[i]) {
            ++wrong;
            ADD_FAILURE() << what << " ray " << i << ": expected prim " << e.prim << " t " << e.t << " occluded "
                          << int(expected.any[i]) << ", got prim " << g.prim << " t " << g.t << " occluded "
                          << int(got.any[i]);
        }
    }
}

/// Brute force's answers with `kernel` (the reference when it is mt64).
inline Answers brute_answers(const Mesh& mesh, std::span<const Ray> rays, const std::string& kernel) {
    return answers(*make_accelerator("brute:kernel=" + kernel, mesh), rays);
}

struct Disagreement {
    std::size_t ray;
    Hit expected, got;
};

inline bool hits_agree(const Hit& a, const Hit& b, float rel_t_tolerance) {
    if (a.found() != b.found()) return false;
    if (!a.found() || a.prim == b.prim) return true;
    return std::abs(a.t - b.t) <= rel_t_tolerance * std::max(std::abs(a.t), std::abs(b.t));
}

/// The rays whose closest hits disagree, from answers already traced (a
/// reference traced once serves several candidates).
inline std::vector<Disagreement> closest_disagreements(std::span<const Hit> got, std::span<const Hit> expected,
                                                       float rel_t_tolerance = 1e-4f) {
    std::vector<Disagreement> out;
    for (std::size_t i = 0; i < got.size(); ++i)
        if (!hits_agree(expected[i], got[i], rel_t_tolerance)) out.push_back({i, expected[i], got[i]});
    return out;
}

/// Rays where `occluded` differs, from answers already traced.
inline std::vector<std::size_t> any_disagreements(std::span<const std::uint8_t> got,
                                                  std::span<const std::uint8_t> expected) {
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < got.size(); ++i)
        if (got[i] != expected[i]) out.push_back(i);
    return out;
}

/// Distance, in double precision, from the segment of `ray` between t = 0 and
/// far along it to the nearest edge of triangle `prim` (the closest approach
/// of two lines, clamped to the edge). Small means the ray grazes that edge.
inline double edge_distance(const Mesh& mesh, std::int32_t prim, const Ray& ray) {
    const Triangle tri = mesh.triangle(std::size_t(prim));
    const Vec3d o(ray.org), d = normalize(Vec3d(ray.dir));
    const Vec3d p[3] = {Vec3d(tri.p0), Vec3d(tri.p1), Vec3d(tri.p2)};
    double best = INFINITY;
    for (int e = 0; e < 3; ++e) {
        const Vec3d a = p[e], b = p[(e + 1) % 3], ab = b - a;
        // Minimise |o + s d - (a + w ab)| over s >= 0, w in [0, 1].
        const double len2 = dot(ab, ab);
        if (len2 == 0) {
            const Vec3d ao = a - o;
            best = std::min(best, length(ao - d * std::max(0.0, dot(ao, d))));
            continue;
        }
        const Vec3d n = cross(d, ab);
        double w;
        if (dot(n, n) < 1e-30 * len2) {
            w = 0;  // parallel: any point of the edge will do for the distance
        } else {
            // Closest points of two lines (standard formula), then clamp w.
            const Vec3d r = a - o;
            const double dd = 1, de = dot(d, ab), ee = len2, rd = dot(r, d), re = dot(r, ab);
            const double den = dd * ee - de * de;
            w = std::clamp((de * rd - dd * re) / den, 0.0, 1.0);
        }
        const Vec3d q = a + ab * w;
        const Vec3d oq = q - o;
        const double s = std::max(0.0, dot(oq, d));
        best = std::min(best, length(oq - d * s));
    }
    return best;
}

/// Asserts that every closest-hit disagreement is a ray passing within
/// `max_edge_distance` of an edge of one of the two triangles involved.
inline void expect_only_edge_disagreements(const Mesh& mesh, std::span<const Ray> rays,
                                           const std::vector<Disagreement>& diffs, double max_edge_distance) {
    for (const Disagreement& d : diffs) {
        double dist = INFINITY;
        if (d.expected.found()) dist = std::min(dist, edge_distance(mesh, d.expected.prim, rays[d.ray]));
        if (d.got.found()) dist = std::min(dist, edge_distance(mesh, d.got.prim, rays[d.ray]));
        EXPECT_LE(dist, max_edge_distance) << "ray " << d.ray << ": expected prim " << d.expected.prim << " t "
                                           << d.expected.t << ", got prim " << d.got.prim << " t " << d.got.t;
    }
}

}  // namespace raybench::testing
