#pragma once
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "accels/core/aabb.h"
#include "accels/core/vec.h"

namespace raybench {

using TriangleIndices = std::array<std::uint32_t, 3>;

struct Triangle {
    Vec3f p0, p1, p2;
    AABB bounds() const {
        AABB b;
        b.extend(p0); b.extend(p1); b.extend(p2);
        return b;
    }
    Vec3f centroid() const { return (p0 + p1 + p2) * (1.0f / 3.0f); }
};

/// An indexed triangle mesh in single precision, the form every accelerator
/// (Embree and CGAL included) is built from. The double-precision reference
/// promotes these same float coordinates, so it answers exactly the question
/// every candidate was asked.
///
/// Zero-area triangles keep their index but are listed in `degenerate()` and
/// left out of every structure: no kernel is asked to hit them.
class Mesh {
public:
    Mesh() = default;
    /// Throws std::invalid_argument naming the first bad element.
    Mesh(std::vector<Vec3f> vertices, std::vector<TriangleIndices> triangles)
        : vertices_(std::move(vertices)), triangles_(std::move(triangles)) {
        for (std::size_t v = 0; v < vertices_.size(); ++v)
            if (!is_finite(vertices_[v]))
                throw std::invalid_argument("vertex " + std::to_string(v) + " has a non-finite coordinate");
        for (std::size_t t = 0; t < triangles_.size(); ++t)
            for (std::uint32_t i : triangles_[t])
                if (i >= vertices_.size())
                    throw std::invalid_argument("triangle " + std::to_string(t) + " refers to vertex " +
                                                std::to_string(i) + " of " + std::to_string(vertices_.size()));
        degenerate_.assign(triangles_.size(), 0);
        for (std::size_t t = 0; t < triangles_.size(); ++t) {
            const Triangle tri = triangle(t);
            bounds_.extend(tri.bounds());
            // Zero area in exact arithmetic on the float inputs: the differences
            // of floats of similar magnitude and their products are exact in
            // double, so this catches repeated vertices and exactly collinear
            // ones (which is what generators and quantised files produce).
            const Vec3d e1 = Vec3d(tri.p1) - Vec3d(tri.p0), e2 = Vec3d(tri.p2) - Vec3d(tri.p0);
            const Vec3d n = cross(e1, e2);
            if (n.x == 0 && n.y == 0 && n.z == 0) {
                degenerate_[t] = 1;
                ++degenerate_count_;
            }
        }
    }

    std::size_t size() const { return triangles_.size(); }
    bool empty() const { return triangles_.empty(); }
    const std::vector<Vec3f>& vertices() const { return vertices_; }
    const std::vector<TriangleIndices>& indices() const { return triangles_; }
    Triangle triangle(std::size_t i) const {
        const TriangleIndices& t = triangles_[i];
        return {vertices_[t[0]], vertices_[t[1]], vertices_[t[2]]};
    }
    bool is_degenerate(std::size_t i) const { return degenerate_[i] != 0; }
    std::size_t degenerate_count() const { return degenerate_count_; }
    /// Bounds of all triangles (degenerate ones included).
    const AABB& bounds() const { return bounds_; }

    /// Indices of the triangles a structure must contain, in mesh order.
    std::vector<std::uint32_t> hittable_triangles() const {
        std::vector<std::uint32_t> ids;
        ids.reserve(size() - degenerate_count_);
        for (std::uint32_t i = 0; i < size(); ++i)
            if (!degenerate_[i]) ids.push_back(i);
        return ids;
    }

private:
    std::vector<Vec3f> vertices_;
    std::vector<TriangleIndices> triangles_;
    std::vector<std::uint8_t> degenerate_;
    std::size_t degenerate_count_ = 0;
    AABB bounds_;
};

}  // namespace raybench
