#pragma once
// The slab test of the BVH traversals on W boxes at once (leaves/lanes.h: one
// SSE/AVX instruction per step for all W boxes; two lanes are half an SSE
// register). It is the test of core/aabb.h's slab_intersect, reorganised for
// speed: the near and far planes of each axis are chosen once per ray from
// the sign of the direction, and it is always inlined.
//
// NaN: where an origin lies exactly on a slab plane and the direction is +-0
// along that axis, (plane - org) * inv_dir is 0 * inf = NaN; as in aabb.h, a
// NaN never tightens the interval, so the ray counts as inside the slab.
#include <cstdint>

#include "accels/core/aabb.h"
#include "accels/core/ray.h"
#include "accels/leaves/lanes.h"

namespace raybench {

/// A box per lane, axis by axis: bound[0] = lo, bound[1] = hi.
template <int W>
struct BoxLanes {
    Lanes<W> bound[2][3];
};

/// What the slab test needs of a ray, in lanes, computed once per ray.
template <int W>
struct SlabRay {
    Lanes<W> org[3], inv_dir[3];
    /// Byte offsets in BoxLanes<W> of each axis's near and far planes (`hi`
    /// is near where the direction is negative): a node's planes are read by
    /// address, with no branch or select per node.
    std::uint32_t near[3], far[3];

    // Inlined, so the ray stays in registers across the traversal loop (a
    // call makes its address escape, and every store in the loop then forces
    // the ray to be reloaded from the stack).
    [[gnu::always_inline]] explicit SlabRay(const Ray& r) {
        const BoxRay b(r);
        for (int a = 0; a < 3; ++a) {
            org[a] = splat<W>(b.org[a]);
            inv_dir[a] = splat<W>(b.inv_dir[a]);
            const std::uint32_t negative = b.inv_dir[a] < 0;  // -0 gives -inf: negative, like aabb.h's swap
            near[a] = std::uint32_t(sizeof(Lanes<W>)) * (3 * negative + std::uint32_t(a));
            far[a] = std::uint32_t(sizeof(Lanes<W>)) * (3 * (1 - negative) + std::uint32_t(a));
        }
    }

    [[gnu::always_inline]] static Lanes<W> plane(const BoxLanes<W>& box, std::uint32_t offset) {
        return *reinterpret_cast<const Lanes<W>*>(reinterpret_cast<const char*>(&box) + offset);
    }
};

/// Entry distances into each box in `tnear`, and per lane whether
/// [tnear, tfar] meets [tmin, tmax]. With `Robust`, tfar is scaled by
/// 1 + 2 gamma(3) (Ize 2013), exactly as in slab_intersect<true>.
template <bool Robust, int W>
[[gnu::always_inline]] inline auto slab_test(const SlabRay<W>& r, const BoxLanes<W>& box, Lanes<W> tmin,
                                             Lanes<W> tmax, Lanes<W>& tnear) {
    Lanes<W> t0 = tmin, t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        const Lanes<W> tn = (SlabRay<W>::plane(box, r.near[a]) - r.org[a]) * r.inv_dir[a];
        Lanes<W> tf = (SlabRay<W>::plane(box, r.far[a]) - r.org[a]) * r.inv_dir[a];
        if constexpr (Robust) tf = tf * robust_scale;
        t0 = tn > t0 ? tn : t0;  // NaN-ignoring max and min, as in aabb.h
        t1 = tf < t1 ? tf : t1;
    }
    tnear = t0;
    return t0 <= t1;
}

}  // namespace raybench
