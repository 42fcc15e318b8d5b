// Rays from the centre of the bounds in every direction: on a closed mesh
// around that centre, every miss is a leak.
#include "rays/kinds.h"
#include "rays/sampling.h"

namespace raybench {
namespace {

std::vector<Ray> make_inside(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams&) {
    const Vec3d centre(mesh.bounds().center());
    Random random(seed);
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t i = 0; i < count; ++i) rays.push_back(ray_from(centre, uniform_direction(random)));
    return rays;
}

}  // namespace

RayKindInfo inside_rays() {
    return {"inside", "from the centre of the bounds, directions uniform (for closed meshes)", make_inside};
}

}  // namespace raybench
