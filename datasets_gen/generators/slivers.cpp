// Long thin triangles spanning the scene: each runs from one face of
// [-1, 1]^3 to the opposite one and is `aspect` times longer than it is wide.
// A kd-tree or a spatial-split BVH must reference each in many cells.
#include <cmath>

#include "datasets_gen/generators/shape.h"
#include "datasets_gen/random.h"

namespace raybench {
namespace {

Shape make_slivers(const GeneratorRequest& request) {
    const double aspect = request.params.at("aspect");
    Random random(request.seed);
    Shape s;
    s.vertices.reserve(3 * request.tris);
    s.triangles.reserve(request.tris);
    for (std::size_t t = 0; t < request.tris; ++t) {
        const int axis = int(random.next_u64() % 3);
        Vec3d a, b;
        for (int k = 0; k < 3; ++k) {
            a[k] = random.uniform(-1, 1);
            b[k] = random.uniform(-1, 1);
        }
        a[axis] = -1;
        b[axis] = 1;
        // The apex sits beside the midpoint, `length / aspect` away along a
        // random direction perpendicular to the sliver (Gram-Schmidt).
        const Vec3d along = normalize(b - a);
        Vec3d side{random.normal(), random.normal(), random.normal()};
        side = side - along * dot(side, along);
        const double width = length(b - a) / aspect;
        const Vec3d apex = (a + b) * 0.5 + normalize(side) * width;
        const auto first = std::uint32_t(s.vertices.size());
        s.vertices.insert(s.vertices.end(), {a, b, apex});
        s.triangles.push_back({first, first + 1, first + 2});
    }
    return s;
}

}  // namespace

ShapeGenerator slivers_generator() {
    return {"slivers",
            "long thin triangles from one face of [-1,1]^3 to the opposite face, random directions",
            false,
            {{"aspect", 1000, 1, 1e5, "length over width of each sliver (beyond 1e5 the width nears float rounding)"}},
            make_slivers};
}

}  // namespace raybench
