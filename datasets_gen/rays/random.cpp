// Incoherent rays: origins uniform in the mesh bounds enlarged by half,
// directions uniform on the sphere.
#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"

namespace raybench {
namespace {

std::vector<Ray> make_random(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams&) {
    const Vec3d extent = nonflat_extent(mesh.bounds()) * 1.5;
    const Vec3d lo = Vec3d(mesh.bounds().center()) - extent * 0.5;
    Random random(seed);
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3d org = lo + Vec3d{random.uniform(), random.uniform(), random.uniform()} * extent;
        rays.push_back(ray_from(org, uniform_direction(random)));
    }
    return rays;
}

}  // namespace

RayKindInfo random_rays() {
    return {"random", "incoherent: origins uniform in the bounds enlarged by 50%, directions uniform", make_random};
}

}  // namespace raybench
