// The stability catalogue's ray kinds, each checked for the property it
// claims with geometry recomputed here in double precision: edge rays pass
// within float rounding of a shared edge or vertex, axis rays have exact
// signed zeros and origins on exact planes, shadow rays end at the light,
// diffuse rays are cosine-weighted and leave the surface without hitting it
// again, grazing rays meet a triangle at the angles they promise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "accels/accelerator.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/rays/ray_kinds.h"

namespace raybench {
namespace {

using Params = std::map<std::string, std::string>;

// 2^-24: half an ulp relative, the rounding of one float operation.
constexpr double float_rounding = 0x1p-24;

Vec3d d3(const Vec3f& v) { return Vec3d(v); }
double max_abs(const Vec3d& v) { return max_component(abs(v)); }

double distance_to_segment(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
    const Vec3d ab = b - a;
    const double len2 = dot(ab, ab);
    const double w = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return length(p - (a + ab * w));
}

/// Distance from p to the triangle: to its plane where p projects inside,
/// else to its nearest edge.
double distance_to_triangle(const Vec3d& p, const Triangle& tri) {
    const Vec3d a = d3(tri.p0), b = d3(tri.p1), c = d3(tri.p2);
    const Vec3d n = cross(b - a, c - a);
    const double n2 = dot(n, n);
    const double height = dot(p - a, n) / n2;
    const Vec3d q = p - n * height;
    const double u = dot(cross(c - b, q - b), n), v = dot(cross(a - c, q - c), n), w = dot(cross(b - a, q - a), n);
    if (u >= 0 && v >= 0 && w >= 0) return std::abs(height) * std::sqrt(n2);
    return std::min({distance_to_segment(p, a, b), distance_to_segment(p, b, c), distance_to_segment(p, c, a)});
}

/// Where the ray is at t = 1, in double: the target of edges, grazing and
/// shadow rays.
Vec3d end_point(const Ray& r) { return d3(r.org) + d3(r.dir); }

/// A bound on how far end_point(r) may be from an exact target that was
/// rounded to float, as was the direction aimed at it.
double rounding_bound(const Ray& r) {
    return 4 * float_rounding * (max_abs(d3(r.org)) + 2 * max_abs(d3(r.dir)));
}

template <class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const RayKindError& e) {
        return e.what();
    }
    return "(no RayKindError)";
}

/// A planar grid of 2 n^2 triangles, tilted and far from the origin so that
/// its coordinates round; `normal` is the plane's exact unit normal.
struct TiltedPlane {
    Mesh mesh;
    Vec3d normal;
};
TiltedPlane tilted_plane(int n) {
    const Vec3d base{100, 50, 20}, slope{0.3, 0.2, 0};
    std::vector<Vec3f> vertices;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const double x = -1 + 2.0 * i / n, y = -1 + 2.0 * j / n;
            vertices.push_back(Vec3f(base + Vec3d{x, y, slope.x * x + slope.y * y}));
        }
    std::vector<TriangleIndices> tris;
    const auto at = [&](int i, int j) { return std::uint32_t(j * (n + 1) + i); };
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return {Mesh(std::move(vertices), std::move(tris)), normalize(Vec3d{-slope.x, -slope.y, 1})};
}

// --- diffuse -----------------------------------------------------------------

TEST(DiffuseRays, AreCosineWeightedAboutTheNormalFacingTheCamera) {
    const TiltedPlane plane = tilted_plane(16);
    // The camera looks from (1, 0.8, 0.6) times its distance: the +normal side.
    const std::size_t count = 4000;
    const std::vector<Ray> rays = generate_rays("diffuse", plane.mesh, count, 3);
    ASSERT_EQ(rays.size(), count);
    const Vec3d t = normalize(cross(plane.normal, Vec3d{1, 0, 0})), b = cross(plane.normal, t);
    double cos_sum = 0, cos2_sum = 0, t_sum = 0, b_sum = 0;
    for (const Ray& r : rays) {
        const Vec3d d = d3(r.dir);
        ASSERT_NEAR(length(d), 1.0, 1e-6);
        ASSERT_EQ(r.tmin, 0.0f);
        const double c = dot(d, plane.normal);
        ASSERT_GT(c, 0) << "a direction below the surface";
        cos_sum += c;
        cos2_sum += c * c;
        t_sum += dot(d, t);
        b_sum += dot(d, b);
    }
    // pdf cos/pi: E[cos] = 2/3, E[cos^2] = 1/2 (standard deviations of the
    // means about 0.004 here), and no preferred azimuth.
    const double n = double(count);
    EXPECT_NEAR(cos_sum / n, 2.0 / 3.0, 0.015);
    EXPECT_NEAR(cos2_sum / n, 0.5, 0.015);
    EXPECT_NEAR(t_sum / n, 0.0, 0.03);
    EXPECT_NEAR(b_sum / n, 0.0, 0.03);
}

/// Rays that hit something at t < 1e-4 with Moller-Trumbore in float: the
/// surface they started on (nothing else is that close on these meshes).
double self_hit_rate(const Mesh& mesh, const std::vector<Ray>& rays) {
    const auto brute = make_accelerator("brute:kernel=mt", mesh);
    std::vector<Hit> hits(rays.size());
    brute->intersect(rays, hits);
    return double(std::count_if(hits.begin(), hits.end(), [](const Hit& h) { return h.found() && h.t < 1e-4f; })) /
           double(rays.size());
}

TEST(DiffuseRays, RobustOffsetAvoidsTheSelfHitsOfTheBareHitPoint) {
    const TiltedPlane plane = tilted_plane(8);
    const Mesh sphere = generate("sphere", 2000, 1, {{"offset", "50"}, {"bumps", "0.2"}});
    struct Case {
        const char* name;
        const Mesh& mesh;
        const char* primary;
    };
    for (const Case& c : {Case{"plane", plane.mesh, "camera"}, Case{"sphere", sphere, "camera"},
                          Case{"sphere", sphere, "random"}}) {
        const std::size_t count = 2000;
        const double robust =
            self_hit_rate(c.mesh, generate_rays("diffuse", c.mesh, count, 5, {{"primary", c.primary}}));
        const double none = self_hit_rate(
            c.mesh, generate_rays("diffuse", c.mesh, count, 5, {{"primary", c.primary}, {"offset", "none"}}));
        std::cout << "[ self-hits ] diffuse on " << c.name << " from " << c.primary << ": robust " << robust
                  << ", none " << none << "\n";
        EXPECT_EQ(robust, 0.0) << c.name << " " << c.primary;
        EXPECT_GT(none, 0.05) << c.name << " " << c.primary;
    }
}

// --- shadow ------------------------------------------------------------------

TEST(ShadowRays, EndAtTheLight) {
    const Mesh mesh = generate("sphere", 2000, 1, {{"offset", "-7"}, {"bumps", "0.2"}});
    // The documented light: above the centre by twice the largest extent.
    const AABB& box = mesh.bounds();
    const Vec3d light(Vec3f(Vec3d(box.center()) + Vec3d{0, 0, 2 * double(max_component(box.extent()))}));
    for (const char* primary : {"camera", "random"}) {
        const std::vector<Ray> rays = generate_rays("shadow", mesh, 1000, 2, {{"primary", primary}});
        ASSERT_EQ(rays.size(), 1000u);
        std::size_t near_surface = 0;
        for (const Ray& r : rays) {
            ASSERT_EQ(r.tmin, 0.0f);
            ASSERT_EQ(r.tmax, 1.0f);
            // The origin and the light are floats: only the direction's own
            // rounding, half an ulp per component, separates o + d from it.
            const Vec3d miss = abs(end_point(r) - light);
            for (int a = 0; a < 3; ++a) ASSERT_LE(miss[a], float_rounding * std::abs(double(r.dir[a]))) << primary;
            double nearest = INFINITY;
            for (std::size_t t = 0; t < mesh.size(); ++t)
                nearest = std::min(nearest, distance_to_triangle(d3(r.org), mesh.triangle(t)));
            near_surface += nearest < 1e-4;
        }
        EXPECT_EQ(near_surface, rays.size()) << "shadow rays start on the surface (" << primary << ")";
    }
}

// --- edges -------------------------------------------------------------------

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

/// Edges by vertex pair, with the number of triangles that use each.
std::map<EdgeKey, int> edge_uses(const Mesh& mesh) {
    std::map<EdgeKey, int> uses;
    for (const TriangleIndices& t : mesh.indices())
        for (int e = 0; e < 3; ++e) ++uses[std::minmax(t[e], t[(e + 1) % 3])];
    return uses;
}

void expect_rays_reach_edges(const Mesh& mesh, bool shared_only) {
    std::vector<EdgeKey> edges;
    std::set<std::uint32_t> vertices;
    for (const auto& [edge, uses] : edge_uses(mesh))
        if (!shared_only || uses >= 2) {
            edges.push_back(edge);
            vertices.insert(edge.first);
            vertices.insert(edge.second);
        }
    ASSERT_FALSE(edges.empty());
    const Vec3d centre(mesh.bounds().center());
    const double radius = 0.5 * double(length(mesh.bounds().extent()));
    const std::vector<Ray> rays = generate_rays("edges", mesh, 600, 9);
    std::size_t at_vertex = 0;
    double worst = 0;  // in units of the bound
    for (const Ray& r : rays) {
        ASSERT_GT(length(d3(r.org) - centre), radius) << "origin inside the bounding sphere";
        const Vec3d p = end_point(r);
        const double bound = rounding_bound(r);
        double to_edge = INFINITY, to_vertex = INFINITY;
        for (const EdgeKey& e : edges)
            to_edge = std::min(to_edge,
                               distance_to_segment(p, d3(mesh.vertices()[e.first]), d3(mesh.vertices()[e.second])));
        for (std::uint32_t v : vertices) to_vertex = std::min(to_vertex, length(p - d3(mesh.vertices()[v])));
        ASSERT_LE(to_edge, bound) << "ray misses every " << (shared_only ? "shared " : "") << "edge";
        worst = std::max(worst, to_edge / bound);
        at_vertex += to_vertex <= bound;
    }
    std::cout << "[ edges ] worst distance to an edge: " << worst << " of the rounding bound\n";
    // Half aim at vertices; an edge point within rounding of a vertex is rare.
    EXPECT_NEAR(double(at_vertex) / double(rays.size()), 0.5, 0.05);
}

TEST(EdgeRays, PassWithinFloatRoundingOfSharedEdgesAndVertices) {
    expect_rays_reach_edges(generate("sphere", 1000, 1, {{"offset", "30"}}), true);
}

TEST(EdgeRays, UseEveryEdgeWhenNoneIsShared) {
    const Mesh soup = generate("soup", 300, 4, {});
    for (const auto& [edge, uses] : edge_uses(soup)) ASSERT_EQ(uses, 1) << "the soup should share no edge";
    expect_rays_reach_edges(soup, false);
}

// --- grazing -----------------------------------------------------------------

TEST(GrazingRays, MeetATriangleAtTheirAngleAtTEqualsOne) {
    const Mesh mesh = generate("sphere", 800, 1, {{"offset", "10"}, {"bumps", "0.2"}});
    const std::vector<Ray> rays = generate_rays("grazing", mesh, 1500, 4);
    std::size_t below_median = 0, below_1e3 = 0;
    for (const Ray& r : rays) {
        const Vec3d p = end_point(r), d = normalize(d3(r.dir));
        const double bound = rounding_bound(r);
        // The smallest angle to the plane of any triangle p lies on (a point
        // near an edge lies on two).
        double angle = INFINITY;
        for (std::size_t t = 0; t < mesh.size(); ++t) {
            const Triangle tri = mesh.triangle(t);
            if (distance_to_triangle(p, tri) > bound) continue;
            const Vec3d n = normalize(cross(d3(tri.p1) - d3(tri.p0), d3(tri.p2) - d3(tri.p0)));
            angle = std::min(angle, std::asin(std::abs(dot(d, n))));
        }
        ASSERT_TRUE(std::isfinite(angle)) << "the ray does not reach a triangle at t = 1";
        // Rounding the direction to float turns it by at most ~2^-23 rad.
        ASSERT_LE(angle, 1e-2 + 4 * float_rounding);
        below_median += angle < std::pow(10.0, -4.5);
        below_1e3 += angle < 1e-3;
    }
    // Log-uniform in [1e-7, 1e-2]: half below 10^-4.5, 80% below 1e-3.
    EXPECT_NEAR(double(below_median) / double(rays.size()), 0.5, 0.05);
    EXPECT_NEAR(double(below_1e3) / double(rays.size()), 0.8, 0.04);
}

// --- axis --------------------------------------------------------------------

void expect_axis_rays(const Mesh& mesh) {
    const AABB& box = mesh.bounds();
    std::set<float> vertex_planes[3];
    for (const Vec3f& v : mesh.vertices())
        for (int a = 0; a < 3; ++a) vertex_planes[a].insert(v[a]);
    const std::vector<Ray> rays = generate_rays("axis", mesh, 2000, 6);
    std::set<std::pair<int, bool>> directions;
    std::size_t positive_zeros = 0, negative_zeros = 0, on_face = 0;
    for (const Ray& r : rays) {
        int axis = -1, zeros = 0;
        for (int a = 0; a < 3; ++a) {
            if (r.dir[a] == 0) {
                ++zeros;
                (std::signbit(r.dir[a]) ? negative_zeros : positive_zeros)++;
            } else {
                ASSERT_EQ(std::abs(r.dir[a]), 1.0f);
                axis = a;
            }
        }
        ASSERT_EQ(zeros, 2);
        directions.insert({axis, r.dir[axis] < 0});
        for (int a = 0; a < 3; ++a) {
            ASSERT_GE(r.org[a], box.lo[a]);
            ASSERT_LE(r.org[a], box.hi[a]);
        }
        const float o = r.org[axis];
        // The face the ray enters the bounds through, or a plane through a vertex.
        const bool face = o == (r.dir[axis] > 0 ? box.lo[axis] : box.hi[axis]);
        on_face += face;
        if (!face) {
            ASSERT_TRUE(vertex_planes[axis].count(o)) << "origin on no vertex plane across the ray";
            // ... and the ray runs in a second plane through a vertex.
            const int b = (axis + 1) % 3, c = (axis + 2) % 3;
            const bool in_vertex_plane =
                std::any_of(mesh.vertices().begin(), mesh.vertices().end(), [&](const Vec3f& v) {
                    return v[axis] == o && (v[b] == r.org[b] || v[c] == r.org[c]);
                });
            ASSERT_TRUE(in_vertex_plane);
        }
    }
    EXPECT_EQ(directions.size(), 6u) << "every one of +-x, +-y, +-z";
    EXPECT_GT(positive_zeros, rays.size() / 2);
    EXPECT_GT(negative_zeros, rays.size() / 2);
    EXPECT_GE(on_face, rays.size() / 2);
}

TEST(AxisRays, HaveSignedZerosAndOriginsOnExactPlanes) {
    expect_axis_rays(generate("sphere", 1000, 1, {{"offset", "-20"}, {"bumps", "0.1"}}));
    expect_axis_rays(generate("terrain", 800, 2, {{"height", "0"}}));  // flat: lo.z == hi.z
}

// --- parameters --------------------------------------------------------------

TEST(RayKindParams, BadKeysAndValuesAreRejectedNamingWhatIsValid) {
    const Mesh mesh = generate("sphere", 200, 1, {});
    const std::string key = error_of([&] { generate_rays("diffuse", mesh, 10, 1, {{"ofset", "none"}}); });
    for (const char* word : {"diffuse", "ofset", "offset", "primary"})
        EXPECT_NE(key.find(word), std::string::npos) << key;
    const std::string value = error_of([&] { generate_rays("shadow", mesh, 10, 1, {{"offset", "far"}}); });
    for (const char* word : {"shadow", "far", "offset", "robust", "none"})
        EXPECT_NE(value.find(word), std::string::npos) << value;
    const std::string none = error_of([&] { generate_rays("edges", mesh, 10, 1, {{"offset", "none"}}); });
    EXPECT_NE(none.find("expected none"), std::string::npos) << none;
}

TEST(RayKindParams, DefaultsAreWhatTheOldOverloadUses) {
    const Mesh mesh = generate("sphere", 500, 1, {{"bumps", "0.1"}});
    for (const RayKindInfo& kind : ray_kind_registry()) {
        Params defaults;
        for (const ParamInfo& p : kind.params) defaults[p.key] = p.default_value;
        const auto a = generate_rays(kind.name, mesh, 200, 3), b = generate_rays(kind.name, mesh, 200, 3, defaults);
        ASSERT_EQ(a.size(), b.size()) << kind.name;
        for (std::size_t i = 0; i < a.size(); ++i) {
            ASSERT_EQ(a[i].org, b[i].org) << kind.name;
            ASSERT_EQ(a[i].dir, b[i].dir) << kind.name;
        }
    }
    // A parameter that is given changes the rays.
    const auto robust = generate_rays("diffuse", mesh, 50, 3);
    const auto none = generate_rays("diffuse", mesh, 50, 3, {{"offset", "none"}});
    EXPECT_NE(robust[0].org, none[0].org);
}

TEST(RayKinds, NewKindsDependOnTheirSeed) {
    const Mesh mesh = generate("sphere", 500, 1, {{"bumps", "0.1"}});
    for (const char* kind : {"diffuse", "edges", "grazing", "axis"}) {
        const auto a = generate_rays(kind, mesh, 20, 1), b = generate_rays(kind, mesh, 20, 2);
        bool differ = false;
        for (std::size_t i = 0; i < a.size(); ++i) differ |= a[i].org != b[i].org || a[i].dir != b[i].dir;
        EXPECT_TRUE(differ) << kind;
    }
}

}  // namespace
}  // namespace raybench
