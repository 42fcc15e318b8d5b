// Overlapping coplanar triangles in z = 0: each base triangle comes in
// `copies` copies, the first two identical and the rest shifted within the
// plane. Rays meet several triangles at the same t, so the tie rule (lower
// index wins) decides, and every structure must agree on it.
#include <array>
#include <cmath>
#include <numbers>

#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

// Base triangles are about this big (circumradius) and centred in [-0.9, 0.9]^2.
constexpr double base_radius = 0.1, centre_extent = 0.9;

Shape make_coplanar(const GeneratorRequest& request) {
    const auto copies = std::size_t(request.params.at("copies"));
    const double shift = request.params.at("shift");
    Random random(request.seed);
    Shape s;
    s.vertices.reserve(3 * request.tris);
    s.triangles.reserve(request.tris);
    std::array<Vec3d, 3> base;
    double radius = 0;
    for (std::size_t t = 0; t < request.tris; ++t) {
        const std::size_t copy = t % copies;
        if (copy == 0) {
            // A roughly equilateral triangle, randomly turned and sized: far
            // from degenerate, so only the overlap is under test.
            const Vec3d centre{random.uniform(-centre_extent, centre_extent),
                               random.uniform(-centre_extent, centre_extent), 0};
            radius = base_radius * random.uniform(0.5, 1.0);
            const double turn = random.uniform(0, 2 * std::numbers::pi);
            for (int k = 0; k < 3; ++k) {
                const double phi = turn + 2 * std::numbers::pi * k / 3;
                base[k] = centre + Vec3d{std::cos(phi), std::sin(phi), 0} * radius;
            }
        }
        Vec3d move{};
        if (copy >= 2) {
            const double r = shift * radius * std::sqrt(random.uniform()), phi = random.uniform(0, 2 * std::numbers::pi);
            move = Vec3d{std::cos(phi), std::sin(phi), 0} * r;
        }
        const auto first = std::uint32_t(s.vertices.size());
        for (const Vec3d& p : base) s.vertices.push_back(p + move);
        s.triangles.push_back({first, first + 1, first + 2});
    }
    return s;
}

}  // namespace

ShapeGenerator coplanar_generator() {
    return {"coplanar",
            "overlapping triangles in z = 0: groups of copies, the first two identical, the rest shifted in-plane",
            false,
            {{"copies", 4, 1, 64, "triangles per group (rounded down)"},
             {"shift", 0.5, 0.0, 2.0, "largest in-plane shift of a copy, relative to its base's circumradius (0.5: the inradius)"}},
            make_coplanar};
}

}  // namespace raybench
