#pragma once
#include <cmath>

#include "accels/core/vec.h"

namespace raybench {

/// A ray `org + t * dir` for `tmin <= t <= tmax`, both ends included.
/// `dir` need not be normalised: t is measured in units of `dir`.
template <class T>
struct RayT {
    Vec3<T> org;
    Vec3<T> dir;
    T tmin = T(0);
    T tmax = T(INFINITY);
};

using Ray = RayT<float>;

/// Whether a ray can hit anything at all. By convention a ray with a NaN or
/// infinite origin or direction, a NaN bound, or `tmin > tmax` hits nothing;
/// every accelerator checks this once per ray, so no kernel or traversal ever
/// sees such a ray (and none can stall on one).
template <class T>
inline bool is_traceable(const RayT<T>& r) {
    return is_finite(r.org) && is_finite(r.dir) && !std::isnan(r.tmin) && !std::isnan(r.tmax) &&
           r.tmin <= r.tmax && !(r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0);
}

}  // namespace raybench
