// A city: closed axis-aligned boxes of varied heights on a tessellated ground
// plane over [-1, 1]^2 at z = 0. Every face is axis-aligned and the boxes are
// separated by streets, the scene a kd-tree's axis-aligned planes split best.
#include <algorithm>
#include <cmath>

#include "datasets_gen/generators/cell_surface.h"
#include "datasets_gen/generators/grid_fit.h"
#include "datasets_gen/generators/quad_grid.h"
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

constexpr std::size_t box_triangles = 12;
// The boxes take this share of the triangles; the ground the rest.
constexpr double box_share = 0.9;
// Each box stands in its lot, set back from each side by a random share of
// the lot of at least `setback`, at most twice that.
constexpr double setback = 0.08;

Shape make_city(const GeneratorRequest& request) {
    const double tallest = request.params.at("height");
    const auto boxes = std::max<std::size_t>(1, std::size_t(box_share * double(request.tris)) / box_triangles);
    const std::size_t ground_target =
        request.tris > boxes * box_triangles + 2 ? request.tris - boxes * box_triangles : 2;
    const GridSize ground = fit_grid(ground_target, 1.0, 1, 1, request.most - std::min(request.most, boxes * box_triangles));
    Random random(request.seed);

    Shape s;
    s.vertices.reserve((ground.cols + 1) * (ground.rows + 1) + 8 * boxes);
    s.triangles.reserve(ground.triangles() + box_triangles * boxes);
    for (std::size_t j = 0; j <= ground.rows; ++j)
        for (std::size_t i = 0; i <= ground.cols; ++i)
            s.vertices.push_back({2 * double(i) / double(ground.cols) - 1, 2 * double(j) / double(ground.rows) - 1, 0});
    add_quad_grid(s, ground.cols, ground.rows,
                  [&](std::size_t i, std::size_t j) { return std::uint32_t(j * (ground.cols + 1) + i); });

    // Lots on a square grid, filled row by row.
    const auto lots = std::size_t(std::ceil(std::sqrt(double(boxes))));
    const double lot = 2.0 / double(lots);
    for (std::size_t b = 0; b < boxes; ++b) {
        const Vec3d corner{-1 + lot * double(b % lots), -1 + lot * double(b / lots), 0};
        const auto set_back = [&] { return lot * setback * (1 + random.uniform()); };
        const Vec3d lo = corner + Vec3d{set_back(), set_back(), 0};
        const Vec3d hi = corner + Vec3d{lot - set_back(), lot - set_back(), 0};
        // Mostly low blocks and a few towers: the height's cube is uniform.
        const double u = random.uniform();
        add_box(s, lo, {hi.x, hi.y, tallest * (0.05 + 0.95 * u * u * u)});
    }
    return s;
}

}  // namespace

ShapeGenerator city_generator() {
    return {"city",
            "closed axis-aligned boxes (12 triangles each) of varied heights on a ground grid over [-1,1]^2, z up",
            false,
            {{"height", 0.25, 1e-3, 1e3, "height of the tallest possible box (lots are 2 / ceil(sqrt(boxes)) wide)"}},
            make_city};
}

}  // namespace raybench
