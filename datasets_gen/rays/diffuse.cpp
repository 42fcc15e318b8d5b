// Secondary rays of a diffuse bounce: from the first hits of primary rays,
// cosine-weighted about the hit triangle's geometric normal (turned towards
// the primary ray), from origins offset off the surface.
#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"
#include "datasets_gen/rays/surface_points.h"

namespace raybench {
namespace {

std::vector<Ray> make_diffuse(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams& params) {
    const std::vector<SurfacePoint> points = first_hits(mesh, count, seed, params.at("primary"));
    const SpawnOffset offset = spawn_offset(params);
    Random random(substream_seed(seed, 1));
    std::vector<Ray> rays;
    rays.reserve(count);
    for (const SurfacePoint& s : points) {
        const Vec3d dir = cosine_direction(random, s.normal);
        rays.push_back({spawn_origin(s, dir, offset), Vec3f(dir)});
    }
    return rays;
}

}  // namespace

RayKindInfo diffuse_rays() {
    return {"diffuse",
            "secondary rays from the first hits of primary rays, cosine-weighted about the geometric normal "
            "facing the primary ray, unit directions, tmin 0",
            make_diffuse,
            {primary_param(), offset_param()}};
}

}  // namespace raybench
