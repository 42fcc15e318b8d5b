#pragma once

namespace raybench {

/// What a triangle kernel reports: distance along the ray and the barycentric
/// weights of the triangle's second (u) and third (v) vertices.
struct TriangleHit {
    float t, u, v;
};

}  // namespace raybench
