// A tessellated plane: a grid of quads over [-1, 1]^2 at z = 0, every interior
// edge shared by two triangles. The seed jitters the interior vertices within
// the plane, so the shared edges run at varied angles.
#include "datasets_gen/generators/grid_fit.h"
#include "datasets_gen/generators/quad_grid.h"
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

Shape make_plane(const GeneratorRequest& request) {
    const double jitter = request.params.at("jitter");
    const GridSize grid = fit_grid(request.tris, 1.0, 1, 1, request.most);
    const std::size_t nx = grid.cols, ny = grid.rows;
    Random random(request.seed);
    // Moving each vertex by less than a quarter of a cell keeps every quad
    // convex, so no triangle flips.
    const auto jittered = [&](std::size_t k, std::size_t n) {
        const double x = double(k) / double(n);
        if (k == 0 || k == n) return 2 * x - 1;  // the border stays straight
        return 2 * (x + jitter * (random.uniform() - 0.5) / double(n)) - 1;
    };
    Shape s;
    s.vertices.reserve((nx + 1) * (ny + 1));
    for (std::size_t j = 0; j <= ny; ++j)
        for (std::size_t i = 0; i <= nx; ++i) {
            const double x = jittered(i, nx), y = jittered(j, ny);
            s.vertices.push_back({x, y, 0});
        }
    s.triangles.reserve(grid.triangles());
    add_quad_grid(s, nx, ny, [&](std::size_t i, std::size_t j) { return std::uint32_t(j * (nx + 1) + i); });
    return s;
}

}  // namespace

ShapeGenerator plane_generator() {
    return {"plane",
            "grid of shared-edge quads over [-1,1]^2 at z = 0, wound counter-clockwise from +z",
            false,
            {{"jitter", 0.25, 0.0, 0.49, "interior vertices move up to jitter/2 cells in x and y (under a quarter cell: no triangle flips)"}},
            make_plane};
}

}  // namespace raybench
