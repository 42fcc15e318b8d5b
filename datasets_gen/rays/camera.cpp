// Coherent primary rays of a pinhole camera looking at the centre of the
// bounds, one per pixel centre of a square image, row by row.
#include <cmath>

#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"

namespace raybench {
namespace {

// From an oblique direction, so that no ray runs along an axis and no
// axis-aligned face is seen edge-on, at three radii of the bounding sphere:
// outside the bounds, with the sphere just filling the image.
const Vec3d view_direction = normalize(Vec3d{1.0, 0.8, 0.6});
constexpr double distance_in_radii = 3.0;

std::vector<Ray> make_camera(const Mesh& mesh, std::size_t count, std::uint64_t /*the view is fixed*/,
                             const RayKindParams&) {
    const Vec3d centre(mesh.bounds().center());
    const double radius = 0.5 * length(nonflat_extent(mesh.bounds()));
    const Vec3d eye = centre + view_direction * (distance_in_radii * radius);

    const Vec3d forward = -view_direction;
    const Vec3d right = normalize(cross(forward, Vec3d{0, 0, 1}));
    const Vec3d up = cross(right, forward);
    // Half the field of view: the cone from the eye tangent to the sphere.
    const double tan_half = 1.0 / std::sqrt(distance_in_radii * distance_in_radii - 1);

    // The smallest square image with at least `count` pixels; the rays are its
    // first `count` pixels in row-major order, so the last row may be partial.
    const auto width = std::size_t(std::ceil(std::sqrt(double(count))));
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t k = 0; k < count; ++k) {
        const std::size_t row = k / width, column = k % width;
        const double sx = (2 * (double(column) + 0.5) / double(width) - 1) * tan_half;
        const double sy = (1 - 2 * (double(row) + 0.5) / double(width)) * tan_half;
        rays.push_back(ray_from(eye, normalize(forward + right * sx + up * sy)));
    }
    return rays;
}

}  // namespace

RayKindInfo camera_rays() {
    return {"camera", "pinhole primary rays from outside the bounds towards their centre, square image, row-major",
            make_camera};
}

}  // namespace raybench
