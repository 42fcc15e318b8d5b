// A fractal height field over [-1, 1]^2: a grid of shared vertices lifted by
// a fractal sum of value noise, wound counter-clockwise seen from +z.
#include <algorithm>

#include "datasets_gen/generators/grid_fit.h"
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/generators/value_noise.h"

namespace raybench {
namespace {

// The coarsest octave has this many lattice cells across the domain.
constexpr double base_cells = 4.0;

Shape make_terrain(const GeneratorRequest& request) {
    const double roughness = request.params.at("roughness");
    const double height = request.params.at("height");
    const GridSize grid = fit_grid(request.tris, 1.0, 1, 1, request.most);
    const std::size_t nx = grid.cols, ny = grid.rows;

    // Octaves until the finest is about one grid cell: finer detail would fall
    // between the vertices and only alias.
    int octaves = 1;
    for (double cells = base_cells; cells < double(std::max(nx, ny)) && octaves < 16; cells *= 2) ++octaves;

    Shape s;
    s.vertices.reserve((nx + 1) * (ny + 1));
    for (std::size_t j = 0; j <= ny; ++j)
        for (std::size_t i = 0; i <= nx; ++i) {
            const double u = double(i) / double(nx), v = double(j) / double(ny);
            const double z = height * fractal_noise(request.seed, {u * base_cells, v * base_cells, 0}, octaves, roughness);
            s.vertices.push_back({2 * u - 1, 2 * v - 1, z});
        }
    const auto at = [&](std::size_t i, std::size_t j) { return std::uint32_t(j * (nx + 1) + i); };
    s.triangles.reserve(grid.triangles());
    for (std::size_t j = 0; j < ny; ++j)
        for (std::size_t i = 0; i < nx; ++i) {
            s.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            s.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return s;
}

}  // namespace

ShapeGenerator terrain_generator() {
    return {"terrain",
            "fractal height field (value-noise fBm) over [-1,1]^2, z up",
            false,
            {{"roughness", 0.5, 0.0, 1.0, "amplitude ratio from one octave to the next"},
             {"height", 0.25, 0.0, 1e3, "largest height above or below z = 0"}},
            make_terrain};
}

}  // namespace raybench
