#pragma once
// What the ray kinds share: directions uniform on the sphere and a mesh's
// extent made usable for placing rays.
#include <algorithm>
#include <cmath>

#include "core/aabb.h"
#include "core/vec.h"
#include "random.h"

namespace raybench {

/// Uniform on the unit sphere by Marsaglia (1972): (u, v) uniform in the unit
/// disk by rejection, then (2u sqrt(1 - s), 2v sqrt(1 - s), 1 - 2s) with
/// s = u^2 + v^2. Only +, *, sqrt: bit-identical on every machine.
inline Vec3d uniform_direction(Random& random) {
    for (;;) {
        const double u = random.uniform(-1, 1), v = random.uniform(-1, 1), s = u * u + v * v;
        if (s >= 1 || s == 0) continue;
        const double w = 2 * std::sqrt(1 - s);
        return {u * w, v * w, 1 - 2 * s};
    }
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

}  // namespace raybench
