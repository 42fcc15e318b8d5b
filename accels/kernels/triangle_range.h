#pragma once
// Testing a run of triangles against one ray, one by one: the loop that brute
// force and grid cells share (the trees' leaves test packs of four,
// leaves/leaf_triangles.h).
#include <cstdint>

#include "accels/core/hit.h"
#include "accels/core/mesh.h"
#include "accels/kernels/triangle_hit.h"

namespace raybench {

/// Triangles stored in the order a structure visits them, each with the index
/// it has in the mesh (which is what a hit reports and ties are broken on).
struct TriangleRange {
    const Triangle* tris;
    const std::uint32_t* prims;
    std::uint32_t count;

    const Triangle& triangle(std::uint32_t i) const { return tris[i]; }
    std::uint32_t prim(std::uint32_t i) const { return prims[i]; }
};

/// Updates `best` with any hit in [tmin, best.t] that is closer by
/// `is_closer`; returns whether it did.
template <class Kernel, class Count>
inline bool closest_in(const typename Kernel::RayData& ray, const TriangleRange& range, float tmin, Hit& best, Count& count) {
    bool found = false;
    for (std::uint32_t i = 0; i < range.count; ++i) {
        count.triangle();
        TriangleHit h;
        if (Kernel::intersect(ray, range.triangle(i), tmin, best.t, h) &&
            is_closer(h.t, std::int32_t(range.prim(i)), best)) {
            best = {h.t, std::int32_t(range.prim(i)), h.u, h.v};
            found = true;
        }
    }
    return found;
}

/// Whether any triangle of the run is hit in [tmin, tmax].
template <class Kernel, class Count>
inline bool any_in(const typename Kernel::RayData& ray, const TriangleRange& range, float tmin, float tmax, Count& count) {
    for (std::uint32_t i = 0; i < range.count; ++i) {
        count.triangle();
        TriangleHit h;
        if (Kernel::intersect(ray, range.triangle(i), tmin, tmax, h)) return true;
    }
    return false;
}

}  // namespace raybench
