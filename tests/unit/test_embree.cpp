// The Embree adapter against the double-precision brute-force reference and
// against closed-form answers: every build quality, robust flag and ray API,
// on every instruction set Embree can use on this CPU (`isa=`). Its kernels
// differ by ISA, so these tests assert only what holds for all of them; what
// differs (the robust test at the interval's ends) is measured and printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <thread>
#include <tuple>

#include "accels/accelerator.h"
#include "accels/external/embree_accel.h"
#include "datasets_gen/random.h"
#include "tests/unit/agreement.h"

namespace raybench {
namespace {

using raybench::testing::Disagreement;
using raybench::testing::edge_distance;
using raybench::testing::expect_only_edge_disagreements;
using raybench::testing::hits_agree;

const char* const apis[] = {"single", "stream", "packet"};

/// sse2 ... the widest this CPU has, then `native`.
const std::vector<std::string>& isas() {
    static const std::vector<std::string> all = [] {
        std::vector<std::string> v = embree_supported_isas();
        v.push_back("native");
        return v;
    }();
    return all;
}

/// Every ISA x ray API: the variants each closed-form test runs on.
struct Variant {
    std::string isa;
    std::string api;
    std::string spec(const std::string& more = "") const {
        return "embree:isa=" + isa + ",api=" + api + (more.empty() ? "" : "," + more);
    }
};
std::vector<Variant> variants() {
    std::vector<Variant> v;
    for (const std::string& isa : isas())
        for (const char* api : apis) v.push_back({isa, api});
    return v;
}

// --- meshes built here, so the test depends on nothing but the core --------

/// A closed lat/long sphere: one vertex per pole, the seam shared, so every
/// edge has exactly two triangles. 2 * segments * (rings - 1) triangles.
Mesh lat_long_sphere(int rings, int segments, float radius, Vec3f center = {0, 0, 0}) {
    std::vector<Vec3f> v;
    v.push_back(center + Vec3f{0, 0, radius});
    for (int r = 1; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const double theta = M_PI * r / rings, phi = 2 * M_PI * s / segments;
            v.push_back(center + Vec3f(Vec3d{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                             std::cos(theta)} * double(radius)));
        }
    v.push_back(center + Vec3f{0, 0, -radius});
    const auto ring = [&](int r, int s) { return std::uint32_t(1 + (r - 1) * segments + (s % segments)); };
    const std::uint32_t south = std::uint32_t(v.size() - 1);
    std::vector<TriangleIndices> t;
    for (int s = 0; s < segments; ++s) {
        t.push_back({0, ring(1, s), ring(1, s + 1)});
        for (int r = 1; r + 1 < rings; ++r) {
            t.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
            t.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
        }
        t.push_back({ring(rings - 1, s), south, ring(rings - 1, s + 1)});
    }
    return Mesh(std::move(v), std::move(t));
}

/// Random triangles of size ~0.2 in the unit cube, intersecting each other.
Mesh triangle_soup(std::size_t count, std::uint64_t seed) {
    Random rng(seed);
    std::vector<Vec3f> v;
    std::vector<TriangleIndices> t;
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3d c{rng.uniform(), rng.uniform(), rng.uniform()};
        for (int k = 0; k < 3; ++k)
            v.push_back(Vec3f(c + Vec3d{rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)}));
        t.push_back({std::uint32_t(3 * i), std::uint32_t(3 * i + 1), std::uint32_t(3 * i + 2)});
    }
    return Mesh(std::move(v), std::move(t));
}

/// z = 0.3 sin(3x) cos(2y) on an n x n grid over [0, 2]^2.
Mesh height_field(int n) {
    std::vector<Vec3f> v;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = 2.0 * i / n, y = 2.0 * j / n;
            v.push_back(Vec3f(Vec3d{x, y, 0.3 * std::sin(3 * x) * std::cos(2 * y)}));
        }
    std::vector<TriangleIndices> t;
    const auto at = [&](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            t.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            t.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return Mesh(std::move(v), std::move(t));
}

/// Rays from around the mesh towards random points of its bounds (t = 1 at the
/// target); a quarter of them end early, at a random finite tmax.
std::vector<Ray> random_rays(const Mesh& mesh, std::size_t count, std::uint64_t seed) {
    Random rng(seed);
    const AABB b = mesh.bounds();
    const Vec3f e = b.extent();
    const auto point = [&](float margin) {
        return Vec3f(Vec3d{rng.uniform(b.lo.x - margin * e.x, b.hi.x + margin * e.x),
                           rng.uniform(b.lo.y - margin * e.y, b.hi.y + margin * e.y),
                           rng.uniform(b.lo.z - margin * e.z, b.hi.z + margin * e.z)});
    };
    std::vector<Ray> rays(count);
    for (std::size_t i = 0; i < count; ++i) {
        rays[i].org = point(0.5f);
        rays[i].dir = point(0) - rays[i].org;
        if (i % 4 == 3) rays[i].tmax = float(rng.uniform(0.3, 1.5));
    }
    return rays;
}

/// A mesh, rays over it and the reference's answers (computed once: brute
/// force in double is the slow part of these tests).
struct Scene {
    std::string name;
    Mesh mesh;
    std::vector<Ray> rays = {};
    std::vector<Hit> closest = {};
    std::vector<std::uint8_t> occluded = {};
};

const std::vector<Scene>& scenes() {
    static const std::vector<Scene> all = [] {
        std::vector<Scene> s;
        s.push_back({"sphere", lat_long_sphere(20, 24, 1.0f)});
        s.push_back({"soup", triangle_soup(500, 7)});
        s.push_back({"height field", height_field(20)});
        for (std::size_t i = 0; i < s.size(); ++i) {
            s[i].rays = random_rays(s[i].mesh, 2000, 100 + i);
            const auto reference = make_accelerator("brute:kernel=mt64", s[i].mesh);
            s[i].closest.resize(s[i].rays.size());
            s[i].occluded.resize(s[i].rays.size());
            reference->intersect(s[i].rays, s[i].closest);
            reference->occluded(s[i].rays, s[i].occluded);
        }
        return s;
    }();
    return all;
}

std::string embree_spec(const std::string& quality, const std::string& robust, const Variant& variant) {
    return variant.spec("quality=" + quality + ",robust=" + robust);
}

/// The point a hit names through its barycentrics, against the point on the
/// ray at its t (double precision, relative to the mesh's size).
double hit_point_error(const Mesh& mesh, const Ray& ray, const Hit& hit) {
    const Triangle tri = mesh.triangle(std::size_t(hit.prim));
    const double u = hit.u, v = hit.v;
    const Vec3d on_triangle = Vec3d(tri.p0) * (1 - u - v) + Vec3d(tri.p1) * u + Vec3d(tri.p2) * v;
    const Vec3d on_ray = Vec3d(ray.org) + Vec3d(ray.dir) * double(hit.t);
    return length(on_triangle - on_ray) / double(mesh.bounds().diagonal());
}

// --- agreement with brute:kernel=mt64 -----------------------------------

class EmbreeAgreement
    : public ::testing::TestWithParam<std::tuple<const char*, const char*, const char*, std::string>> {};

TEST_P(EmbreeAgreement, ClosestAndAnyAgreeWithBruteForceDouble) {
    const auto [quality, robust, api, isa] = GetParam();
    for (const Scene& scene : scenes()) {
        SCOPED_TRACE(scene.name);
        const auto embree = make_accelerator(embree_spec(quality, robust, {isa, api}), scene.mesh);
        std::vector<Hit> got(scene.rays.size());
        std::vector<std::uint8_t> occluded(scene.rays.size());
        embree->intersect(scene.rays, got);
        embree->occluded(scene.rays, occluded);

        // Closest: every disagreement grazes an edge (equal-t ties on shared
        // edges are tolerated by hits_agree: Embree breaks them its own way).
        std::vector<Disagreement> diffs;
        std::size_t hits = 0;
        for (std::size_t i = 0; i < got.size(); ++i) {
            if (!hits_agree(scene.closest[i], got[i], 1e-4f)) diffs.push_back({i, scene.closest[i], got[i]});
            if (!got[i].found()) continue;
            ++hits;
            const Ray& r = scene.rays[i];
            EXPECT_TRUE(got[i].t >= r.tmin && got[i].t <= r.tmax) << "ray " << i << " t " << got[i].t;
            // u, v are the weights of vertices 1 and 2, and name the point at t.
            EXPECT_LE(hit_point_error(scene.mesh, r, got[i]), 1e-5) << "ray " << i;
        }
        expect_only_edge_disagreements(scene.mesh, scene.rays, diffs, 1e-5);
        EXPECT_GT(hits, scene.rays.size() / 10) << "the rays must exercise the structure";

        // Any: a disagreement means one side missed every hit the other found,
        // so the closest hit either side found grazes an edge.
        for (std::size_t i = 0; i < got.size(); ++i) {
            if (occluded[i] == scene.occluded[i]) continue;
            double dist = INFINITY;
            for (const Hit& h : {got[i], scene.closest[i]})
                if (h.found()) dist = std::min(dist, edge_distance(scene.mesh, h.prim, scene.rays[i]));
            EXPECT_LE(dist, 1e-5) << "occlusion of ray " << i;
        }
    }
}

std::string agreement_name(const ::testing::TestParamInfo<EmbreeAgreement::ParamType>& info) {
    std::string isa = std::get<3>(info.param);
    std::erase(isa, '.');
    return std::string(std::get<0>(info.param)) + "_robust" + std::get<1>(info.param) + "_" +
           std::get<2>(info.param) + "_" + isa;
}

// Every build quality on the native ISA, and every ISA by name at medium
// quality (the ISA changes the kernels, not the build).
INSTANTIATE_TEST_SUITE_P(AllVariants, EmbreeAgreement,
                         ::testing::Combine(::testing::Values("low", "medium", "high"), ::testing::Values("0", "1"),
                                            ::testing::ValuesIn(apis), ::testing::Values(std::string("native"))),
                         agreement_name);
INSTANTIATE_TEST_SUITE_P(EveryIsa, EmbreeAgreement,
                         ::testing::Combine(::testing::Values("medium"), ::testing::Values("0", "1"),
                                            ::testing::ValuesIn(apis), ::testing::ValuesIn(embree_supported_isas())),
                         agreement_name);

// --- closed-form answers --------------------------------------------------

/// One triangle in the plane z = 1, large enough for the rays below.
Mesh plane_triangle() { return Mesh({{-4, -4, 1}, {8, -4, 1}, {-4, 8, 1}}, {{0, 1, 2}}); }

TEST(Embree, BarycentricsAreTheWeightsOfVertices1And2) {
    const Mesh mesh({{0, 0, 0}, {2, 0, 0}, {0, 4, 0}}, {{0, 1, 2}});
    // Aim at (1 - u - v) p0 + u p1 + v p2 for known u, v; all exact in float.
    const float weights[][2] = {{0.25f, 0.5f}, {0.5f, 0.125f}, {0.125f, 0.75f}};
    std::vector<Ray> rays;
    for (const auto& w : weights) rays.push_back({{2 * w[0], 4 * w[1], 3}, {0, 0, -1}});
    for (const Variant& variant : variants()) {
        SCOPED_TRACE(variant.spec());
        const auto embree = make_accelerator(variant.spec(), mesh);
        std::vector<Hit> hits(rays.size());
        embree->intersect(rays, hits);
        for (std::size_t i = 0; i < rays.size(); ++i) {
            ASSERT_EQ(hits[i].prim, 0);
            EXPECT_FLOAT_EQ(hits[i].t, 3.0f);
            EXPECT_NEAR(hits[i].u, weights[i][0], 1e-6);
            EXPECT_NEAR(hits[i].v, weights[i][1], 1e-6);
        }
    }
}

std::string fmt_t(float t) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %a", double(t));
    return buf;
}

// The ends of the interval, on a hit at exactly t = 1. On every ISA a hit
// strictly inside counts, one past either end does not, a hit at exactly
// tmax counts, and at exactly tmin the fast test never counts (raybench's
// convention includes both ends). The rest differs by ISA -- measured with
// Embree 3.13.5: the AVX-512 kernels report t = 1 exactly, the SSE, AVX and
// AVX2 kernels one ulp below it (0x1.fffffep-1), so in robust mode the
// AVX-512 kernels count the ray whose tmin is t and the others the ray whose
// tmax is one ulp short. Those two rays are printed with their t, not asserted.
TEST(Embree, IntervalEndsOnEveryIsa) {
    const Mesh mesh = plane_triangle();
    const Ray base{{0.5f, 0.25f, 0}, {0, 0, 1}};  // hits at t = 1 exactly
    const auto with = [&](float tmin, float tmax) {
        Ray r = base;
        r.tmin = tmin;
        r.tmax = tmax;
        return r;
    };
    const float below = std::nextafter(1.0f, 0.0f), above = std::nextafter(1.0f, 2.0f);
    const std::vector<Ray> rays = {with(0, 1), with(0, below), with(1, 1), with(below, 2), with(above, 2)};
    // -1: differs by ISA in robust mode (ray 1: tmax one ulp short; ray 2: tmin = t).
    const std::vector<int> fast = {1, 0, 0, 1, 0}, robust = {1, -1, -1, 1, 0};
    for (const char* mode : {"0", "1"})
        for (const Variant& variant : variants()) {
            const std::string spec = embree_spec("medium", mode, variant);
            SCOPED_TRACE(spec);
            const std::vector<int>& expected = mode[0] == '1' ? robust : fast;
            const auto embree = make_accelerator(spec, mesh);
            std::vector<Hit> hits(rays.size());
            std::vector<std::uint8_t> occluded(rays.size());
            embree->intersect(rays, hits);
            embree->occluded(rays, occluded);
            std::string seen;
            for (std::size_t i = 0; i < rays.size(); ++i) {
                seen += hits[i].found() ? fmt_t(hits[i].t) : std::string("-");
                EXPECT_EQ(occluded[i], hits[i].found() ? 1 : 0) << "ray " << i << ": any and closest agree";
                if (expected[i] >= 0) {
                    EXPECT_EQ(hits[i].found(), expected[i] != 0) << "ray " << i;
                }
                if (hits[i].found()) {  // within an ulp of the exact t on every ISA
                    EXPECT_LE(std::abs(hits[i].t - 1.0f), 0x1p-23f) << "ray " << i << fmt_t(hits[i].t);
                }
            }
            std::printf("  %-50s hits of [0,1] [0,1-] [1,1] [1-,2] [1+,2]: %s\n", spec.c_str(), seen.c_str());
        }
}

TEST(Embree, NegativeTminFindsHitsBehindTheOrigin) {
    const Mesh mesh = plane_triangle();
    const std::vector<Ray> rays = {{{0.5f, 0.25f, 3}, {0, 0, 1}, -5, 10},         // hit at t = -2
                                   {{0.5f, 0.25f, 3}, {0, 0, 1}, -INFINITY, 10},  // the same
                                   {{0.5f, 0.25f, 3}, {0, 0, 1}, -1, 10}};        // starts past the plane
    for (const Variant& variant : variants()) {
        SCOPED_TRACE(variant.spec());
        const auto embree = make_accelerator(variant.spec(), mesh);
        std::vector<Hit> hits(rays.size());
        embree->intersect(rays, hits);
        ASSERT_TRUE(hits[0].found());
        EXPECT_NEAR(hits[0].t, -2.0f, 1e-5);
        ASSERT_TRUE(hits[1].found());
        EXPECT_NEAR(hits[1].t, -2.0f, 1e-5);
        EXPECT_FALSE(hits[2].found());
    }
}

TEST(Embree, UntraceableRaysHitNothingAndLeaveTheirNeighboursAlone) {
    // Also rays only Embree cannot trace: answered as misses, never an abort.
    const Scene& scene = scenes()[0];
    // 301 rays: crosses the 256-ray stream chunks and leaves a partial packet.
    std::vector<Ray> rays = random_rays(scene.mesh, 301, 5);
    std::set<std::size_t> broken;
    const float nan = NAN;
    for (std::size_t i = 0; i < rays.size(); i += 7) {
        switch ((i / 7) % 8) {
            case 0: rays[i].org.x = nan; break;
            case 1: rays[i].dir.y = INFINITY; break;
            case 2: rays[i].dir = {0, 0, 0}; break;
            case 3: rays[i].tmin = 2, rays[i].tmax = 1; break;
            case 4: rays[i].tmin = nan; break;
            case 5: rays[i].tmax = nan; break;
            // Finite, but beyond what Embree's ray.valid() accepts (it would abort).
            case 6: rays[i].org.z = 2e18f; break;
            case 7: rays[i].dir.x = -3e18f; break;
        }
        broken.insert(i);
    }
    const auto reference = make_accelerator("brute:kernel=mt64", scene.mesh);
    std::vector<Hit> expected(rays.size());
    reference->intersect(rays, expected);
    for (const Variant& variant : variants()) {
        SCOPED_TRACE(variant.spec());
        const auto embree = make_accelerator(variant.spec(), scene.mesh);
        std::vector<Hit> hits(rays.size());
        std::vector<std::uint8_t> occluded(rays.size(), 1);
        embree->intersect(rays, hits);
        embree->occluded(rays, occluded);
        for (std::size_t i = 0; i < rays.size(); ++i) {
            if (broken.count(i)) {
                EXPECT_FALSE(hits[i].found()) << "ray " << i;
                EXPECT_EQ(occluded[i], 0) << "ray " << i;
            } else {
                EXPECT_EQ(hits[i].found(), expected[i].found()) << "ray " << i;
                EXPECT_EQ(occluded[i], expected[i].found() ? 1 : 0) << "ray " << i;
            }
        }
    }
}

TEST(Embree, DegenerateTrianglesAreNeverHitAndKeepTheirIndex) {
    // 0: a repeated vertex; 1: three exactly collinear vertices on y = 3x,
    // one tiny, so that float edge vectors round off the line (a non-zero
    // float normal: Embree alone would not reject it); 2: an ordinary
    // triangle far away (its primID must stay 2).
    const Vec3f p{0x3p-24f, 0x9p-24f, 0}, q{1, 3, 0}, r{2, 6, 0};
    const Mesh mesh({{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, p, q, r, {5, 5, 5}, {6, 5, 5}, {5, 6, 5}},
                    {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}});
    ASSERT_TRUE(mesh.is_degenerate(0) && mesh.is_degenerate(1) && !mesh.is_degenerate(2));
    // Aim exactly at points of the degenerate triangles from many directions.
    const Vec3f targets[] = {{0, 0, 0}, {0.5f, 0, 0}, {1, 0, 0}, p, q, r, {0.5f, 1.5f, 0}, {1.5f, 4.5f, 0}};
    Random rng(3);
    std::vector<Ray> rays;
    for (const Vec3f& t : targets)
        for (int k = 0; k < 40; ++k) {
            const Vec3f o(Vec3d{rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-3, 3)});
            rays.push_back({o, t - o, 0, 2});
        }
    const std::size_t aimed = rays.size();
    rays.push_back({{5.25f, 5.25f, 0}, {0, 0, 1}});
    for (const char* robust : {"0", "1"})
        for (const Variant& variant : variants()) {
            const std::string spec = embree_spec("high", robust, variant);
            SCOPED_TRACE(spec);
            const auto embree = make_accelerator(spec, mesh);
            EXPECT_EQ(embree->stats().degenerate_triangles, 2u);
            std::vector<Hit> hits(rays.size());
            std::vector<std::uint8_t> occluded(rays.size());
            embree->intersect(rays, hits);
            embree->occluded(rays, occluded);
            for (std::size_t i = 0; i < aimed; ++i) {
                EXPECT_FALSE(hits[i].found()) << "ray " << i << " hit prim " << hits[i].prim;
                EXPECT_EQ(occluded[i], 0) << "ray " << i;
            }
            EXPECT_EQ(hits[aimed].prim, 2);
        }
}

// --- watertightness on a closed mesh --------------------------------------

/// Rays from the centre of a closed sphere through every vertex and every
/// edge midpoint: each must hit, so every miss is a leak.
std::size_t leaks(const Mesh& sphere, Vec3f center, const std::string& spec) {
    std::vector<Ray> rays;
    for (const Vec3f& v : sphere.vertices()) rays.push_back({center, v - center});
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (const TriangleIndices& t : sphere.indices())
        for (int e = 0; e < 3; ++e) edges.insert(std::minmax(t[e], t[(e + 1) % 3]));
    for (const auto& [a, b] : edges) {
        const Vec3f mid = (sphere.vertices()[a] + sphere.vertices()[b]) * 0.5f;
        rays.push_back({center, mid - center});
    }
    const auto embree = make_accelerator(spec, sphere);
    std::vector<Hit> hits(rays.size());
    std::vector<std::uint8_t> occluded(rays.size());
    embree->intersect(rays, hits);
    embree->occluded(rays, occluded);
    std::size_t misses = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) misses += !hits[i].found() + !occluded[i];
    std::printf("  %-45s %zu misses of %zu rays x 2 queries\n", spec.c_str(), misses, rays.size());
    return misses;
}

TEST(Embree, LeaksThroughVerticesAndEdgesOfAClosedSphere) {
    const Vec3f far{1e6f, 1e6f, 1e6f};
    const Mesh at_origin = lat_long_sphere(40, 64, 1.0f);
    const Mesh translated = lat_long_sphere(40, 64, 100.0f, far);
    // 2 queries x (vertices + edges) rays per mesh.
    const double queries = 2.0 * (at_origin.vertices().size() + 3 * at_origin.size() / 2);
    for (const Variant& variant : variants()) {
        const std::string fast = embree_spec("medium", "0", variant), robust = embree_spec("medium", "1", variant);
        const std::size_t robust_origin = leaks(at_origin, {0, 0, 0}, robust);
        const std::size_t robust_far = leaks(translated, far, robust);
        const std::size_t fast_origin = leaks(at_origin, {0, 0, 0}, fast);
        const std::size_t fast_far = leaks(translated, far, fast);
        // The counts differ by ISA (printed above); the bounds hold on every
        // one and leave no room for a broken adapter: robust=1 loses a few
        // rays through vertices on each sphere, robust=0 about a tenth of
        // these rays at the origin (exact zeros in the edge tests of its
        // symmetric coordinates) and a few far away.
        EXPECT_LE(robust_origin, 1e-3 * queries);
        EXPECT_LE(robust_far, 1e-3 * queries);
        EXPECT_LE(fast_origin, 0.15 * queries);
        EXPECT_LE(fast_far, 1e-3 * queries);
        EXPECT_LE(robust_origin, fast_origin) << "the robust flag must not leak more";
    }
}

// --- build statistics and threads -----------------------------------------

TEST(Embree, MemoryMonitorCountsTheBvhAndTheBuffersSeparately) {
    const Mesh small = lat_long_sphere(51, 100, 1.0f), large = lat_long_sphere(201, 250, 1.0f);
    ASSERT_EQ(small.size(), 10000u);
    ASSERT_EQ(large.size(), 100000u);
    const auto a = make_accelerator("embree", small), b = make_accelerator("embree", large);
    for (const auto* accel : {a.get(), b.get()}) {
        EXPECT_GT(accel->stats().structure_bytes, 0u);
        EXPECT_GT(accel->stats().build_seconds, 0.0);
    }
    // The buffers hold at least the float3 vertices and uint3 indices.
    EXPECT_GE(a->stats().geometry_bytes, 12 * (small.vertices().size() + small.size()));
    EXPECT_GE(b->stats().geometry_bytes, 12 * (large.vertices().size() + large.size()));
    // Ten times the triangles: several times the BVH.
    EXPECT_GT(b->stats().structure_bytes, 5 * a->stats().structure_bytes);
    std::printf("  10k: %zu BVH + %zu geometry bytes; 100k: %zu + %zu\n", a->stats().structure_bytes,
                a->stats().geometry_bytes, b->stats().structure_bytes, b->stats().geometry_bytes);
}

TEST(Embree, ConcurrentBatchesOnAMultiThreadedDeviceMatchOneThread) {
    const Scene& scene = scenes()[1];
    const auto one = make_accelerator("embree:api=stream", scene.mesh, {1});
    const auto two = make_accelerator("embree:api=stream", scene.mesh, {2});
    std::vector<Hit> expected(scene.rays.size()), got(scene.rays.size());
    one->intersect(scene.rays, expected);
    const std::size_t half = scene.rays.size() / 2;
    const std::span<const Ray> rays(scene.rays);
    std::thread first([&] { two->intersect(rays.first(half), std::span(got).first(half)); });
    two->intersect(rays.subspan(half), std::span(got).subspan(half));
    first.join();
    for (std::size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].prim, expected[i].prim) << "ray " << i;
        EXPECT_EQ(got[i].t, expected[i].t) << "ray " << i;
    }
}

TEST(Embree, BadSpecNamesTheKeyAndValue) {
    const Mesh mesh = plane_triangle();
    try {
        make_accelerator("embree:quality=ultra", mesh);
        FAIL() << "expected a SpecError";
    } catch (const SpecError& e) {
        EXPECT_NE(std::string(e.what()).find("quality"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("ultra"), std::string::npos) << e.what();
    }
}

TEST(Embree, IsaIsCheckedAgainstEmbreesNamesAndThisCpu) {
    // Embree would silently run SSE2 for a name it does not know.
    EXPECT_THROW(parse_spec("embree:isa=avx512skx"), SpecError);
    const std::vector<std::string> supported = embree_supported_isas();
    ASSERT_FALSE(supported.empty());
    EXPECT_EQ(supported.front(), "sse2") << "every x86-64 CPU has SSE2";
    const std::vector<std::string> order = {"sse2", "sse4.2", "avx", "avx2", "avx512"};
    auto at = order.begin();
    for (const std::string& isa : supported) {
        at = std::find(at, order.end(), isa);
        ASSERT_NE(at, order.end()) << isa << " out of order or unknown";
    }
    EXPECT_EQ(embree_native_isa(), supported.back());
    const Mesh mesh = plane_triangle();
    for (const std::string& isa : order) {
        if (std::find(supported.begin(), supported.end(), isa) != supported.end()) continue;
        try {
            make_accelerator("embree:isa=" + isa, mesh);
            FAIL() << isa << " is not supported here, yet Embree was made with it";
        } catch (const SpecError& e) {
            EXPECT_NE(std::string(e.what()).find("not supported by this CPU"), std::string::npos) << e.what();
        }
    }
}

TEST(Embree, EmptyMeshHitsNothing) {
    const auto embree = make_accelerator("embree", Mesh());
    const std::vector<Ray> rays = {{{0, 0, 0}, {1, 0, 0}}};
    std::vector<Hit> hits(1);
    embree->intersect(rays, hits);
    EXPECT_FALSE(hits[0].found());
}

}  // namespace
}  // namespace raybench
