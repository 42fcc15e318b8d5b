#pragma once
// The slab test of the BVH traversals on W boxes at once (GCC vector
// extensions: with -march=native, one SSE/AVX instruction per step for all W
// lanes; two lanes are half an SSE register). It is the test of core/aabb.h's
// slab_intersect, reorganised for speed: the near and far planes of each
// axis are chosen once per ray from the sign of the direction, and it is
// always inlined.
//
// NaN: where an origin lies exactly on a slab plane and the direction is +-0
// along that axis, (plane - org) * inv_dir is 0 * inf = NaN; as in aabb.h, a
// NaN never tightens the interval, so the ray counts as inside the slab.
#include <immintrin.h>

#include <bit>
#include <cstdint>

#include "core/aabb.h"
#include "core/ray.h"

namespace raybench {

/// W floats in one SIMD register, and W integers of the same width.
template <int W>
struct LanesOf {
    typedef float type __attribute__((vector_size(W * sizeof(float))));
    typedef std::int32_t bits __attribute__((vector_size(W * sizeof(float))));
};
template <int W>
using Lanes = typename LanesOf<W>::type;

/// `x` in every lane: one broadcast. Written as an integer OR with zero,
/// which GCC folds away: `Lanes<W>{} + x` is an addition it must keep (-0 + 0
/// is +0, and the project builds with -frounding-math), and a vector built
/// lane by lane costs an instruction per lane.
template <int W>
[[gnu::always_inline]] inline Lanes<W> splat(float x) {
    return (Lanes<W>)(typename LanesOf<W>::bits{} | std::bit_cast<std::int32_t>(x));
}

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
    // A constant: under -frounding-math GCC would divide at every node.
    constexpr float robust_scale = 1 + 2 * gamma_bound(3);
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

/// The lanes of a W-wide comparison result as a bit mask (bit i = lane i),
/// so a traversal visits only the lanes that passed, with one bit scan each.
template <int W, class Mask>
[[gnu::always_inline]] inline unsigned lane_mask(Mask m) {
    // Two lanes are the low half of an SSE register: widened, one movmskps.
    if constexpr (W == 2) return unsigned(_mm_movemask_ps(__m128(__builtin_shufflevector(m, m, 0, 1, 1, 1)))) & 3u;
#ifdef __AVX__
    if constexpr (W == 8) return unsigned(_mm256_movemask_ps(__m256(m)));
#endif
    if constexpr (W == 4) return unsigned(_mm_movemask_ps(__m128(m)));
    unsigned bits = 0;
    for (int lane = 0; lane < W; ++lane) bits |= unsigned(m[lane] != 0) << lane;
    return bits;
}

}  // namespace raybench
