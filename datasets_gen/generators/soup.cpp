// Unrelated triangles scattered through a cube: no shared vertices, much
// overlap, the worst case for a structure that assumes a surface.
#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

// The cube is [-1, 1]^3, like the sphere's and the terrain's default bounds.
constexpr double cube_lo = -1.0, cube_edge = 2.0;

Shape make_soup(const GeneratorRequest& request) {
    // Each triangle's vertices are uniform in a small cube of edge `size`
    // (relative to the big one) placed uniformly inside the big cube, so the
    // soup never leaves it.
    const double edge = request.params.at("size") * cube_edge;
    Random random(request.seed);
    const auto uniform_in = [&](double lo, double width) {
        return Vec3d{random.uniform(lo, lo + width), random.uniform(lo, lo + width), random.uniform(lo, lo + width)};
    };
    Shape s;
    s.vertices.reserve(3 * request.tris);
    s.triangles.reserve(request.tris);
    for (std::size_t t = 0; t < request.tris; ++t) {
        const Vec3d corner = uniform_in(cube_lo, cube_edge - edge);
        const auto first = std::uint32_t(s.vertices.size());
        for (int v = 0; v < 3; ++v) s.vertices.push_back(corner + uniform_in(0.0, edge));
        s.triangles.push_back({first, first + 1, first + 2});
    }
    return s;
}

}  // namespace

ShapeGenerator soup_generator() {
    return {"soup",
            "random triangles in the cube [-1,1]^3, no shared vertices",
            false,
            {{"size", 0.05, 1e-6, 1.0, "edge of the small cube each triangle lies in, relative to the big cube"}},
            make_soup};
}

}  // namespace raybench
