// A ring torus about the z axis: a grid of quads wrapping around both
// circles, every vertex shared, wound counter-clockwise seen from outside, so
// it is a closed, consistently oriented 2-manifold of genus one.
#include <cmath>
#include <numbers>

#include "datasets_gen/generators/grid_fit.h"
#include "datasets_gen/generators/quad_grid.h"
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

Shape make_torus(const GeneratorRequest& request) {
    const double major = request.params.at("major"), minor = request.params.at("minor");
    if (!(minor < major))
        throw GeneratorError("generator 'torus': minor=" + std::to_string(minor) + " must be less than major=" +
                             std::to_string(major) + " (a ring torus)");
    // Columns run around the major circle, rows around the minor one; the
    // aspect major / minor makes the quads about square on the outer equator.
    const GridSize grid = fit_grid(request.tris, major / minor, 3, 3, request.most);
    const std::size_t cols = grid.cols, rows = grid.rows;
    // The seed turns the tessellation about both circles (where the seams fall).
    Random random(request.seed);
    const double phase_major = random.uniform(), phase_minor = random.uniform();

    Shape s;
    s.vertices.reserve(rows * cols);
    for (std::size_t j = 0; j < rows; ++j) {
        const double theta = 2 * std::numbers::pi * (double(j) / double(rows) + phase_minor);
        for (std::size_t i = 0; i < cols; ++i) {
            const double phi = 2 * std::numbers::pi * (double(i) / double(cols) + phase_major);
            const double ring = major + minor * std::cos(theta);
            s.vertices.push_back({ring * std::cos(phi), ring * std::sin(phi), minor * std::sin(theta)});
        }
    }
    // d/dphi x d/dtheta points away from the tube's axis: counter-clockwise in
    // (i, j) faces outwards.
    s.triangles.reserve(grid.triangles());
    add_quad_grid(s, cols, rows,
                  [&](std::size_t i, std::size_t j) { return std::uint32_t((j % rows) * cols + i % cols); });
    return s;
}

}  // namespace

ShapeGenerator torus_generator() {
    return {"torus",
            "ring torus about the z axis at the origin, closed and consistently oriented",
            true,
            {{"major", 1.0, 1e-6, 1e6, "radius of the circle through the tube's centre"},
             {"minor", 0.25, 1e-6, 1e6, "radius of the tube (less than major)"}},
            make_torus};
}

}  // namespace raybench
