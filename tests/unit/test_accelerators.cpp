// Conventions every registered structure must keep (DESIGN.md, Conventions),
// and the brute-force kernels against the double-precision brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "accels/spec.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "tests/unit/agreement.h"

using namespace raybench;
using namespace raybench::testing;

namespace {

std::vector<std::string> registered_names() {
    std::vector<std::string> names;
    for (const AcceleratorInfo& info : accelerator_registry()) names.push_back(info.name);
    return names;
}

/// The external engines cannot order equal-t hits by primitive index.
bool breaks_ties_by_index(const std::string& name) { return info_of(parse_spec(name)).traits.in_house; }

/// Embree's fast (non-robust) triangle test, the registry's default, rejects
/// a hit at exactly tnear on every ISA: the one exception. How its robust
/// test treats the ends depends on the ISA (test_embree measures it, and the
/// stability catalogue's case 14 for every `isa=`).
bool includes_tmin(const std::string& spec) { return spec != "embree"; }

class EveryAccelerator : public ::testing::TestWithParam<std::string> {
protected:
    Hit closest(const Mesh& mesh, const Ray& r) const {
        const auto accel = make_accelerator(GetParam(), mesh);
        Hit h;
        accel->intersect(std::span(&r, 1), std::span(&h, 1));
        return h;
    }
    bool any(const Mesh& mesh, const Ray& r) const {
        const auto accel = make_accelerator(GetParam(), mesh);
        std::uint8_t o = 0;
        accel->occluded(std::span(&r, 1), std::span(&o, 1));
        return o != 0;
    }
};

const Mesh quad({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});

TEST_P(EveryAccelerator, EmptyMeshHitsNothing) {
    const Mesh empty;
    EXPECT_FALSE(closest(empty, Ray{{0, 0, 1}, {0, 0, -1}}).found());
    EXPECT_FALSE(any(empty, Ray{{0, 0, 1}, {0, 0, -1}}));
}

TEST_P(EveryAccelerator, UntraceableRaysHitNothing) {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = INFINITY;
    const Ray bad[] = {
        {{nan, 0.5f, 1}, {0, 0, -1}},        {{0.5f, 0.5f, 1}, {0, nan, -1}},
        {{inf, 0.5f, 1}, {0, 0, -1}},        {{0.5f, 0.5f, 1}, {0, 0, -inf}},
        {{0.5f, 0.5f, 1}, {0, 0, 0}},        {{0.5f, 0.5f, 1}, {0, 0, -1}, 2.0f, 1.0f},
        {{0.5f, 0.5f, 1}, {0, 0, -1}, nan},  {{0.5f, 0.5f, 1}, {0, 0, -1}, 0, nan},
        // Finite, and each would hit the quad, but beyond max_magnitude
        // (Embree aborts on components beyond 1.844e18).
        {{0.5f, 0.5f, 1}, {0, 0, -1e19f}},   {{0.5f, 0.5f, 1e19f}, {0, 0, -1}},
    };
    for (const Ray& r : bad) {
        EXPECT_FALSE(closest(quad, r).found());
        EXPECT_FALSE(any(quad, r));
    }
}

TEST_P(EveryAccelerator, BothEndsOfTheIntervalAreIncluded) {
    // The quad lies at z = 0; from z = 1 straight down the hit is at t = 1.
    for (auto [tmin, tmax, expected] : {std::tuple{0.0f, 1.0f, true}, {1.0f, INFINITY, true}, {1.0f, 1.0f, true},
                                        {0.0f, 0.999f, false}, {1.001f, INFINITY, false}, {-0.0f, INFINITY, true}}) {
        if (tmin == 1.0f && !includes_tmin(GetParam())) continue;
        const Ray r{{0.3f, 0.6f, 1}, {0, 0, -1}, tmin, tmax};
        const Hit h = closest(quad, r);
        EXPECT_EQ(h.found(), expected) << tmin << " " << tmax;
        EXPECT_EQ(any(quad, r), expected) << tmin << " " << tmax;
        if (expected) {
            EXPECT_FLOAT_EQ(h.t, 1.0f);
        }
    }
}

TEST_P(EveryAccelerator, ZeroAreaTrianglesAreNeverHit) {
    // Triangle 0 is a point, 1 a segment, 2 the real one below both.
    const Mesh mesh({{0.5f, 0.5f, 1}, {0, 0, 1}, {1, 1, 1}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}},
                    {{0, 0, 0}, {1, 0, 2}, {3, 4, 5}});
    ASSERT_EQ(mesh.degenerate_count(), 2u);
    const Hit h = closest(mesh, Ray{{0.25f, 0.25f, 2}, {0, 0, -1}});
    ASSERT_TRUE(h.found());
    EXPECT_EQ(h.prim, 2);
    EXPECT_FLOAT_EQ(h.t, 2.0f);
    EXPECT_FALSE(any(mesh, Ray{{0.25f, 0.25f, 2}, {0, 0, -1}, 0, 1.5f}));
}

TEST_P(EveryAccelerator, TiesGoToTheLowerPrimitiveIndex) {
    // The same triangle three times, and a ray exactly on the quad's diagonal:
    // the external engines answer one of the tied primitives, every in-house
    // structure the lowest.
    const Mesh dup({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {1, 2, 0}, {0, 1, 2}});
    const Hit on_dup = closest(dup, Ray{{0.2f, 0.2f, 1}, {0, 0, -1}}),
              on_diagonal = closest(quad, Ray{{0.5f, 0.5f, 1}, {0, 0, -1}});
    ASSERT_TRUE(on_dup.found() && on_diagonal.found());
    EXPECT_FLOAT_EQ(on_dup.t, 1.0f);
    EXPECT_FLOAT_EQ(on_diagonal.t, 1.0f);
    if (breaks_ties_by_index(GetParam())) {
        EXPECT_EQ(on_dup.prim, 0);
        EXPECT_EQ(on_diagonal.prim, 0);
    } else {
        EXPECT_TRUE(on_dup.prim >= 0 && on_dup.prim <= 2) << on_dup.prim;
        EXPECT_TRUE(on_diagonal.prim == 0 || on_diagonal.prim == 1) << on_diagonal.prim;
    }
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryAccelerator, ::testing::ValuesIn(registered_names()),
                         [](const auto& info) { return info.param; });

// Each float kernel through brute force against brute force in double.
class BruteKernels : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(BruteKernels, AgreeWithDoublePrecisionUpToEdgeGrazingRays) {
    const auto& [generator, kernel] = GetParam();
    const Mesh mesh = generate(generator, 2000, 7, {});
    const std::vector<Ray> rays = generate_rays("random", mesh, 3000, 11);
    const Answers reference = brute_answers(mesh, rays, "mt64"), candidate = brute_answers(mesh, rays, kernel);
    const auto diffs = closest_disagreements(candidate.closest, reference.closest);
    EXPECT_LE(diffs.size(), rays.size() / 100);
    expect_only_edge_disagreements(mesh, rays, diffs, 1e-4 * mesh.bounds().diagonal());
    const auto any_diffs = any_disagreements(candidate.any, reference.any);
    EXPECT_LE(any_diffs.size(), rays.size() / 100);
}

INSTANTIATE_TEST_SUITE_P(Generators, BruteKernels,
                         ::testing::Combine(::testing::Values("sphere", "soup", "terrain"),
                                            ::testing::Values("mt", "wt", "mt64")),
                         [](const auto& info) {
                             return std::get<0>(info.param) + "_" + std::get<1>(info.param);
                         });

struct Leaks {
    std::size_t misses, rays;
};

/// Rays from the centre of a closed sphere exactly through every vertex and
/// every edge midpoint: each must hit. Counts those that miss.
Leaks sphere_leaks(const std::string& spec, double offset) {
    const Mesh mesh = generate("sphere", 1500, 3, {{"offset", std::to_string(offset)}});
    const Vec3f centre = mesh.bounds().center();
    std::vector<Ray> rays;
    for (const Vec3f& v : mesh.vertices()) rays.push_back({centre, v - centre});
    for (const TriangleIndices& t : mesh.indices())
        for (int e = 0; e < 3; ++e) {
            const Vec3f mid = (mesh.vertices()[t[e]] + mesh.vertices()[t[(e + 1) % 3]]) * 0.5f;
            rays.push_back({centre, mid - centre});
        }
    const auto accel = make_accelerator(spec, mesh);
    std::vector<std::uint8_t> hit(rays.size());
    accel->occluded(rays, hit);
    std::vector<Hit> closest(rays.size());
    accel->intersect(rays, closest);
    std::size_t leaks = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) leaks += !hit[i] || !closest[i].found();
    std::cout << "[ leaks    ] " << spec << " offset " << offset << ": " << leaks << " of " << rays.size()
              << " rays\n";
    return {leaks, rays.size()};
}

TEST(Watertightness, WatertightKernelNeverLeaksFromInsideAClosedSphere) {
    for (double offset : {0.0, 1e3, 1e6}) EXPECT_EQ(sphere_leaks("brute:kernel=wt", offset).misses, 0u) << offset;
}

TEST(Watertightness, MollerTrumboreLeaksAreCountedAndBounded) {
    // Möller–Trumbore has no watertightness guarantee: its leak count is the
    // speed-accuracy trade the reports plot, printed here, not hidden. Every
    // ray passes through a vertex or an edge, where rounding may push a hit
    // just outside both triangles; measured here, float MT leaks on about 6%
    // of such rays at the origin and double MT on about 0.2%. Far more would
    // mean a broken kernel rather than an inexact one.
    for (double offset : {0.0, 1e3, 1e6}) {
        const Leaks mt = sphere_leaks("brute:kernel=mt", offset), mt64 = sphere_leaks("brute:kernel=mt64", offset);
        EXPECT_LE(mt.misses, mt.rays / 8) << "offset " << offset;
        EXPECT_LE(mt64.misses, mt64.rays / 100) << "offset " << offset;
    }
}

}  // namespace
