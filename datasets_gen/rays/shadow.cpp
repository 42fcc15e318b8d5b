// Shadow rays for any-hit queries: from the first hits of primary rays to a
// point light, with direction = light - origin and tmax = 1, so the ray ends
// exactly at the light (to within the rounding of the direction).
#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"
#include "datasets_gen/rays/surface_points.h"

namespace raybench {
namespace {

// Above the centre of the bounds (z is up, as for the camera and the
// terrains) by twice the largest extent: outside the bounds, so it lights
// every scene from the same place relative to its size.
Vec3f light_position(const Mesh& mesh) {
    return Vec3f(Vec3d(mesh.bounds().center()) + Vec3d{0, 0, 2 * max_component(nonflat_extent(mesh.bounds()))});
}

std::vector<Ray> make_shadow(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams& params) {
    const std::vector<SurfacePoint> points = first_hits(mesh, count, seed, params.at("primary"));
    const SpawnOffset offset = spawn_offset(params);
    const Vec3d light(light_position(mesh));
    std::vector<Ray> rays;
    rays.reserve(count);
    for (const SurfacePoint& s : points) {
        const Vec3f org = spawn_origin(s, light - Vec3d(s.p), offset);
        rays.push_back({org, Vec3f(light - Vec3d(org)), 0.0f, 1.0f});
    }
    return rays;
}

}  // namespace

RayKindInfo shadow_rays() {
    return {"shadow",
            "any-hit rays from the first hits of primary rays to a point light at the bounds' centre + "
            "(0, 0, 2 * largest extent); direction = light - origin, tmin 0, tmax 1 (t = 1 is the light)",
            make_shadow,
            {primary_param(), offset_param()}};
}

}  // namespace raybench
