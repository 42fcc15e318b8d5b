// Rays nearly parallel to a triangle: at a point inside a triangle, from a
// direction in its plane turned out of it by an angle drawn log-uniformly in
// [1e-7, 1e-2] rad, starting a bounding radius back so that the ray reaches
// the point at t = 1. The direction is rounded to float, which moves its angle
// by up to about 2^-23 rad: the smallest angles are as close to the plane as
// a float direction gets, not exactly the drawn one.
#include <cmath>

#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"

namespace raybench {
namespace {

constexpr double min_angle = 1e-7, max_angle = 1e-2;

std::vector<Ray> make_grazing(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams&) {
    const std::vector<std::uint32_t> tris = mesh.hittable_triangles();
    if (tris.empty()) throw RayKindError("ray kind 'grazing': the mesh has no triangle of non-zero area");
    const double back = 0.5 * length(nonflat_extent(mesh.bounds()));
    Random random(seed);
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const Triangle tri = mesh.triangle(tris[uniform_index(random, tris.size())]);
        const Vec3d p0(tri.p0), p1(tri.p1), p2(tri.p2);
        // Uniform in the triangle (Turk 1990): sqrt of one variate folds the
        // unit square onto it without rejection.
        const double r = std::sqrt(random.uniform()), s = random.uniform();
        const Vec3d point = p0 * (1 - r) + p1 * (r * (1 - s)) + p2 * (r * s);

        const Frame f = frame_about(normalize(cross(p1 - p0, p2 - p0)));
        DiskPoint d = uniform_in_disk(random);  // normalised below: an angle uniform in the plane
        while (d.s == 0) d = uniform_in_disk(random);
        const double in_plane = std::sqrt(d.s);
        const double angle = min_angle * std::pow(max_angle / min_angle, random.uniform());
        const double side = random.next_u64() & 1 ? 1.0 : -1.0;
        const Vec3d along = (f.t * (d.u / in_plane) + f.b * (d.v / in_plane)) * std::cos(angle);
        const Vec3f dir((along + f.n * (side * std::sin(angle))) * back);
        rays.push_back({Vec3f(point - Vec3d(dir)), dir});
    }
    return rays;
}

}  // namespace

RayKindInfo grazing_rays() {
    return {"grazing",
            "nearly parallel to a triangle: at a point inside it, 1e-7 to 1e-2 rad out of its plane "
            "(log-uniform), reaching the point at t = 1",
            make_grazing};
}

}  // namespace raybench
