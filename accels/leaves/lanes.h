#pragma once
// SIMD lanes through GCC vector extensions: W floats in one register (with
// -march=native one SSE, AVX or AVX-512 instruction per operation on all of
// them), for the BVHs' box tests and triangle packs.
#include <immintrin.h>

#include <bit>
#include <cstdint>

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
/// is +0), and a vector built lane by lane costs an instruction per lane.
template <int W>
[[gnu::always_inline]] inline Lanes<W> splat(float x) {
    return (Lanes<W>)(typename LanesOf<W>::bits{} | std::bit_cast<std::int32_t>(x));
}

/// The lanes of a W-wide comparison result as a bit mask (bit i = lane i),
/// so a loop visits only the lanes that passed, with one bit scan each.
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
