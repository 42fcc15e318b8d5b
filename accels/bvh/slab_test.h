#pragma once
// The slab test of the BVH traversals, on one box or on W boxes at once
// (GCC vector extensions: with -march=native, one AVX/SSE instruction per
// step for all W lanes). It is the test of core/aabb.h's slab_intersect,
// reorganised for speed: the near and far planes of each axis are chosen once
// per ray from the sign of the direction, and it is always inlined.
//
// NaN: where an origin lies exactly on a slab plane and the direction is +-0
// along that axis, (plane - org) * inv_dir is 0 * inf = NaN; as in aabb.h, a
// NaN never tightens the interval, so the ray counts as inside the slab.
#include <immintrin.h>

#include <cstdint>

#include "core/aabb.h"
#include "core/ray.h"

namespace raybench {

/// W floats in one SIMD register; Lanes<1> is plain float.
template <int W>
struct LanesOf {
    typedef float type __attribute__((vector_size(W * sizeof(float))));
};
template <>
struct LanesOf<1> {
    using type = float;
};
template <int W>
using Lanes = typename LanesOf<W>::type;

/// A box per lane, axis by axis: bound[0] = lo, bound[1] = hi, so a ray picks
/// its near and far planes by index (no branch per node).
template <int W>
struct BoxLanes {
    Lanes<W> bound[2][3];
};

inline BoxLanes<1> box_lanes(const AABB& b) { return {{{b.lo.x, b.lo.y, b.lo.z}, {b.hi.x, b.hi.y, b.hi.z}}}; }

struct SlabRay {
    float org[3], inv_dir[3];
    int negative[3];  ///< 1 where the near plane of the axis is `hi`
    explicit SlabRay(const Ray& r) {
        const BoxRay b(r);
        for (int a = 0; a < 3; ++a) {
            org[a] = b.org[a];
            inv_dir[a] = b.inv_dir[a];
            negative[a] = b.inv_dir[a] < 0;  // -0 gives -inf: negative, like aabb.h's swap
        }
    }
};

/// The `side` (0 = lo, 1 = hi) plane of `axis`. A node's lanes are read by
/// index, from memory, with no branch; a single box lives in registers
/// (box_lanes), where an index would force it through the stack, so it is
/// selected instead.
template <int W>
[[gnu::always_inline]] inline Lanes<W> plane(const BoxLanes<W>& box, int side, int axis) {
    if constexpr (W == 1) return side ? box.bound[1][axis] : box.bound[0][axis];
    return box.bound[side][axis];
}

/// Entry distances into each box in `tnear`, and per lane whether
/// [tnear, tfar] meets [tmin, tmax]. With `Robust`, tfar is scaled by
/// 1 + 2 gamma(3) (Ize 2013), exactly as in slab_intersect<true>.
template <bool Robust, int W>
[[gnu::always_inline]] inline auto slab_test(const SlabRay& r, const BoxLanes<W>& box, Lanes<W> tmin, Lanes<W> tmax,
                                             Lanes<W>& tnear) {
    Lanes<W> t0 = tmin, t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        const Lanes<W> tn = (plane(box, r.negative[a], a) - r.org[a]) * r.inv_dir[a];
        Lanes<W> tf = (plane(box, 1 - r.negative[a], a) - r.org[a]) * r.inv_dir[a];
        if constexpr (Robust) tf = tf * (1 + 2 * gamma_bound(3));
        t0 = tn > t0 ? tn : t0;  // NaN-ignoring max and min, as in aabb.h
        t1 = tf < t1 ? tf : t1;
    }
    tnear = t0;
    return t0 <= t1;
}

/// The lanes of a W-wide comparison result as a bit mask (bit i = lane i),
/// so a traversal visits only the lanes that passed, with one bit scan each.
template <int W, class Mask>
[[gnu::always_inline]] inline unsigned lane_mask(Mask m) {
#ifdef __AVX__
    if constexpr (W == 8) return unsigned(_mm256_movemask_ps(__m256(m)));
#endif
    if constexpr (W == 4) return unsigned(_mm_movemask_ps(__m128(m)));
    unsigned bits = 0;
    for (int lane = 0; lane < W; ++lane) bits |= unsigned(m[lane] != 0) << lane;
    return bits;
}

}  // namespace raybench
