#pragma once
// What a BVH keeps of the mesh: the hittable triangles copied into leaf order,
// so that every leaf is one contiguous TriangleRange.
#include <span>
#include <vector>

#include "bvh/builder.h"
#include "bvh/huge_page_allocator.h"
#include "bvh/prefetch.h"
#include "core/mesh.h"
#include "kernels/triangle_range.h"

namespace raybench {

/// The builders' input: a box per hittable triangle (degenerate ones are left out).
inline std::vector<PrimRef> prim_refs(const Mesh& mesh) {
    std::vector<PrimRef> refs;
    for (std::uint32_t id : mesh.hittable_triangles()) refs.push_back({mesh.triangle(id).bounds(), id});
    return refs;
}

class LeafTriangles {
public:
    LeafTriangles() = default;
    LeafTriangles(const Mesh& mesh, std::span<const std::uint32_t> order) : prims_(order.begin(), order.end()) {
        tris_.reserve(prims_.size());
        for (std::uint32_t id : prims_) tris_.push_back(mesh.triangle(id));
    }

    TriangleRange range(std::uint32_t first, std::uint32_t count) const {
        return {tris_.data() + first, prims_.data() + first, count};
    }
    /// Starts fetching the cache lines of a run of triangles.
    void prefetch(std::uint32_t first, std::uint32_t count) const {
        prefetch_lines(tris_.data() + first, count * sizeof(Triangle));
        prefetch_lines(prims_.data() + first, 1);
    }
    std::size_t size() const { return tris_.size(); }
    std::span<const std::uint32_t> prims() const { return prims_; }
    std::size_t bytes() const { return tris_.size() * sizeof(Triangle) + prims_.size() * sizeof(std::uint32_t); }

private:
    HugeVector<Triangle> tris_;
    HugeVector<std::uint32_t> prims_;
};

}  // namespace raybench
