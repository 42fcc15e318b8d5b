// A latitude/longitude sphere: poles joined to the first and last rings by
// fans, quads between the rings. Every vertex is shared and every face is
// wound counter-clockwise seen from outside, so it is a closed, consistently
// oriented 2-manifold at any resolution.
#include <cmath>
#include <numbers>

#include "datasets_gen/generators/grid_fit.h"
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/generators/value_noise.h"

namespace raybench {
namespace {

// Bumps: a few octaves of noise sampled on a sphere of this radius in lattice
// units, i.e. a handful of hills around the equator.
constexpr double bump_frequency = 2.0;
constexpr int bump_octaves = 3;

Shape make_sphere(const GeneratorRequest& request) {
    const double radius = request.params.at("radius");
    const double bumps = request.params.at("bumps");
    // rings x slices quads would be 2 * rings * slices triangles; the fans at
    // the poles spend one band's quads as two fans, which is the same count
    // with rings + 1 latitude bands. Slices run twice the rings, so the quads
    // are about square at the equator.
    const GridSize grid = fit_grid(request.tris, 2.0, 1, 3, request.most);
    const std::size_t rings = grid.rows, slices = grid.cols;

    const auto place = [&](const Vec3d& direction) {
        const double r = bumps == 0 ? radius
                                    : radius * (1 + bumps * fractal_noise(request.seed, direction * bump_frequency,
                                                                          bump_octaves, 0.5));
        return direction * r;
    };

    Shape s;
    s.vertices.reserve(2 + rings * slices);
    s.vertices.push_back(place({0, 0, 1}));
    for (std::size_t ring = 1; ring <= rings; ++ring) {
        const double theta = std::numbers::pi * double(ring) / double(rings + 1);
        for (std::size_t slice = 0; slice < slices; ++slice) {
            const double phi = 2 * std::numbers::pi * double(slice) / double(slices);
            s.vertices.push_back(
                place({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)}));
        }
    }
    s.vertices.push_back(place({0, 0, -1}));

    const auto north = std::uint32_t(0), south = std::uint32_t(s.vertices.size() - 1);
    // Vertex `slice` of ring `ring` (1-based rings), wrapping around in slice.
    const auto at = [&](std::size_t ring, std::size_t slice) {
        return std::uint32_t(1 + (ring - 1) * slices + slice % slices);
    };
    s.triangles.reserve(grid.triangles());
    for (std::size_t j = 0; j < slices; ++j) s.triangles.push_back({north, at(1, j), at(1, j + 1)});
    for (std::size_t ring = 1; ring < rings; ++ring)
        for (std::size_t j = 0; j < slices; ++j) {
            s.triangles.push_back({at(ring, j), at(ring + 1, j), at(ring + 1, j + 1)});
            s.triangles.push_back({at(ring, j), at(ring + 1, j + 1), at(ring, j + 1)});
        }
    for (std::size_t j = 0; j < slices; ++j) s.triangles.push_back({south, at(rings, j + 1), at(rings, j)});
    return s;
}

}  // namespace

ShapeGenerator sphere_generator() {
    return {"sphere",
            "latitude/longitude sphere at the origin, closed and consistently oriented",
            true,
            {{"radius", 1.0, 1e-6, 1e6, "radius"},
             {"bumps", 0.0, 0.0, 0.5, "radial displacement by smooth seeded noise, relative to the radius"}},
            make_sphere};
}

}  // namespace raybench
