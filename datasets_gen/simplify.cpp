// Our Mesh -> OpenMesh TriMesh -> DecimaterT with ModQuadricT -> our Mesh.
#include "datasets_gen/simplify.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cmath>
#include <cstdio>
#include <string>

namespace raybench {
namespace {

// Double-precision points: the quadrics are solved in the mesh's scalar, and
// a huge offset must not cost the collapsed vertices their precision.
struct DoubleTraits : OpenMesh::DefaultTraits {
    using Point = OpenMesh::Vec3d;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

constexpr double count_tolerance = 0.05;

std::string number(double x) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", x);
    return text;
}

TriMesh to_trimesh(const Mesh& mesh) {
    // OpenMesh would also print its complaint; the error below says it.
    static const bool silenced = (omerr().disable(), true);
    (void)silenced;
    TriMesh tri;
    tri.reserve(mesh.vertices().size(), 3 * mesh.size(), mesh.size());
    for (const Vec3f& v : mesh.vertices()) tri.add_vertex(TriMesh::Point(v.x, v.y, v.z));
    // Zero-area triangles (a repeated vertex, collinear corners) are left
    // out: no ray hits them, and the half-edge mesh refuses the first kind.
    for (const std::uint32_t f : mesh.hittable_triangles()) {
        const TriangleIndices& t = mesh.indices()[f];
        if (!tri.add_face(TriMesh::VertexHandle(int(t[0])), TriMesh::VertexHandle(int(t[1])),
                          TriMesh::VertexHandle(int(t[2])))
                 .is_valid())
            throw SimplifyError("triangle " + std::to_string(f) + " (" + std::to_string(t[0]) + ", " +
                                std::to_string(t[1]) + ", " + std::to_string(t[2]) +
                                ") is non-manifold or duplicate (OpenMesh refuses it); the decimater needs a manifold "
                                "mesh");
    }
    return tri;
}

std::size_t boundary_edges(const TriMesh& tri) {
    std::size_t count = 0;
    for (const auto e : tri.edges())
        if (tri.is_boundary(e)) ++count;
    return count;
}

/// The TriMesh's faces in order, over its vertices that some face uses.
Mesh from_trimesh(const TriMesh& tri) {
    std::vector<Vec3f> vertices;
    std::vector<std::uint32_t> index(tri.n_vertices(), UINT32_MAX);
    std::vector<TriangleIndices> triangles;
    triangles.reserve(tri.n_faces());
    for (const auto f : tri.faces()) {
        TriangleIndices t{};
        int corner = 0;
        for (const auto v : tri.fv_range(f)) {
            std::uint32_t& i = index[std::size_t(v.idx())];
            if (i == UINT32_MAX) {
                i = std::uint32_t(vertices.size());
                const TriMesh::Point& p = tri.point(v);
                vertices.push_back(Vec3f(Vec3d{p[0], p[1], p[2]}));
            }
            t[std::size_t(corner++)] = i;
        }
        triangles.push_back(t);
    }
    return Mesh(std::move(vertices), std::move(triangles));
}

}  // namespace

Mesh simplify(const Mesh& mesh, double ratio) {
    if (!(ratio > 0 && ratio <= 1)) throw SimplifyError("ratio " + number(ratio) + " is not in (0, 1]");
    if (ratio == 1) return mesh;
    const std::size_t hittable = mesh.size() - mesh.degenerate_count();
    if (hittable == 0) throw SimplifyError("the mesh has no triangles of non-zero area");

    TriMesh tri = to_trimesh(mesh);
    const std::size_t boundary_before = boundary_edges(tri);
    const auto target = std::size_t(std::llround(ratio * double(hittable)));

    OpenMesh::Decimater::DecimaterT<TriMesh> decimater(tri);
    OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle quadric;
    decimater.add(quadric);
    decimater.module(quadric).unset_max_err();  // a cost, not a limit: collapse until the count is reached
    if (!decimater.initialize()) throw SimplifyError("OpenMesh's decimater could not be initialised");
    decimater.decimate_to_faces(0, target);
    tri.garbage_collection();

    const double reached = double(tri.n_faces());
    if (std::abs(reached - double(target)) > count_tolerance * double(target))
        throw SimplifyError("the decimater stopped at " + std::to_string(tri.n_faces()) + " triangles, " +
                            "more than 5% from the target " + std::to_string(target) + " (ratio " + number(ratio) +
                            " of " + std::to_string(hittable) + " of non-zero area)");
    // Legal collapses keep the topology, so this is a check, not a repair.
    if (boundary_before == 0 && boundary_edges(tri) != 0)
        throw SimplifyError("decimation opened the closed mesh (" + std::to_string(boundary_edges(tri)) +
                            " boundary edges)");
    return from_trimesh(tri);
}

}  // namespace raybench
