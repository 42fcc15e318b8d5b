// A triangle fan: every triangle shares one apex vertex, the worst case for
// shared-vertex robustness (a ray through the apex touches all of them).
// A flat disc by default, a cone when the apex is raised.
#include <cmath>
#include <numbers>

#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

// The rim's angles are jittered by up to this fraction of their spacing, so
// the seed matters and neighbours never swap.
constexpr double angle_jitter = 0.4;

Shape make_fan(const GeneratorRequest& request) {
    const double height = request.params.at("height");
    const std::size_t rim = std::max<std::size_t>(request.tris, 3);  // fewer would repeat a rim vertex
    Random random(request.seed);
    Shape s;
    s.vertices.reserve(rim + 1);
    s.vertices.push_back({0, 0, height});
    for (std::size_t k = 0; k < rim; ++k) {
        const double step = double(k) + angle_jitter * (random.uniform() - 0.5);
        const double phi = 2 * std::numbers::pi * step / double(rim);
        s.vertices.push_back({std::cos(phi), std::sin(phi), 0});
    }
    s.triangles.reserve(rim);
    for (std::size_t k = 0; k < rim; ++k)
        s.triangles.push_back({0, std::uint32_t(1 + k), std::uint32_t(1 + (k + 1) % rim)});
    return s;
}

}  // namespace

ShapeGenerator fan_generator() {
    return {"fan",
            "unit disc (or cone) as one fan: every triangle shares the apex vertex 0, wound counter-clockwise from +z",
            false,
            {{"height", 0.0, -1e3, 1e3, "height of the apex above the rim's plane z = 0 (0: a flat disc)"}},
            make_fan};
}

}  // namespace raybench
