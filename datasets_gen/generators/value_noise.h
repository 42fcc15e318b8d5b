#pragma once
// Seeded lattice noise for the sphere's bumps and the terrain's heights.
#include <cmath>
#include <cstdint>

#include "accels/core/vec.h"
#include "datasets_gen/random.h"

namespace raybench {

/// A pseudo-random value in [-1, 1) fixed to one integer lattice point: the
/// coordinates are folded one at a time through SplitMix64's mixer.
inline double lattice_value(std::uint64_t seed, std::int64_t x, std::int64_t y, std::int64_t z) {
    std::uint64_t h = Random(seed ^ std::uint64_t(x)).next_u64();
    h = Random(h ^ std::uint64_t(y)).next_u64();
    h = Random(h ^ std::uint64_t(z)).next_u64();
    return double(h >> 11) * 0x1.0p-52 - 1.0;
}

/// Value noise: lattice values blended with Perlin's (2002) quintic fade
/// 6t^5 - 15t^4 + 10t^3, so the result is C2 (smooth normals on a displaced
/// surface) and, being a convex blend, stays in [-1, 1].
inline double value_noise(std::uint64_t seed, const Vec3d& p) {
    const auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
    const Vec3d cell{std::floor(p.x), std::floor(p.y), std::floor(p.z)};
    const Vec3d f = p - cell;
    const Vec3d w{fade(f.x), fade(f.y), fade(f.z)};
    const auto ix = std::int64_t(cell.x), iy = std::int64_t(cell.y), iz = std::int64_t(cell.z);
    const auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    double along_y[2];
    for (int dz = 0; dz < 2; ++dz) {
        const double c0 = lerp(lattice_value(seed, ix, iy, iz + dz), lattice_value(seed, ix + 1, iy, iz + dz), w.x);
        const double c1 =
            lerp(lattice_value(seed, ix, iy + 1, iz + dz), lattice_value(seed, ix + 1, iy + 1, iz + dz), w.x);
        along_y[dz] = lerp(c0, c1, w.y);
    }
    return lerp(along_y[0], along_y[1], w.z);
}

/// Fractal sum (fBm) of `octaves` independent value noises, each at twice the
/// frequency and `gain` times the amplitude of the one before, divided by the
/// total amplitude so the result stays in [-1, 1].
inline double fractal_noise(std::uint64_t seed, Vec3d p, int octaves, double gain) {
    Random octave_seeds(seed);
    double sum = 0, total = 0, amplitude = 1;
    for (int o = 0; o < octaves; ++o) {
        sum += amplitude * value_noise(octave_seeds.next_u64(), p);
        total += amplitude;
        amplitude *= gain;
        p = p * 2.0;
    }
    return sum / total;
}

}  // namespace raybench
