#pragma once
// SIMD lanes through GCC vector extensions: W floats (or doubles) in one
// register (with -march=native one SSE, AVX or AVX-512 instruction per
// operation on all of them), for the BVHs' box tests and triangle packs.
#include <immintrin.h>

#include <bit>
#include <cstdint>
#include <type_traits>

namespace raybench {

/// W floats (or doubles) in one SIMD register, and W integers of the same width.
template <int W, class T = float>
struct LanesOf {
    static_assert(sizeof(T) == 4 || sizeof(T) == 8);
    using Integer = std::conditional_t<sizeof(T) == 4, std::int32_t, std::int64_t>;
    typedef T type __attribute__((vector_size(W * sizeof(T))));
    typedef Integer bits __attribute__((vector_size(W * sizeof(T))));
};
template <int W, class T = float>
using Lanes = typename LanesOf<W, T>::type;

/// `x` in every lane: one broadcast. Written as an integer OR with zero,
/// which GCC folds away: `Lanes<W>{} + x` is an addition it must keep (-0 + 0
/// is +0), and a vector built lane by lane costs an instruction per lane.
template <int W, class T = float>
[[gnu::always_inline]] inline Lanes<W, T> splat(std::type_identity_t<T> x) {
    using Integer = typename LanesOf<W, T>::Integer;
    return (Lanes<W, T>)(typename LanesOf<W, T>::bits{} | std::bit_cast<Integer>(x));
}

/// The lanes of a W-wide comparison result as a bit mask (bit i = lane i),
/// so a loop visits only the lanes that passed, with one bit scan each.
template <int W, class Mask>
[[gnu::always_inline]] inline unsigned lane_mask(Mask m) {
    constexpr bool doubles = sizeof(Mask) == W * 8;
    // Two lanes are the low half of an SSE register: widened, one movmskps.
    if constexpr (W == 2 && !doubles) return unsigned(_mm_movemask_ps(__m128(__builtin_shufflevector(m, m, 0, 1, 1, 1)))) & 3u;
#ifdef __AVX__
    if constexpr (W == 8 && !doubles) return unsigned(_mm256_movemask_ps(__m256(m)));
    if constexpr (W == 4 && doubles) return unsigned(_mm256_movemask_pd(__m256d(m)));
    if constexpr (W == 8 && doubles)  // two AVX registers of four
        return unsigned(_mm256_movemask_pd(__m256d(__builtin_shufflevector(m, m, 0, 1, 2, 3)))) |
               unsigned(_mm256_movemask_pd(__m256d(__builtin_shufflevector(m, m, 4, 5, 6, 7)))) << 4;
#endif
    if constexpr (W == 4 && !doubles) return unsigned(_mm_movemask_ps(__m128(m)));
    unsigned bits = 0;
    for (int lane = 0; lane < W; ++lane) bits |= unsigned(m[lane] != 0) << lane;
    return bits;
}

/// Float lanes widened to `T` (for the double kernels' packs; for float, the
/// lanes themselves): one conversion per lane, as the scalar kernels convert.
template <class T, class FloatLanes>
[[gnu::always_inline]] inline Lanes<int(sizeof(FloatLanes) / sizeof(float)), T> widen(const FloatLanes& x) {
    return __builtin_convertvector(x, Lanes<int(sizeof(FloatLanes) / sizeof(float)), T>);
}

/// Lanes of float or double rounded to float (float lanes stay themselves).
template <class RealLanes>
[[gnu::always_inline]] inline Lanes<int(sizeof(RealLanes) / sizeof(RealLanes{}[0]))> to_float(const RealLanes& x) {
    return __builtin_convertvector(x, Lanes<int(sizeof(RealLanes) / sizeof(RealLanes{}[0]))>);
}

}  // namespace raybench
