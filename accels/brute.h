#pragma once
// Every hittable triangle against every ray: the baseline all structures are
// tested against, and the cost every structure exists to avoid.
#include <vector>

#include "accels/core/stats.h"
#include "accels/kernels/triangle_range.h"
#include "accels/spec.h"

namespace raybench {

template <class Kernel>
class BruteForce {
public:
    BruteForce(const Mesh& mesh, const Spec&) : prims_(mesh.hittable_triangles()) {
        tris_.reserve(prims_.size());
        for (std::uint32_t p : prims_) tris_.push_back(mesh.triangle(p));
        degenerate_ = mesh.degenerate_count();
    }

    template <class Count>
    Hit closest(const Ray& ray, Count& count) const {
        Hit best;
        best.t = ray.tmax;
        closest_in<Kernel>(Kernel::prepare(ray), range(), ray.tmin, best, count);
        if (!best.found()) best.t = INFINITY;
        return best;
    }

    template <class Count>
    bool any(const Ray& ray, Count& count) const {
        return any_in<Kernel>(Kernel::prepare(ray), range(), ray.tmin, ray.tmax, count);
    }

    BuildStats stats() const {
        BuildStats s;
        // No structure: everything it keeps is the triangles and their indices
        // (counting them as both would double its footprint in `bench`).
        s.geometry_bytes = tris_.size() * sizeof(Triangle) + prims_.size() * sizeof(std::uint32_t);
        s.structure_bytes = 0;
        s.leaves = 1;
        s.nodes = 1;
        s.triangle_references = prims_.size();
        s.degenerate_triangles = degenerate_;
        return s;
    }

private:
    TriangleRange range() const { return {tris_.data(), prims_.data(), std::uint32_t(tris_.size())}; }

    std::vector<Triangle> tris_;
    std::vector<std::uint32_t> prims_;
    std::size_t degenerate_ = 0;
};

}  // namespace raybench
