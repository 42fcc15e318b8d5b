// Axis-aligned rays: direction +-x, +-y or +-z with the two other components
// exactly +0 or -0 (both signs drawn), so 1/d is +-inf and a slab test meets
// 0 * inf on every plane the ray lies in.
//
// Even rays start on the face of the bounds they enter through (the
// coordinate along the ray is exactly the face's), the rest uniform in the
// bounds. Odd rays start in the plane through a vertex across the ray
// (coordinate along the ray equal to the vertex's) and run in a second plane
// through that vertex (one more coordinate equal to it): on a mesh with rings
// or grids of vertices they pass exactly through vertices and along edges.
#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"

namespace raybench {
namespace {

std::vector<Ray> make_axis(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams&) {
    const AABB& bounds = mesh.bounds();
    const Vec3d lo(bounds.lo), extent(bounds.extent());
    Random random(seed);
    const auto zero = [&] { return random.next_u64() & 1 ? -0.0f : 0.0f; };
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const auto axis = int(uniform_index(random, 3));
        const bool negative = random.next_u64() & 1;
        Vec3f dir{zero(), zero(), zero()};
        dir[axis] = negative ? -1.0f : 1.0f;
        // Uniform in the bounds, clamped: the rounding to float must not step out.
        Vec3f org = min(max(Vec3f(lo + Vec3d{random.uniform(), random.uniform(), random.uniform()} * extent),
                            bounds.lo), bounds.hi);
        if (i % 2 == 0) {
            org[axis] = negative ? bounds.hi[axis] : bounds.lo[axis];
        } else {
            const TriangleIndices& t = mesh.indices()[uniform_index(random, mesh.size())];
            const Vec3f& v = mesh.vertices()[t[uniform_index(random, 3)]];
            const int across = (axis + 1 + int(uniform_index(random, 2))) % 3;
            org[axis] = v[axis];
            org[across] = v[across];
        }
        rays.push_back({org, dir});
    }
    return rays;
}

}  // namespace

RayKindInfo axis_rays() {
    return {"axis",
            "along +-x, +-y, +-z with the other components exactly +0 or -0; from the faces of the bounds "
            "(half) and from planes through vertices (half)",
            make_axis};
}

}  // namespace raybench
