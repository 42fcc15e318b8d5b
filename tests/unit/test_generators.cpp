// Mesh generators and ray kinds, checked against closed-form properties:
// counts, topology, radii, transforms, degeneracy (recomputed here in double),
// and the geometry of each ray kind.
#include <gtest/gtest.h>

#include "tests/unit/test_support.h"

#include <algorithm>

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <utility>

#include "accels/core/memory_budget.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/rays/ray_kinds.h"

namespace raybench {
namespace {

using Params = std::map<std::string, std::string>;
using testing::error_of;
using testing::same_mesh;

std::vector<std::string> generator_names() {
    std::vector<std::string> names;
    for (const GeneratorInfo& g : generator_registry()) names.push_back(g.name);
    return names;
}

// Parameters that make every generator depend on its seed.
Params seeded_params(const std::string& name) { return name == "sphere" ? Params{{"bumps", "0.2"}} : Params{}; }


Vec3d to_double(const Vec3f& v) { return Vec3d(v); }


TEST(Generators, ReachTheRequestedCountWithinTenPercent) {
    for (const std::string& name : generator_names())
        for (std::size_t tris : {20, 37, 100, 1000, 4567, 10000, 100000}) {
            const Mesh mesh = generate(name, tris, 1, {});
            EXPECT_NEAR(double(mesh.size()), double(tris), 0.1 * double(tris)) << name << " --tris " << tris;
            EXPECT_EQ(mesh.degenerate_count(), 0u) << name << " --tris " << tris;
        }
}

TEST(Generators, NeverRoundPastTheMostTheyMayMake) {
    // `gen menger --tris 100000000` made 104,497,152 triangles, over the cap,
    // and the grid-sized shapes round up to 2% past a count: each, asked for
    // at most its target, stays at or under it and within 10% of it.
    for (const GeneratorInfo& info : generator_registry()) {
        std::map<std::string, double> defaults;
        for (const ParamInfo& p : info.params) defaults[p.key] = std::stod(p.default_value);
        for (std::size_t tris : {20, 37, 100, 1000, 4567, 10000}) {  // each rounded past by one shape or more
            const std::size_t capped = info.make({tris, 1, defaults, tris}).size();
            EXPECT_LE(capped, tris) << info.name << " --tris " << tris;
            EXPECT_NEAR(double(capped), double(tris), 0.1 * double(tris)) << info.name << " --tris " << tris;
        }
    }
}

TEST(MemoryBudget, RefusesWhatTheMachineCannotHoldAndSaysHowMuch) {
    EXPECT_EQ(memory_shortfall(3'200'000'000, 1'100'000'000),
              "needs 3.2 GB, more than the 1.1 GB of memory available");
    EXPECT_FALSE(memory_shortfall(1'000, 1'000));
    EXPECT_FALSE(memory_shortfall(1'000, std::nullopt));  // unknown: not refused
    const std::optional<std::size_t> here = available_memory();
    ASSERT_TRUE(here) << "/proc/meminfo has no MemAvailable";
    EXPECT_GT(*here, std::size_t(1) << 24);  // this machine runs the tests in more than 16 MB
}

TEST(Generators, AreDeterministicPerSeed) {
    for (const std::string& name : generator_names()) {
        const Params set = seeded_params(name);
        const Mesh a = generate(name, 2000, 7, set), b = generate(name, 2000, 7, set), c = generate(name, 2000, 8, set);
        EXPECT_TRUE(same_mesh(a, b)) << name;
        EXPECT_FALSE(same_mesh(a, c)) << name;
    }
}

// Every directed edge used exactly once and its reverse present: each
// undirected edge then borders exactly two faces, wound oppositely.
void expect_closed_oriented_manifold(const Mesh& mesh) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    for (const TriangleIndices& t : mesh.indices())
        for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
    for (const auto& [edge, uses] : directed) {
        ASSERT_EQ(uses, 1) << "edge " << edge.first << "-" << edge.second;
        ASSERT_TRUE(directed.count({edge.second, edge.first})) << "edge " << edge.first << "-" << edge.second;
    }
}

// Divergence theorem: the volume enclosed by a closed oriented mesh.
double signed_volume(const Mesh& mesh) {
    double six_v = 0;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Triangle t = mesh.triangle(i);
        six_v += dot(to_double(t.p0), cross(to_double(t.p1), to_double(t.p2)));
    }
    return six_v / 6;
}

TEST(Sphere, IsAClosedOutwardOrientedManifoldOnItsRadius) {
    for (std::size_t tris : {20, 300, 5000}) {
        const double radius = 2.5;
        const Mesh mesh = generate("sphere", tris, 1, {{"radius", "2.5"}});
        SCOPED_TRACE(tris);
        expect_closed_oriented_manifold(mesh);
        for (const Vec3f& v : mesh.vertices()) ASSERT_NEAR(length(to_double(v)), radius, 1e-6 * radius);
        // An inscribed polyhedron: less than the ball, and close to it when fine.
        const double ball = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
        EXPECT_GT(signed_volume(mesh), 0);
        EXPECT_LT(signed_volume(mesh), ball);
        if (tris >= 5000) {
            EXPECT_GT(signed_volume(mesh), 0.99 * ball);
        }
    }
}

TEST(Registry, EveryGeneratorThatClaimsClosedIsAClosedOrientedManifold) {
    for (const GeneratorInfo& g : generator_registry())
        if (g.closed) {
            SCOPED_TRACE(g.name);
            expect_closed_oriented_manifold(generate(g.name, 2000, 5, {}));
        }
    EXPECT_TRUE(std::any_of(generator_registry().begin(), generator_registry().end(),
                            [](const GeneratorInfo& g) { return g.name == "sphere" && g.closed; }));
    EXPECT_TRUE(std::any_of(generator_registry().begin(), generator_registry().end(),
                            [](const GeneratorInfo& g) { return g.name == "soup" && !g.closed; }));
}

TEST(Sphere, BumpsDisplaceRadiallyWithinTheAmplitude) {
    const Mesh mesh = generate("sphere", 4000, 3, {{"bumps", "0.3"}});
    expect_closed_oriented_manifold(mesh);
    double lo = INFINITY, hi = 0;
    for (const Vec3f& v : mesh.vertices()) {
        lo = std::min(lo, length(to_double(v)));
        hi = std::max(hi, length(to_double(v)));
    }
    EXPECT_GE(lo, 0.7 - 1e-6);
    EXPECT_LE(hi, 1.3 + 1e-6);
    EXPECT_GT(hi - lo, 0.1);  // the bumps are really there
}

TEST(Terrain, IsAHeightFieldWoundUpwardsWithinItsHeight) {
    const double height = 0.4;
    const Mesh mesh = generate("terrain", 5000, 5, {{"height", "0.4"}, {"roughness", "0.7"}});
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3f& v : mesh.vertices()) {
        lo = std::min(lo, double(v.z));
        hi = std::max(hi, double(v.z));
    }
    EXPECT_GE(lo, -height);
    EXPECT_LE(hi, height);
    EXPECT_GT(hi - lo, 0.1 * height);
    // Shared vertices: a grid has about half as many vertices as triangles.
    EXPECT_LT(mesh.vertices().size(), mesh.size() / 2 + 2 * std::size_t(std::sqrt(double(mesh.size()))) + 2);
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Triangle t = mesh.triangle(i);
        const Vec3d n = cross(to_double(t.p1) - to_double(t.p0), to_double(t.p2) - to_double(t.p0));
        ASSERT_GT(n.z, 0) << "triangle " << i;
    }
}

TEST(Soup, StaysInTheCubeWithTrianglesOfTheGivenSize) {
    const double size = 0.1;
    const Mesh mesh = generate("soup", 3000, 2, {{"size", "0.1"}});
    EXPECT_EQ(mesh.vertices().size(), 3 * mesh.size());
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const AABB b = mesh.triangle(i).bounds();
        ASSERT_GE(b.lo.x, -1.0f);
        ASSERT_LE(b.hi.z, 1.0f);
        ASSERT_LE(max_component(b.extent()), float(2 * size));
    }
}

TEST(Generators, ScaleThenOffsetTransformTheBounds) {
    for (const std::string& name : generator_names())
        for (const auto& [scale, offset] : {std::pair{1e-3, 1e4}, std::pair{1e-6, 0.0}, std::pair{3.0, -1e7}}) {
            const Mesh plain = generate(name, 1000, 4, {});
            const Mesh moved = generate(name, 1000, 4, {{"scale", std::to_string(scale)}, {"offset", std::to_string(offset)}});
            SCOPED_TRACE(name + " scale " + std::to_string(scale) + " offset " + std::to_string(offset));
            ASSERT_EQ(moved.size(), plain.size());
            // Each coordinate is rounded once from the exact value; the plain
            // mesh's own rounding adds scale times a float ulp.
            const double tolerance = 4 * 0x1p-24 * (std::abs(offset) + scale * 2);
            for (int a = 0; a < 3; ++a) {
                EXPECT_NEAR(moved.bounds().lo[a], plain.bounds().lo[a] * scale + offset, tolerance);
                EXPECT_NEAR(moved.bounds().hi[a], plain.bounds().hi[a] * scale + offset, tolerance);
            }
        }
}

TEST(Generators, DegenerateFractionAddsThatManyZeroAreaTriangles) {
    for (const std::string& name : generator_names())
        for (double fraction : {0.1, 0.5, 1.0}) {
            const std::size_t tris = 1000;
            const auto expected = std::size_t(std::llround(fraction * double(tris)));
            const Mesh mesh = generate(name, tris, 9, {{"degenerate", std::to_string(fraction)}});
            SCOPED_TRACE(name + " degenerate=" + std::to_string(fraction));
            EXPECT_NEAR(double(mesh.size()), double(tris), 0.1 * double(tris));
            EXPECT_EQ(mesh.degenerate_count(), expected);
            // Recomputed here: zero area, in double on the float vertices.
            std::vector<std::size_t> degenerate;
            for (std::size_t i = 0; i < mesh.size(); ++i) {
                const Triangle t = mesh.triangle(i);
                const Vec3d n = cross(to_double(t.p1) - to_double(t.p0), to_double(t.p2) - to_double(t.p0));
                if (n == Vec3d{}) degenerate.push_back(i);
            }
            ASSERT_EQ(degenerate.size(), expected);
            // Mixed in, not appended: spread from the start to the end.
            EXPECT_LT(degenerate.front(), mesh.size() / 4);
            EXPECT_GT(degenerate.back(), 3 * mesh.size() / 4);
            // Both kinds: some repeat a vertex index, some are collinear with three distinct ones.
            if (expected > 1) {
                int repeated = 0, collinear = 0;
                for (std::size_t i : degenerate) {
                    const TriangleIndices& t = mesh.indices()[i];
                    (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ? repeated : collinear) += 1;
                }
                EXPECT_GT(repeated, 0);
                EXPECT_GT(collinear, 0);
            }
        }
}

TEST(Generators, DegenerateTrianglesStayDegenerateFarFromTheOrigin) {
    const Mesh mesh = generate("soup", 1000, 9, {{"degenerate", "0.2"}, {"offset", "1234567"}, {"scale", "0.37"}});
    EXPECT_GE(mesh.degenerate_count(), 200u);
}

TEST(Generators, RejectBadRequestsNamingTheProblem) {
    const std::string unknown = error_of<GeneratorError>([] { generate("cube", 100, 1, {}); });
    EXPECT_NE(unknown.find("cube"), std::string::npos) << unknown;
    for (const std::string& name : generator_names()) EXPECT_NE(unknown.find(name), std::string::npos) << unknown;

    const std::string zero = error_of<GeneratorError>([] { generate("sphere", 0, 1, {}); });
    EXPECT_NE(zero.find("--tris"), std::string::npos) << zero;

    const std::string key = error_of<GeneratorError>([] { generate("terrain", 100, 1, {{"radius", "1"}}); });
    for (const char* expected : {"radius", "roughness", "height", "scale", "offset", "degenerate"})
        EXPECT_NE(key.find(expected), std::string::npos) << key;

    for (const auto& kv : std::vector<std::pair<std::string, std::string>>{
             {"scale", "abc"}, {"scale", "1.5x"}, {"offset", ""}, {"bumps", "nan"}, {"radius", "inf"},
             {"scale", "-1"}, {"scale", "0"}, {"offset", "2e7"}, {"degenerate", "1.01"}, {"bumps", "0.9"}}) {
        const auto& [k, v] = kv;  // clang before 16 cannot capture a structured binding: the lambda takes kv
        const std::string message = error_of<GeneratorError>([&] { generate("sphere", 100, 1, {kv}); });
        // The one wording of every parameter schema (accels/core/params.h).
        EXPECT_NE(message.find("generator 'sphere': bad value '" + v + "' for '" + k + "'"), std::string::npos)
            << message;
    }
}

double distance_to_line(const Ray& r, const Vec3d& p) {
    const Vec3d d = normalize(to_double(r.dir));
    const Vec3d w = p - to_double(r.org);
    return length(w - d * dot(w, d));
}

TEST(RayKinds, RandomIsIsotropicFromTheEnlargedBounds) {
    const Mesh mesh = generate("terrain", 2000, 1, {{"height", "0"}});  // flat in z
    const std::vector<Ray> rays = generate_rays("random", mesh, 10000, 3);
    ASSERT_EQ(rays.size(), 10000u);
    Vec3d mean{}, squares{};
    AABBT<double> origins;
    for (const Ray& r : rays) {
        ASSERT_NEAR(length(to_double(r.dir)), 1.0, 1e-6);
        EXPECT_EQ(r.tmin, 0.0f);
        EXPECT_EQ(r.tmax, INFINITY);
        mean += to_double(r.dir) * 1e-4;
        squares += to_double(r.dir) * to_double(r.dir) * 1e-4;
        origins.extend(to_double(r.org));
    }
    EXPECT_LT(length(mean), 0.03);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(squares[a], 1.0 / 3.0, 0.02);
    // The terrain spans [-1, 1] in x and y: enlarged by half, [-1.5, 1.5].
    EXPECT_LT(origins.lo.x, -1.4);
    EXPECT_GT(origins.hi.y, 1.4);
    EXPECT_GE(origins.lo.x, -1.5);
    EXPECT_LE(origins.hi.y, 1.5);
    EXPECT_GT(origins.extent().z, 0.1);  // the flat axis still has extent
}

TEST(RayKinds, InsideRaysStartInsideTheSphere) {
    const Mesh mesh = generate("sphere", 2000, 1, {{"bumps", "0.2"}, {"offset", "50"}});
    const std::vector<Ray> rays = generate_rays("inside", mesh, 1000, 5);
    ASSERT_EQ(rays.size(), 1000u);
    Vec3d mean{};
    for (const Ray& r : rays) {
        ASSERT_LT(length(to_double(r.org) - Vec3d{50, 50, 50}), 0.8);
        ASSERT_NEAR(length(to_double(r.dir)), 1.0, 1e-6);
        mean += to_double(r.dir) * 1e-3;
    }
    EXPECT_LT(length(mean), 0.1);
}

TEST(RayKinds, CameraRaysShareAnEyeOutsideAndAimAtTheCentre) {
    const Mesh mesh = generate("sphere", 2000, 1, {{"offset", "-3"}});
    const std::size_t count = 1000;  // not a square: the last row is partial
    const std::vector<Ray> rays = generate_rays("camera", mesh, count, 1);
    ASSERT_EQ(rays.size(), count);
    const Vec3d centre(mesh.bounds().center());
    const Vec3d eye = to_double(rays[0].org);
    EXPECT_GT(length(eye - centre), std::sqrt(3.0));  // outside the bounds [-4, -2]^3
    double nearest = INFINITY, farthest = 0, largest_step = 0;
    for (std::size_t i = 0; i < count; ++i) {
        ASSERT_EQ(rays[i].org, rays[0].org);
        const double d = distance_to_line(rays[i], centre);
        nearest = std::min(nearest, d);
        farthest = std::max(farthest, d);
        ASSERT_GT(dot(to_double(rays[i].dir), centre - eye), 0) << "ray " << i << " looks away";
        if (i > 0) largest_step = std::max(largest_step, length(to_double(rays[i].dir) - to_double(rays[i - 1].dir)));
    }
    // The bounding sphere of the bounds has radius sqrt(3): the image covers it
    // and the pixels nearest the middle pass close to the centre.
    EXPECT_LT(nearest, 0.1 * std::sqrt(3.0));
    EXPECT_LT(farthest, 2 * std::sqrt(3.0));
    EXPECT_GT(farthest, 0.5 * std::sqrt(3.0));
    // Coherent: neighbours differ by at most a row's sweep back.
    EXPECT_LT(largest_step, 1.0);

    // An odd square image has a middle pixel, whose ray goes through the centre.
    const std::vector<Ray> odd = generate_rays("camera", mesh, 31 * 31, 1);
    EXPECT_LT(distance_to_line(odd[31 * 31 / 2], centre), 1e-5);
}

TEST(RayKinds, AreDeterministicPerSeed) {
    const Mesh mesh = generate("soup", 500, 1, {});
    for (const RayKindInfo& kind : ray_kind_registry()) {
        const auto a = generate_rays(kind.name, mesh, 300, 11), b = generate_rays(kind.name, mesh, 300, 11);
        for (std::size_t i = 0; i < a.size(); ++i) {
            ASSERT_EQ(a[i].org, b[i].org) << kind.name;
            ASSERT_EQ(a[i].dir, b[i].dir) << kind.name;
        }
    }
    EXPECT_NE(generate_rays("random", mesh, 10, 1)[0].org, generate_rays("random", mesh, 10, 2)[0].org);
    EXPECT_NE(generate_rays("inside", mesh, 10, 1)[0].dir, generate_rays("inside", mesh, 10, 2)[0].dir);
}

TEST(RayKinds, RejectBadRequests) {
    const Mesh mesh = generate("sphere", 100, 1, {});
    const std::string unknown = error_of<RayKindError>([&] { generate_rays("laser", mesh, 10, 1); });
    EXPECT_NE(unknown.find("laser"), std::string::npos) << unknown;
    for (const RayKindInfo& kind : ray_kind_registry()) EXPECT_NE(unknown.find(kind.name), std::string::npos) << unknown;
    EXPECT_NE(error_of<RayKindError>([&] { generate_rays("random", mesh, 0, 1); }).find("count"), std::string::npos);
    EXPECT_NE(error_of<RayKindError>([&] { generate_rays("inside", Mesh(), 10, 1); }).find("mesh"), std::string::npos);
}

}  // namespace
}  // namespace raybench
