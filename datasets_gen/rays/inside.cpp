// Rays from the centre of the bounds: on a closed mesh around that centre,
// every miss is a leak. `aim=random` spreads directions uniformly, which
// almost never meets an edge; `aim=features` sends every ray exactly through
// a vertex or an edge midpoint, where a kernel that is not watertight leaks.
#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"

namespace raybench {
namespace {

/// Every vertex, then the midpoint of every triangle edge, in mesh order.
std::vector<Vec3d> features(const Mesh& mesh) {
    std::vector<Vec3d> points;
    for (const Vec3f& v : mesh.vertices()) points.emplace_back(v);
    for (const TriangleIndices& t : mesh.indices())
        for (int e = 0; e < 3; ++e)
            points.push_back((Vec3d(mesh.vertices()[t[e]]) + Vec3d(mesh.vertices()[t[(e + 1) % 3]])) * 0.5);
    return points;
}

std::vector<Ray> make_inside(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams& params) {
    const Vec3f centre = mesh.bounds().center();
    std::vector<Ray> rays;
    rays.reserve(count);
    if (params.at("aim") == "features") {
        // Evenly strided over the features (cycling when there are fewer):
        // the direction is rounded to float, so the ray passes within float
        // rounding of the feature, which is all a float mesh can promise.
        const std::vector<Vec3d> targets = features(mesh);
        for (std::size_t i = 0; i < count; ++i) {
            const Vec3d& p = targets[(i * targets.size() / count + i / targets.size()) % targets.size()];
            rays.push_back({centre, Vec3f(p - Vec3d(centre))});
        }
        return rays;
    }
    Random random(seed);
    for (std::size_t i = 0; i < count; ++i) rays.push_back(ray_from(Vec3d(centre), uniform_direction(random)));
    return rays;
}

}  // namespace

RayKindInfo inside_rays() {
    return {"inside",
            "from the centre of the bounds (for closed meshes): every miss is a leak",
            make_inside,
            {{"aim", "random",
              "random = uniform directions; features = exactly through the vertices and edge midpoints",
              {"random", "features"}}}};
}

}  // namespace raybench
