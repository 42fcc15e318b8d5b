#include "datasets_gen/rays/surface_points.h"

#include <algorithm>
#include <cmath>

#include "accels/accelerator.h"

namespace raybench {
namespace {

// The primaries are traced with the accuracy reference's kernel, so where a
// secondary ray starts does not depend on a float kernel's rounding.
constexpr const char* primary_tracer = "bvh:split=sah-binned,kernel=wt64";
// Primary rays are traced in at most this many times `count`, however few hit.
constexpr std::size_t max_primaries_per_point = 16;

SurfacePoint surface_point(const Mesh& mesh, const Ray& ray, const Hit& hit) {
    const Triangle tri = mesh.triangle(std::size_t(hit.prim));
    // pbrt-v4 (Section 6.8.5, triangles): the barycentric sum in float is
    // within gamma(7) * sum |b_i p_i| of the exact point on the triangle.
    const float b0 = 1 - hit.u - hit.v;
    const Vec3f p = tri.p0 * b0 + tri.p1 * hit.u + tri.p2 * hit.v;
    const Vec3f error = (abs(tri.p0 * b0) + abs(tri.p1 * hit.u) + abs(tri.p2 * hit.v)) * gamma_bound(7);
    Vec3d n = normalize(cross(Vec3d(tri.p1) - Vec3d(tri.p0), Vec3d(tri.p2) - Vec3d(tri.p0)));
    if (dot(n, Vec3d(ray.dir)) > 0) n = -n;
    return {p, error, n};
}

}  // namespace

std::vector<SurfacePoint> first_hits(const Mesh& mesh, std::size_t count, std::uint64_t seed,
                                     const std::string& primary) {
    const auto tracer = make_accelerator(primary_tracer, mesh);
    std::vector<Ray> rays;
    std::vector<Hit> hits;
    std::vector<std::size_t> found;
    // A first batch of `count` rays, then one sized by the hit rate it showed.
    for (std::size_t n = count;;) {
        rays = generate_rays(primary, mesh, n, seed);
        hits.resize(n);
        tracer->intersect(rays, hits);
        found.clear();
        for (std::size_t i = 0; i < n; ++i)
            if (hits[i].found()) found.push_back(i);
        const std::size_t limit = max_primaries_per_point * count;
        if (found.size() >= count || n >= limit) break;
        n = found.empty() ? limit : std::min(limit, count * n / found.size() * 5 / 4 + 1);
    }
    if (found.empty())
        throw RayKindError("none of " + std::to_string(rays.size()) + " '" + primary + "' rays hit the mesh");

    std::vector<SurfacePoint> points;
    points.reserve(count);
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t i = found[k * found.size() / count];
        points.push_back(surface_point(mesh, rays[i], hits[i]));
    }
    return points;
}

SpawnOffset spawn_offset(const RayKindParams& params) {
    return params.at("offset") == "none" ? SpawnOffset::none : SpawnOffset::robust;
}

Vec3f spawn_origin(const SurfacePoint& s, const Vec3d& dir, SpawnOffset offset) {
    if (offset == SpawnOffset::none) return s.p;
    const double d = dot(abs(s.normal), Vec3d(s.error));
    const Vec3d shift = s.normal * (dot(dir, s.normal) < 0 ? -d : d);
    Vec3f o(Vec3d(s.p) + shift);
    for (int a = 0; a < 3; ++a) {
        if (shift[a] > 0) o[a] = std::nextafter(o[a], INFINITY);
        if (shift[a] < 0) o[a] = std::nextafter(o[a], -INFINITY);
    }
    return o;
}

ParamInfo primary_param() {
    return {"primary", "camera", "the primary rays whose first hits the rays start from", {"camera", "random"}};
}

ParamInfo offset_param() {
    return {"offset", "robust",
            "how origins leave the surface: robust = pbrt-v4's OffsetRayOrigin (the hit point's error bound "
            "along the normal), none = exactly the hit point (shows self-intersection)",
            {"robust", "none"}};
}

}  // namespace raybench
