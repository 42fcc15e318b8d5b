// Rays aimed at the mesh's shared edges and vertices, where a kernel that is
// not watertight lets rays through: from outside the bounds, half of them at
// a vertex, half at a point of an edge.
//
// A vertex is a float, so a ray aims at it exactly; a point of an edge,
// a + w (b - a) with w uniform in [0, 1], is rounded to a float, so it lies
// within half an ulp per coordinate of the edge. The direction is
// target - origin rounded to float, so the ray passes within float rounding
// of its target (at t = 1) rather than exactly through it.
#include <algorithm>
#include <utility>

#include "datasets_gen/rays/kinds.h"
#include "datasets_gen/rays/sampling.h"

namespace raybench {
namespace {

using Edge = std::pair<std::uint32_t, std::uint32_t>;

/// The edges (vertex index pairs) of the hittable triangles that two or more
/// of them use; every edge if no edge is shared.
std::vector<Edge> target_edges(const Mesh& mesh) {
    std::vector<Edge> all;
    for (std::uint32_t t : mesh.hittable_triangles()) {
        const TriangleIndices& v = mesh.indices()[t];
        for (int e = 0; e < 3; ++e) all.push_back(std::minmax(v[e], v[(e + 1) % 3]));
    }
    std::sort(all.begin(), all.end());
    std::vector<Edge> shared;
    for (std::size_t i = 0; i + 1 < all.size(); ++i)
        if (all[i] == all[i + 1] && (shared.empty() || shared.back() != all[i])) shared.push_back(all[i]);
    if (!shared.empty()) return shared;
    all.erase(std::unique(all.begin(), all.end()), all.end());
    return all;
}

std::vector<Ray> make_edges(const Mesh& mesh, std::size_t count, std::uint64_t seed, const RayKindParams&) {
    const std::vector<Edge> edges = target_edges(mesh);
    if (edges.empty()) throw RayKindError("ray kind 'edges': the mesh has no triangle of non-zero area");
    // Origins on the sphere of twice the bounding radius: outside the mesh.
    const Vec3d centre(mesh.bounds().center());
    const double radius = 2 * 0.5 * length(nonflat_extent(mesh.bounds()));
    Random random(seed);
    std::vector<Ray> rays;
    rays.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const Edge& edge = edges[uniform_index(random, edges.size())];
        const Vec3d a(mesh.vertices()[edge.first]), b(mesh.vertices()[edge.second]);
        const Vec3d target =
            i % 2 == 0 ? (random.next_u64() & 1 ? a : b) : Vec3d(Vec3f(a + (b - a) * random.uniform()));
        const Vec3d org(Vec3f(centre + uniform_direction(random) * radius));
        rays.push_back({Vec3f(org), Vec3f(target - org)});
    }
    return rays;
}

}  // namespace

RayKindInfo edges_rays() {
    return {"edges",
            "from outside the bounds at shared vertices (half) and points of shared edges (half), "
            "reaching them at t = 1 to within float rounding",
            make_edges};
}

}  // namespace raybench
