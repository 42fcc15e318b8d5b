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

/// The largest coordinate magnitude raybench traces. Embree ignores vertices
/// beyond its FLT_LARGE (1.844e18) and aborts the process on a ray component
/// beyond it, so mesh files with such vertices are refused, and a ray with
/// such a component is untraceable in every structure alike.
inline constexpr float max_magnitude = 1.8e18f;

/// Whether a ray can hit anything at all. By convention a ray with a NaN,
/// infinite or beyond-`max_magnitude` origin or direction component, a NaN
/// bound, or `tmin > tmax` hits nothing; every accelerator checks this once
/// per ray, so no kernel, traversal or engine ever sees such a ray (and none
/// can stall or abort on one).
template <class T>
inline bool is_traceable(const RayT<T>& r) {
    const auto within = [](const Vec3<T>& v) {  // false for NaN too
        return std::abs(v.x) <= T(max_magnitude) && std::abs(v.y) <= T(max_magnitude) &&
               std::abs(v.z) <= T(max_magnitude);
    };
    return within(r.org) && within(r.dir) && !std::isnan(r.tmin) && !std::isnan(r.tmax) && r.tmin <= r.tmax &&
           !(r.dir.x == 0 && r.dir.y == 0 && r.dir.z == 0);
}

}  // namespace raybench
