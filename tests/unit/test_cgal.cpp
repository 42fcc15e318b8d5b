// The CGAL AABB_tree adapter against the double-precision brute force and
// against closed-form answers, for both of CGAL's kernels.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "accels/accelerator.h"
#include "accels/spec.h"
#include "tests/unit/agreement.h"

namespace raybench {
namespace {

using testing::Answers;
using testing::answers;
using testing::any_disagreements;
using testing::closest_disagreements;
using testing::expect_only_edge_disagreements;

constexpr double kPi = 3.14159265358979323846;

/// A closed latitude/longitude sphere: a triangle fan at each pole, two
/// triangles per quad elsewhere.
Mesh uv_sphere(int stacks, int slices, Vec3f centre, float radius) {
    std::vector<Vec3f> v;
    std::vector<TriangleIndices> t;
    v.push_back(centre + Vec3f{0, 0, radius});
    for (int i = 1; i < stacks; ++i) {
        const double theta = kPi * i / stacks;
        for (int j = 0; j < slices; ++j) {
            const double phi = 2 * kPi * j / slices;
            v.push_back(centre + Vec3f(Vec3d{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                             std::cos(theta)} * double(radius)));
        }
    }
    v.push_back(centre - Vec3f{0, 0, radius});
    const auto ring = [&](int i, int j) { return std::uint32_t(1 + (i - 1) * slices + (j % slices)); };
    const std::uint32_t south = std::uint32_t(v.size() - 1);
    for (int j = 0; j < slices; ++j) {
        t.push_back({0, ring(1, j), ring(1, j + 1)});
        for (int i = 1; i + 1 < stacks; ++i) {
            t.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
            t.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
        }
        t.push_back({ring(stacks - 1, j), south, ring(stacks - 1, j + 1)});
    }
    return Mesh(std::move(v), std::move(t));
}

/// Independent triangles of random size and orientation in the unit cube.
Mesh triangle_soup(int count, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0, 1), side(-0.15f, 0.15f);
    std::vector<Vec3f> v;
    std::vector<TriangleIndices> t;
    for (int i = 0; i < count; ++i) {
        const Vec3f c{unit(rng), unit(rng), unit(rng)};
        const std::uint32_t base = std::uint32_t(v.size());
        for (int k = 0; k < 3; ++k) v.push_back(c + Vec3f{side(rng), side(rng), side(rng)});
        t.push_back({base, base + 1, base + 2});
    }
    return Mesh(std::move(v), std::move(t));
}

/// z = f(x, y) over [0, 2]^2 on an n x n grid of quads.
Mesh height_field(int n) {
    std::vector<Vec3f> v;
    std::vector<TriangleIndices> t;
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
            const double x = 2.0 * i / n, y = 2.0 * j / n;
            v.push_back(Vec3f(Vec3d{x, y, 0.3 * std::sin(3 * x) * std::cos(2 * y)}));
        }
    const auto at = [&](int i, int j) { return std::uint32_t(i * (n + 1) + j); };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            t.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            t.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return Mesh(std::move(v), std::move(t));
}

/// Rays from a box around the mesh towards random points inside it, with
/// unnormalised directions (t is in units of dir). With `bounded`, each ray
/// also gets a random [tmin, tmax] that cuts some of its hits away.
std::vector<Ray> random_rays(const Mesh& mesh, int count, std::uint32_t seed, bool bounded) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(0, 1);
    const AABB b = mesh.bounds();
    const Vec3f e = b.extent();
    const auto point_in = [&](float margin) {
        return Vec3f{b.lo.x - margin * e.x + (1 + 2 * margin) * e.x * unit(rng),
                     b.lo.y - margin * e.y + (1 + 2 * margin) * e.y * unit(rng),
                     b.lo.z - margin * e.z + (1 + 2 * margin) * e.z * unit(rng)};
    };
    std::vector<Ray> rays;
    for (int i = 0; i < count; ++i) {
        Ray r;
        r.org = point_in(0.5f);
        r.dir = (point_in(0) - r.org) * (0.25f + 4 * unit(rng));
        if (bounded) {
            r.tmin = 0.3f * unit(rng);
            r.tmax = r.tmin + 0.8f * unit(rng);
        }
        rays.push_back(r);
    }
    return rays;
}

/// Both of CGAL's kernels, each with its share of the rays: epeck builds lazy
/// exact numbers at every box its traversal visits (about 15x slower than
/// epick), so it gets fewer to keep the sanitizer run short.
struct CgalKernel {
    const char* spec;
    int random_rays;
    int leak_sphere_stacks;
};
const CgalKernel kKernels[] = {{"cgal:kernel=epick", 600, 32}, {"cgal:kernel=epeck", 150, 10}};

struct Scene {
    std::string name;
    Mesh mesh;
};

std::vector<Scene> scenes() {
    std::vector<Scene> s;
    s.push_back({"sphere", uv_sphere(24, 40, {0.1f, 0.2f, 0.3f}, 1.0f)});
    s.push_back({"soup", triangle_soup(800, 7)});
    s.push_back({"height_field", height_field(20)});
    return s;
}

TEST(Cgal, ClosestAndAnyAgreeWithDoubleBruteForce) {
    for (const Scene& scene : scenes()) {
        const auto reference = make_accelerator("brute:kernel=mt64", scene.mesh);
        const double diagonal = scene.mesh.bounds().diagonal();
        for (const CgalKernel& kernel : kKernels) {
            const auto cgal = make_accelerator(kernel.spec, scene.mesh);
            for (bool bounded : {false, true}) {
                SCOPED_TRACE(scene.name + " " + kernel.spec + (bounded ? " bounded" : " unbounded"));
                const std::vector<Ray> rays = random_rays(scene.mesh, kernel.random_rays, 11, bounded);
                const Answers cgal_answers = answers(*cgal, rays), expected_answers = answers(*reference, rays);
                const std::vector<Hit>&got = cgal_answers.closest, &expected = expected_answers.closest;
                const auto diffs = closest_disagreements(got, expected);
                EXPECT_LE(diffs.size(), rays.size() / 100);
                expect_only_edge_disagreements(scene.mesh, rays, diffs, 1e-6 * diagonal);

                // Where both hit the same triangle, t, u and v are the same
                // point to within float rounding of the two computations.
                std::size_t hits = 0;
                for (std::size_t i = 0; i < rays.size(); ++i) {
                    if (!got[i].found() || got[i].prim != expected[i].prim) continue;
                    ++hits;
                    EXPECT_NEAR(got[i].t, expected[i].t, 1e-5f * std::max(1.0f, expected[i].t)) << "ray " << i;
                    EXPECT_NEAR(got[i].u, expected[i].u, 1e-4f) << "ray " << i;
                    EXPECT_NEAR(got[i].v, expected[i].v, 1e-4f) << "ray " << i;
                    EXPECT_GE(got[i].t, rays[i].tmin);
                    EXPECT_LE(got[i].t, rays[i].tmax);
                }
                EXPECT_GT(hits, rays.size() / 10);  // the rays do reach the mesh

                // An any-hit disagreement must also be a ray grazing an edge of
                // the triangle one of the two structures reports for it.
                for (std::size_t i : any_disagreements(cgal_answers.any, expected_answers.any)) {
                    double dist = INFINITY;
                    for (const Hit& h : {got[i], expected[i]})
                        if (h.found()) dist = std::min(dist, testing::edge_distance(scene.mesh, h.prim, rays[i]));
                    EXPECT_LE(dist, 1e-6 * diagonal) << "any-hit disagreement on ray " << i;
                }
            }
        }
    }
}

TEST(Cgal, NoLeakThroughVerticesAndEdgesOfAClosedSphere) {
    const Vec3f centre{0.1f, 0.2f, 0.3f};
    for (const CgalKernel& kernel : kKernels) {
        const int stacks = kernel.leak_sphere_stacks;
        const Mesh mesh = uv_sphere(stacks, stacks * 3 / 2, centre, 1.0f);
        std::vector<Ray> rays;
        std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
        for (const Vec3f& v : mesh.vertices()) rays.push_back({centre, v - centre});
        for (const TriangleIndices& t : mesh.indices())
            for (int k = 0; k < 3; ++k) edges.insert(std::minmax(t[k], t[(k + 1) % 3]));
        for (const auto& [a, b] : edges)
            rays.push_back({centre, (mesh.vertices()[a] + mesh.vertices()[b]) * 0.5f - centre});

        const auto cgal = make_accelerator(kernel.spec, mesh);
        std::vector<Hit> hits(rays.size());
        cgal->intersect(rays, hits);
        std::size_t misses = 0;
        for (const Hit& h : hits) misses += !h.found();
        std::printf("%s: %zu of %zu rays through vertices and edge midpoints leak\n", kernel.spec, misses,
                    rays.size());
        EXPECT_EQ(misses, 0u) << kernel.spec;  // measured: none, with either kernel
    }
}

/// Two unit right triangles in the planes z = 0 (index 0) and z = 1 (index 1).
Mesh two_parallel_triangles() {
    return Mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {{0, 1, 2}, {3, 4, 5}});
}

TEST(Cgal, HonoursTminAndTmaxInclusively) {
    const Mesh mesh = two_parallel_triangles();
    // From z = -1 with |dir| = 2: the planes are crossed at t = 0.5 and t = 1.
    const Vec3f org{0.25f, 0.5f, -1}, dir{0, 0, 2};
    struct Case {
        float tmin, tmax;
        std::int32_t prim;  // -1: no hit
        float t;
    };
    const Case cases[] = {
        {0, INFINITY, 0, 0.5f}, {0.75f, INFINITY, 1, 1.0f}, {0.75f, 0.9f, -1, 0},  {0.75f, 1.0f, 1, 1.0f},
        {0.5f, 0.5f, 0, 0.5f},  {0.6f, 0.6f, -1, 0},         {1.0f, 1.0f, 1, 1.0f}, {1.25f, INFINITY, -1, 0},
        {-5, 0.4f, -1, 0},      {-5, 5, 0, 0.5f},
    };
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        const auto cgal = make_accelerator(spec, mesh);
        for (const Case& c : cases) {
            SCOPED_TRACE(std::string(spec) + " tmin " + std::to_string(c.tmin) + " tmax " + std::to_string(c.tmax));
            const Ray ray{org, dir, c.tmin, c.tmax};
            std::vector<Hit> hit(1);
            std::vector<std::uint8_t> occluded(1);
            cgal->intersect(std::span(&ray, 1), hit);
            cgal->occluded(std::span(&ray, 1), occluded);
            EXPECT_EQ(hit[0].prim, c.prim);
            EXPECT_EQ(occluded[0], c.prim >= 0);
            if (c.prim >= 0) {
                EXPECT_FLOAT_EQ(hit[0].t, c.t);
                EXPECT_FLOAT_EQ(hit[0].u, 0.25f);  // weight of (1, 0, z): x
                EXPECT_FLOAT_EQ(hit[0].v, 0.5f);   // weight of (0, 1, z): y
            }
        }
    }
}

TEST(Cgal, RayInTheTrianglesPlaneReportsTheNearerEnd) {
    const Mesh mesh = two_parallel_triangles();
    struct Case {
        Ray ray;
        float t, u, v;
    };
    // In the plane z = 0 along y = 0.25 the triangle spans x in [0, 0.75].
    const Case cases[] = {
        {{{-1, 0.25f, 0}, {1, 0, 0}}, 1.0f, 0.0f, 0.25f},
        {{{2, 0.25f, 0}, {-2, 0, 0}}, 0.625f, 0.75f, 0.25f},
        {{{0.5f, 0.25f, 0}, {1, 0, 0}}, 0.0f, 0.5f, 0.25f},  // starts inside: t = 0
    };
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        const auto cgal = make_accelerator(spec, mesh);
        for (const Case& c : cases) {
            std::vector<Hit> hit(1);
            cgal->intersect(std::span(&c.ray, 1), hit);
            ASSERT_EQ(hit[0].prim, 0) << spec;
            EXPECT_NEAR(hit[0].t, c.t, 1e-6f) << spec;
            EXPECT_NEAR(hit[0].u, c.u, 1e-6f) << spec;
            EXPECT_NEAR(hit[0].v, c.v, 1e-6f) << spec;
        }
    }
}

TEST(Cgal, DegenerateTrianglesAreCountedAndNeverHit) {
    // 0: a real triangle; 1: repeated vertex; 2: three collinear vertices;
    // 3: all three vertices equal; 4: another real triangle behind 0.
    const Mesh mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5f, 0.5f, 0}, {0.25f, 0.25f, 0}, {0, 0, 1}, {1, 0, 1},
                     {0, 1, 1}},
                    {{0, 1, 2}, {0, 1, 1}, {0, 4, 3}, {3, 3, 3}, {5, 6, 7}});
    ASSERT_EQ(mesh.degenerate_count(), 3u);
    std::vector<Ray> rays;
    // Along the collinear triangle's line, in its plane, through the repeated
    // vertex and at the point triangle, from both sides of the plane.
    rays.push_back({{-1, -1, 0}, {1, 1, 0}});
    rays.push_back({{0.5f, 0.5f, -1}, {0, 0, 1}});
    rays.push_back({{0.5f, 0.5f, 2}, {0, 0, -1}});
    rays.push_back({{1, 0, -1}, {0, 0, 1}});
    rays.push_back({{0.25f, 0.25f, 2}, {0, 0, -1}});
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        const auto cgal = make_accelerator(spec, mesh);
        EXPECT_EQ(cgal->stats().degenerate_triangles, 3u);
        EXPECT_EQ(cgal->stats().leaves, 2u);
        std::vector<Hit> hits(rays.size());
        std::vector<std::uint8_t> occluded(rays.size());
        cgal->intersect(rays, hits);
        cgal->occluded(rays, occluded);
        for (std::size_t i = 0; i < rays.size(); ++i) {
            EXPECT_TRUE(hits[i].prim == -1 || !mesh.is_degenerate(std::size_t(hits[i].prim))) << spec << " ray " << i;
            EXPECT_EQ(occluded[i], hits[i].found()) << spec << " ray " << i;
        }
        // The ray through (0.25, 0.25) from above meets triangle 4 first.
        EXPECT_EQ(hits[4].prim, 4) << spec;
        EXPECT_FLOAT_EQ(hits[4].t, 1.0f) << spec;
    }
}

TEST(Cgal, MeshesWithNoneOrOneHittableTriangle) {
    const Mesh only_degenerate({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {{0, 1, 2}, {0, 0, 0}});
    const Mesh single({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 0}, {0, 1, 2}});
    const Ray down{{0.2f, 0.2f, 1}, {0, 0, -1}};
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        std::vector<Hit> hit(1);
        std::vector<std::uint8_t> occluded(1);
        const auto none = make_accelerator(spec, only_degenerate);
        none->intersect(std::span(&down, 1), hit);
        none->occluded(std::span(&down, 1), occluded);
        EXPECT_FALSE(hit[0].found());
        EXPECT_EQ(occluded[0], 0);
        EXPECT_EQ(none->stats().degenerate_triangles, 2u);

        const auto one = make_accelerator(spec, single);
        one->intersect(std::span(&down, 1), hit);
        one->occluded(std::span(&down, 1), occluded);
        EXPECT_EQ(hit[0].prim, 1);
        EXPECT_FLOAT_EQ(hit[0].t, 1.0f);
        EXPECT_EQ(occluded[0], 1);
    }
}

TEST(Cgal, UntraceableRaysHitNothing) {
    const Mesh mesh = two_parallel_triangles();
    const float nan = std::nanf("");
    const Vec3f org{0.25f, 0.25f, -1}, dir{0, 0, 1};
    const std::vector<Ray> rays = {
        {{nan, 0.25f, -1}, dir}, {org, {0, nan, 1}},        {org, dir, nan, INFINITY}, {org, dir, 0, nan},
        {org, dir, 2, 1},        {org, {0, 0, 0}},          {{INFINITY, 0, 0}, dir},   {org, {0, 0, INFINITY}},
    };
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        const auto cgal = make_accelerator(spec, mesh);
        std::vector<Hit> hits(rays.size());
        std::vector<std::uint8_t> occluded(rays.size(), 1);
        cgal->intersect(rays, hits);
        cgal->occluded(rays, occluded);
        for (std::size_t i = 0; i < rays.size(); ++i) {
            EXPECT_FALSE(hits[i].found()) << spec << " ray " << i;
            EXPECT_EQ(occluded[i], 0) << spec << " ray " << i;
        }
    }
}

TEST(Cgal, DirectionFarBelowTheOriginsPrecision) {
    // org + dir rounds back to org in double: the adapter must still form a ray.
    const Mesh mesh({{0, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 1, 2}});
    const Ray ray{{1e6f, 0.25f, 0.5f}, {-1e-12f, 0, 0}};
    const double t = 1e6 / double(-ray.dir.x);  // closed form, in units of dir
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        const auto cgal = make_accelerator(spec, mesh);
        std::vector<Hit> hit(1);
        std::vector<std::uint8_t> occluded(1);
        cgal->intersect(std::span(&ray, 1), hit);
        cgal->occluded(std::span(&ray, 1), occluded);
        ASSERT_EQ(hit[0].prim, 0) << spec;
        EXPECT_NEAR(hit[0].t / t, 1.0, 1e-6) << spec;
        EXPECT_NEAR(hit[0].u, 0.25f, 1e-6f) << spec;
        EXPECT_NEAR(hit[0].v, 0.5f, 1e-6f) << spec;
        EXPECT_EQ(occluded[0], 1) << spec;
    }
}

TEST(Cgal, ConcurrentBatchesGiveTheSingleThreadedAnswers) {
    const Mesh mesh = uv_sphere(24, 40, {0, 0, 0}, 1.0f);
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        const std::vector<Ray> rays = random_rays(mesh, kernel.random_rays, 5, false);
        const auto cgal = make_accelerator(spec, mesh);
        std::vector<Hit> serial(rays.size()), parallel(rays.size());
        cgal->intersect(rays, serial);
        const std::size_t half = rays.size() / 2;
        std::thread other([&] { cgal->intersect(std::span(rays).first(half), std::span(parallel).first(half)); });
        cgal->intersect(std::span(rays).subspan(half), std::span(parallel).subspan(half));
        other.join();
        for (std::size_t i = 0; i < rays.size(); ++i) {
            EXPECT_EQ(parallel[i].prim, serial[i].prim) << spec << " ray " << i;
            EXPECT_EQ(parallel[i].t, serial[i].t) << spec << " ray " << i;
        }
    }
}

TEST(Cgal, SpecStatsAndCounting) {
    const Mesh mesh = uv_sphere(8, 12, {0, 0, 0}, 1.0f);
    EXPECT_EQ(make_accelerator("cgal", mesh)->spec(), "cgal:kernel=epick");
    EXPECT_THROW(make_accelerator("cgal:kernel=mt", mesh), SpecError);
    EXPECT_THROW(make_accelerator("cgal:split=sah", mesh), SpecError);
    for (const CgalKernel& kernel : kKernels) {
        const char* spec = kernel.spec;
        const auto cgal = make_accelerator(spec, mesh);
        const BuildStats& s = cgal->stats();
        EXPECT_EQ(s.leaves, mesh.size());
        EXPECT_EQ(s.degenerate_triangles, 0u);
        EXPECT_GT(s.structure_bytes, s.nodes * 6 * sizeof(double));  // at least a box per node
        EXPECT_GE(s.geometry_bytes, mesh.size() * sizeof(std::uint32_t));
        EXPECT_GT(s.build_seconds, 0);
        // CGAL's traversal has no counting build.
        TraversalCounts counts;
        const std::vector<Ray> rays = random_rays(mesh, 10, 1, false);
        EXPECT_FALSE(cgal->count(rays, Query::closest, counts));
        EXPECT_EQ(counts.rays, 0u);
    }
}

}  // namespace
}  // namespace raybench
