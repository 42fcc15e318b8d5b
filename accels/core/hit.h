#pragma once
#include <cmath>
#include <cstdint>

namespace raybench {

/// The closest (or any) intersection of a ray. `u, v` are the barycentric
/// weights of the triangle's second and third vertices: the hit point is
/// `(1 - u - v) * p0 + u * p1 + v * p2`.
struct Hit {
    float t = INFINITY;
    std::int32_t prim = -1;
    float u = 0, v = 0;

    bool found() const { return prim >= 0; }
};

/// The closest-hit order: nearer t first; equal t is broken by the lower
/// primitive index, so that every structure reports the same triangle on a
/// shared edge regardless of its traversal order.
inline bool is_closer(float t, std::int32_t prim, const Hit& best) {
    return t < best.t || (t == best.t && std::uint32_t(prim) < std::uint32_t(best.prim));
}

}  // namespace raybench
