// The catalogue's cases, one function each, and the table that names them.
//
// Where a case claims an exact property ("every ray hits"), its construction
// makes that true on the float inputs themselves, not only on the ideal
// geometry: origins strictly inside a closed mesh, rays through float
// vertices, or coordinates that are dyadic numbers with few bits, so that
// every product and sum a kernel forms along the way is exact.
#include "harness/stability/cases.h"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>

#include "accels/accelerator.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/random.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "datasets_gen/rays/sampling.h"
#include "datasets_gen/rays/surface_points.h"
#include "harness/accuracy.h"

namespace raybench {
namespace {

constexpr std::uint64_t seed = 1;

struct Sizes {
    std::size_t tris, rays;
};
Sizes sizes(CaseSize size) { return size == CaseSize::small ? Sizes{240, 160} : Sizes{2400, 3000}; }

Mesh generated(const std::string& name, CaseSize size, const std::map<std::string, std::string>& set = {}) {
    return generate(name, sizes(size).tris, seed, set);
}

std::vector<std::uint8_t> all(std::size_t n, bool hit) { return std::vector<std::uint8_t>(n, hit ? 1 : 0); }

/// Rays of a registered kind, judged by the reference.
StabilityCase judged_by_reference(Mesh mesh, const std::string& kind, CaseSize size) {
    std::vector<Ray> rays = generate_rays(kind, mesh, sizes(size).rays, seed);
    return {std::move(mesh), std::move(rays)};
}

/// Rays from the centre of a closed mesh that surrounds it: every one must hit.
StabilityCase from_inside(Mesh mesh, CaseSize size) {
    std::vector<Ray> rays = generate_rays("inside", mesh, sizes(size).rays, seed);
    const std::size_t n = rays.size();
    return {std::move(mesh), std::move(rays), all(n, true)};
}

/// A dyadic number k / 2^bits for k uniform in [lo, hi] * 2^bits: exact in
/// float, and products and sums of a few of them stay exact.
float dyadic(Random& random, double lo, double hi, int bits) {
    const double scale = std::ldexp(1.0, bits);
    const auto k = std::llround(random.uniform(lo * scale, hi * scale));
    return float(std::ldexp(double(k), -bits));
}

float signed_zero(Random& random) { return random.next_u64() & 1 ? -0.0f : 0.0f; }

// 1. Rays from the centre of a closed sphere.
StabilityCase inside_sphere(CaseSize size) { return from_inside(generated("sphere", size), size); }

// 2. From the sphere's centre (the origin, exactly) towards a vertex of a
// hittable triangle, or towards the float midpoint of one of its edges. A
// direction equal to a float vertex puts the vertex exactly on the ray.
StabilityCase sphere_aimed(CaseSize size, bool at_vertices) {
    Mesh mesh = generated("sphere", size);
    const std::vector<std::uint32_t> tris = mesh.hittable_triangles();
    Random random(seed);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < sizes(size).rays; ++i) {
        const TriangleIndices& t = mesh.indices()[tris[uniform_index(random, tris.size())]];
        const auto corner = uniform_index(random, 3);
        const Vec3f& a = mesh.vertices()[t[corner]];
        const Vec3f& b = mesh.vertices()[t[(corner + 1) % 3]];
        rays.push_back({{0, 0, 0}, at_vertices ? a : (a + b) * 0.5f});
    }
    const std::size_t n = rays.size();
    return {std::move(mesh), std::move(rays), all(n, true)};
}

// 3. A sphere of radius 10 far from the origin. Its vertices snap to the float
// grid there (spacing 1 at 1e7, a tenth of the radius), but no vertex moves
// by a tenth of the radius, so the snapped surface still winds once around
// the centre: in exact arithmetic every ray from there hits it.
StabilityCase offset_sphere(CaseSize size, const std::string& offset) {
    return from_inside(generated("sphere", size, {{"radius", "10"}, {"offset", offset}}), size);
}

/// n x n unit cells over [0, n]^2 at z = 0, each split along the diagonal
/// from (i, j) to (i + 1, j + 1).
Mesh integer_quad_grid(std::uint32_t n) {
    std::vector<Vec3f> vertices;
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i) vertices.push_back({float(i), float(j), 0});
    std::vector<TriangleIndices> triangles;
    const auto at = [n](std::uint32_t i, std::uint32_t j) { return j * (n + 1) + i; };
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 0; i < n; ++i) {
            triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return Mesh(std::move(vertices), std::move(triangles));
}

// 4a. Rays that cross the integer plane exactly on a shared edge: half on a
// cell diagonal (the ray runs in the plane x - y = i - j), the others on an
// interior grid line (in the plane x = i or y = j, the direction's component
// across it a signed zero). Every coordinate is dyadic, so the ray's origin
// plus its height times its direction lands on the edge without rounding.
StabilityCase plane_shared_edges(CaseSize size) {
    const std::uint32_t n = size == CaseSize::small ? 8 : 32;
    Random random(seed);
    std::vector<Ray> rays;
    for (std::size_t r = 0; r < sizes(size).rays; ++r) {
        const float h = dyadic(random, 1, 2, 2);
        float sx = dyadic(random, -0.5, 0.5, 6), sy = sx;
        Vec3f target;
        if (r % 2 == 0) {
            const float w = dyadic(random, 1.0 / 256, 255.0 / 256, 8);
            target = {float(uniform_index(random, n)) + w, float(uniform_index(random, n)) + w, 0};
        } else {
            const float line = float(1 + uniform_index(random, n - 1));
            const float along = dyadic(random, 1.0 / 256, double(n) - 1.0 / 256, 8);
            const bool vertical = r % 4 == 1;  // x = line
            target = vertical ? Vec3f{line, along, 0} : Vec3f{along, line, 0};
            (vertical ? sx : sy) = signed_zero(random);
            (vertical ? sy : sx) = dyadic(random, -0.5, 0.5, 6);
        }
        const Vec3f dir{sx, sy, -1};
        rays.push_back({target - dir * h, dir});
    }
    const std::size_t count = rays.size();
    return {integer_quad_grid(n), std::move(rays), all(count, true)};
}

// 4b. A skew quad of two triangles sharing the diagonal p0-p2; rays from one
// side at float points of the diagonal away from its ends. Such a point is
// within rounding of the diagonal, far inside the quad, so every ray hits.
StabilityCase quad_diagonal(CaseSize size) {
    const Vec3f p0{0.13f, 0.21f, 0.37f}, p1{2.29f, 0.11f, 0.71f}, p2{2.07f, 1.93f, 1.13f}, p3{0.31f, 2.17f, 0.43f};
    Mesh mesh({p0, p1, p2, p3}, {{0, 1, 2}, {0, 2, 3}});
    const Vec3d n = normalize(cross(Vec3d(p1) - Vec3d(p0), Vec3d(p2) - Vec3d(p0)));
    const Frame f = frame_about(n);
    Random random(seed);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < sizes(size).rays; ++i) {
        const Vec3d target(Vec3f(Vec3d(p0) + (Vec3d(p2) - Vec3d(p0)) * random.uniform(0.02, 0.98)));
        const double side = random.next_u64() & 1 ? 1.0 : -1.0;
        const Vec3d org = target + n * (side * random.uniform(0.5, 2)) + f.t * random.uniform(-1, 1) +
                          f.b * random.uniform(-1, 1);
        rays.push_back({Vec3f(org), Vec3f(target - Vec3d(Vec3f(org)))});
    }
    const std::size_t count = rays.size();
    return {std::move(mesh), std::move(rays), all(count, true)};
}

// 5. A sphere of radius 12 with its vertices rounded to integers, and
// axis-aligned rays from outside its bounds through a vertex of a hittable
// triangle, along an axis that triangle is not parallel to: the ray crosses
// the triangle at that vertex, which every kernel counts as inside. All the
// arithmetic is on small integers, so nothing is rounded.
StabilityCase integer_grid(CaseSize size) {
    const Mesh sphere = generated("sphere", size, {{"radius", "12"}});
    std::vector<Vec3f> vertices;
    for (const Vec3f& v : sphere.vertices()) vertices.push_back({std::round(v.x), std::round(v.y), std::round(v.z)});
    Mesh mesh(std::move(vertices), sphere.indices());
    const std::vector<std::uint32_t> tris = mesh.hittable_triangles();
    const AABB& bounds = mesh.bounds();
    Random random(seed);
    std::vector<Ray> rays;
    while (rays.size() < sizes(size).rays) {
        const std::uint32_t t = tris[uniform_index(random, tris.size())];
        const Triangle tri = mesh.triangle(t);
        const Vec3d normal = cross(Vec3d(tri.p1) - Vec3d(tri.p0), Vec3d(tri.p2) - Vec3d(tri.p0));
        const auto axis = int(uniform_index(random, 3));
        if (normal[axis] == 0) continue;
        const bool negative = random.next_u64() & 1;
        Vec3f org = mesh.vertices()[mesh.indices()[t][uniform_index(random, 3)]];
        org[axis] = negative ? bounds.hi[axis] + 1 : bounds.lo[axis] - 1;
        Vec3f dir{signed_zero(random), signed_zero(random), signed_zero(random)};
        dir[axis] = negative ? -1.0f : 1.0f;
        rays.push_back({org, dir});
    }
    const std::size_t n = rays.size();
    return {std::move(mesh), std::move(rays), all(n, true)};
}

// 6. Axis-aligned rays with signed-zero components, from the faces of the
// bounds and from planes through vertices (which are where a BVH's and a
// kd-tree's slabs lie), over the boxes of a Menger sponge.
StabilityCase axis_slabs(CaseSize size) { return judged_by_reference(generated("menger", size), "axis", size); }

// 7. The unit sphere scaled by 1e-6 or 1e6, rays from inside.
StabilityCase scaled_sphere(CaseSize size, const std::string& scale) {
    return from_inside(generated("sphere", size, {{"scale", scale}}), size);
}

// 8. From 1e6 away, roughly along a triangle's outward normal (tilted by up
// to 0.5 rad), towards its centroid.
StabilityCase far_small(CaseSize size) {
    Mesh mesh = generated("sphere", size);
    const std::vector<std::uint32_t> tris = mesh.hittable_triangles();
    Random random(seed);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < sizes(size).rays; ++i) {
        const Vec3d c(mesh.triangle(tris[uniform_index(random, tris.size())]).centroid());
        const Frame f = frame_about(normalize(c));
        const Vec3d away = normalize(f.n + f.t * random.uniform(-0.5, 0.5) + f.b * random.uniform(-0.5, 0.5));
        const Vec3f org(c + away * 1e6);
        rays.push_back({org, Vec3f(c - Vec3d(org))});
    }
    return {std::move(mesh), std::move(rays)};
}

// 9. Grazing rays over a jittered tessellated plane.
StabilityCase grazing(CaseSize size) { return judged_by_reference(generated("plane", size), "grazing", size); }

// 10. Secondary rays from the first hits of camera rays on a bumpy sphere,
// cosine-weighted about the normal, from the reconstructed hit point itself
// or from pbrt-v4's offset origin. The triangle a point lies on is found by
// the reference along a short probe through the point against its normal
// (nothing else of a smooth surface is that close).
StabilityCase spawned(CaseSize size, SpawnOffset offset) {
    Mesh mesh = generated("sphere", size, {{"bumps", "0.3"}});
    const std::vector<SurfacePoint> points = first_hits(mesh, sizes(size).rays, seed, "camera");
    const float epsilon = 1e-4f * mesh.bounds().diagonal();
    std::vector<Ray> probes;
    for (const SurfacePoint& s : points)
        probes.push_back({Vec3f(Vec3d(s.p) + s.normal * double(epsilon)), Vec3f(-s.normal), 0, 2 * epsilon});
    std::vector<Hit> on(probes.size());
    make_accelerator(reference_spec, mesh)->intersect(probes, on);

    Random random(substream_seed(seed, 1));
    StabilityCase c;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const Vec3d dir = cosine_direction(random, points[i].normal);
        c.rays.push_back({spawn_origin(points[i], dir, offset), Vec3f(dir)});
        c.source.push_back(on[i].prim);
    }
    c.self_hit_epsilon = epsilon;
    c.mesh = std::move(mesh);
    return c;
}

// 12. Only zero-area triangles (repeated vertices, collinear ones), and rays
// from outside aimed at their vertices and at the midpoints of their sides,
// which lie on them.
StabilityCase degenerate_only(CaseSize size) {
    Mesh mesh = generated("sphere", size, {{"degenerate", "1"}});
    const Vec3d centre(mesh.bounds().center());
    const double radius = 2 * mesh.bounds().diagonal();
    Random random(seed);
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < sizes(size).rays; ++i) {
        const Triangle t = mesh.triangle(uniform_index(random, mesh.size()));
        const Vec3f corners[3] = {t.p0, t.p1, t.p2};
        const auto k = uniform_index(random, 3);
        const Vec3f target = i % 2 == 0 ? corners[k] : (corners[k] + corners[(k + 1) % 3]) * 0.5f;
        const Vec3f org(centre + uniform_direction(random) * radius);
        rays.push_back({org, Vec3f(Vec3d(target) - Vec3d(org))});
    }
    const std::size_t n = rays.size();
    return {std::move(mesh), std::move(rays), all(n, false)};
}

// 13. Rays no structure may trace: each is a ray from inside the sphere with
// one thing wrong (a NaN or infinite component, one beyond max_magnitude, a
// NaN bound, tmin > tmax, a zero direction) or with an interval that contains
// no surface point ([-0, -0] and [+inf, +inf] from inside, [-inf, -inf]).
StabilityCase untraceable(CaseSize size) {
    Mesh mesh = generated("sphere", size);
    const std::vector<Ray> base = generate_rays("inside", mesh, sizes(size).rays, seed);
    constexpr float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < base.size(); ++i) {
        Ray r = base[i];
        r.tmin = -0.0f;
        const auto axis = int(i / 14 % 3);
        switch (i % 14) {
            case 0: r.org[axis] = nan; break;
            case 1: r.dir[axis] = nan; break;
            case 2: r.org[axis] = inf; break;
            case 3: r.dir[axis] = -inf; break;
            case 4: r.tmin = nan; break;
            case 5: r.tmax = nan; break;
            case 6: r.tmin = 2, r.tmax = 1; break;
            case 7: r.dir = {0.0f, -0.0f, 0.0f}; break;
            case 8: r.tmax = -0.0f; break;
            case 9: r.tmin = inf; break;
            case 10: r.tmin = -inf, r.tmax = -inf; break;
            case 11: r.org[axis] = -inf, r.dir[axis] = nan, r.tmin = inf, r.tmax = -inf; break;
            case 12: r.org[axis] = -1e19f; break;  // Embree would abort on these
            case 13: r.dir[axis] = 1e19f; break;
        }
        rays.push_back(r);
    }
    const std::size_t n = rays.size();
    return {std::move(mesh), std::move(rays), all(n, false)};
}

// 14. A unit square of two right triangles at z = 0 and rays from heights h
// in {1/2, 1, 2, 4} with dyadic slopes, so every kernel computes t = h
// exactly; the interval is [0, h], [h, inf] or [h, h] (must hit: both ends
// are included) or stops one float short of h on either side (must miss).
StabilityCase interval_ends(CaseSize size) {
    Mesh mesh({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
    Random random(seed);
    StabilityCase c;
    for (std::size_t i = 0; i < sizes(size).rays; ++i) {
        const float h = std::ldexp(1.0f, int(uniform_index(random, 4)) - 1);
        const Vec3f dir{dyadic(random, -0.5, 0.5, 4), dyadic(random, -0.5, 0.5, 4), -1};
        const Vec3f target{dyadic(random, 1.0 / 64, 63.0 / 64, 6), dyadic(random, 1.0 / 64, 63.0 / 64, 6), 0};
        Ray r{target - dir * h, dir};
        const auto variant = i % 5;
        if (variant == 0) r.tmax = h;
        if (variant == 1) r.tmin = h;
        if (variant == 2) r.tmin = r.tmax = h;
        if (variant == 3) r.tmax = std::nextafter(h, 0.0f);
        if (variant == 4) r.tmin = std::nextafter(h, std::numeric_limits<float>::infinity());
        c.rays.push_back(r);
        c.must_hit.push_back(variant <= 2);
    }
    c.mesh = std::move(mesh);
    return c;
}

}  // namespace

CaseSize parse_case_size(const std::string& text) {
    if (text == "small") return CaseSize::small;
    if (text == "full") return CaseSize::full;
    throw std::invalid_argument("unknown size '" + text + "', expected small or full");
}

const std::vector<CaseInfo>& stability_cases() {
    using S = CaseSize;
    static const std::vector<CaseInfo> cases = {
        {"1", "inside-sphere", "closed sphere, rays from its centre in random directions", "every ray hits",
         inside_sphere},
        {"2a", "sphere-vertices", "closed sphere, rays from its centre exactly through vertices", "every ray hits",
         [](S s) { return sphere_aimed(s, true); }},
        {"2b", "sphere-edge-mids", "closed sphere, rays from its centre at float midpoints of edges",
         "every ray hits", [](S s) { return sphere_aimed(s, false); }},
        {"3a", "offset-1e5", "radius-10 sphere translated by 1e5, rays from inside", "every ray hits",
         [](S s) { return offset_sphere(s, "1e5"); }},
        {"3b", "offset-1e6", "radius-10 sphere translated by 1e6 (float spacing 0.0625), rays from inside",
         "every ray hits", [](S s) { return offset_sphere(s, "1e6"); }},
        {"3c", "offset-1e7", "radius-10 sphere translated by 1e7 (float spacing 1: vertices snap), rays from inside",
         "every ray hits", [](S s) { return offset_sphere(s, "1e7"); }},
        {"4a", "plane-shared-edges", "integer quad grid, rays exactly on shared diagonals and grid lines",
         "every ray hits", plane_shared_edges},
        {"4b", "quad-diagonal", "skew two-triangle quad, rays at points of the shared diagonal", "every ray hits",
         quad_diagonal},
        {"5", "integer-grid", "sphere quantised to integers, axis-aligned rays through its vertices",
         "every ray hits (no gaps)", integer_grid},
        {"6", "axis-slabs", "Menger sponge, axis rays with +-0 components from bound faces and slab planes",
         "same answers as brute force with the kernel; reference hit/miss", axis_slabs},
        {"7a", "tiny-scale", "unit sphere scaled by 1e-6, rays from inside", "every ray hits (no absolute epsilon)",
         [](S s) { return scaled_sphere(s, "1e-6"); }},
        {"7b", "huge-scale", "unit sphere scaled by 1e6, rays from inside", "every ray hits (no absolute epsilon)",
         [](S s) { return scaled_sphere(s, "1e6"); }},
        {"8", "far-small", "small triangles of a sphere, rays from 1e6 away aimed at centroids",
         "the reference's primitive", far_small},
        {"9", "grazing", "jittered plane, rays 1e-7 to 1e-2 rad from triangle planes", "hit/miss of the reference",
         grazing},
        {"10a", "spawn-no-offset", "secondary rays from reconstructed hit points, no origin offset",
         "self-hits (source triangle at t < 1e-4 diagonal)", [](S s) { return spawned(s, SpawnOffset::none); }},
        {"10b", "spawn-offset", "secondary rays from pbrt-v4 offset origins", "no self-hits",
         [](S s) { return spawned(s, SpawnOffset::robust); }},
        {"11a", "slivers", "needles of aspect 1e5, random rays", "the reference's closest t and primitive",
         [](S s) { return judged_by_reference(generated("slivers", s, {{"aspect", "1e5"}}), "random", s); }},
        {"11b", "coplanar", "coplanar overlapping triangles, random rays", "the reference's closest t and primitive",
         [](S s) { return judged_by_reference(generated("coplanar", s), "random", s); }},
        {"11c", "duplicates", "exactly duplicated triangles, random rays", "the reference's closest t and primitive",
         [](S s) { return judged_by_reference(generated("coplanar", s, {{"shift", "0"}}), "random", s); }},
        {"12", "zero-area", "only zero-area and collinear triangles, rays at their vertices and sides",
         "no ray hits", degenerate_only},
        {"13", "untraceable", "NaN/inf/huge components, NaN bounds, tmin > tmax, zero direction, empty intervals",
         "no ray hits, no stall", untraceable},
        {"14", "interval-ends", "hits exactly at t = tmin and t = tmax, and one float outside",
         "both ends inclusive (DESIGN.md)", interval_ends},
    };
    return cases;
}

}  // namespace raybench
