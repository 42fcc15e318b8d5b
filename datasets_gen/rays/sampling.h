#pragma once
// What the ray kinds share: directions uniform on the sphere or cosine-weighted
// about a normal, and a mesh's extent made usable for placing rays. Sampling
// uses only +, *, / and sqrt, so a seed gives bit-identical rays everywhere.
#include <algorithm>
#include <cmath>

#include "accels/core/aabb.h"
#include "accels/core/vec.h"
#include "datasets_gen/random.h"

namespace raybench {

/// (u, v) uniform in the open unit disk, by rejection; s = u^2 + v^2 < 1.
struct DiskPoint {
    double u, v, s;
};
inline DiskPoint uniform_in_disk(Random& random) {
    for (;;) {
        const double u = random.uniform(-1, 1), v = random.uniform(-1, 1), s = u * u + v * v;
        if (s < 1) return {u, v, s};
    }
}

/// Uniform on the unit sphere by Marsaglia (1972): (u, v) uniform in the unit
/// disk, then (2u sqrt(1 - s), 2v sqrt(1 - s), 1 - 2s).
inline Vec3d uniform_direction(Random& random) {
    for (;;) {
        const DiskPoint d = uniform_in_disk(random);
        if (d.s == 0) continue;
        const double w = 2 * std::sqrt(1 - d.s);
        return {d.u * w, d.v * w, 1 - 2 * d.s};
    }
}

/// Unit vectors t, b with (t, b, n) orthonormal and right-handed, for a unit n:
/// Duff et al. 2017, "Building an Orthonormal Basis, Revisited" (stable as
/// n.z -> -1, no branch but the sign).
struct Frame {
    Vec3d t, b, n;
};
inline Frame frame_about(const Vec3d& n) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double c = n.x * n.y * a;
    return {{1 + sign * n.x * n.x * a, sign * c, -sign * n.x}, {c, sign + n.y * n.y * a, -n.y}, n};
}

/// Cosine-weighted about the unit normal n (pdf cos(theta) / pi) by Malley's
/// method: a point uniform in the disk lifted onto the hemisphere,
/// z = sqrt(1 - u^2 - v^2).
inline Vec3d cosine_direction(Random& random, const Vec3d& n) {
    const Frame f = frame_about(n);
    const DiskPoint d = uniform_in_disk(random);
    return f.t * d.u + f.b * d.v + f.n * std::sqrt(1 - d.s);
}

/// The bounds' extent with no flat axis: an axis thinner than a tenth of the
/// largest gets that tenth (a flat terrain still gets rays from above and
/// below), and a single point gets a unit cube.
inline Vec3d nonflat_extent(const AABB& bounds) {
    Vec3d e(bounds.extent());
    const double floor = max_component(e) > 0 ? 0.1 * max_component(e) : 1.0;
    return {std::max(e.x, floor), std::max(e.y, floor), std::max(e.z, floor)};
}

inline Ray ray_from(const Vec3d& org, const Vec3d& dir) { return {Vec3f(org), Vec3f(dir)}; }

/// A seed for a stream independent of the one `seed` starts (SplitMix64
/// streams of nearby seeds overlap, shifted), for a kind that draws from two.
inline std::uint64_t substream_seed(std::uint64_t seed, std::uint64_t stream) {
    return Random(seed ^ (stream * 0xD6E8FEB86659FD93ull)).next_u64();
}

/// An index uniform in [0, n), n > 0 (the modulo bias is below 2^-32 for any
/// mesh that fits in memory).
inline std::size_t uniform_index(Random& random, std::size_t n) { return std::size_t(random.next_u64() % n); }

}  // namespace raybench
