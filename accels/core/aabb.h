#pragma once
#include <algorithm>
#include <cmath>
#include <limits>

#include "accels/core/ray.h"
#include "accels/core/vec.h"

namespace raybench {

template <class T>
struct AABBT {
    Vec3<T> lo{std::numeric_limits<T>::infinity(), std::numeric_limits<T>::infinity(),
               std::numeric_limits<T>::infinity()};
    Vec3<T> hi{-std::numeric_limits<T>::infinity(), -std::numeric_limits<T>::infinity(),
               -std::numeric_limits<T>::infinity()};

    bool is_empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }

    void extend(const Vec3<T>& p) { lo = min(lo, p); hi = max(hi, p); }
    void extend(const AABBT& b) { lo = min(lo, b.lo); hi = max(hi, b.hi); }
    Vec3<T> extent() const { return hi - lo; }
    Vec3<T> center() const { return (lo + hi) * T(0.5); }
    T diagonal() const { return is_empty() ? T(0) : length(extent()); }
    /// Half the surface area: the SAH only ever uses ratios of areas.
    T half_area() const {
        if (is_empty()) return T(0);
        const Vec3<T> e = extent();
        return e.x * e.y + e.y * e.z + e.z * e.x;
    }
};

using AABB = AABBT<float>;

/// `gamma(n)` of Higham, as used by pbrt: a bound on the relative error of n
/// floating-point operations, n * eps / (1 - n * eps) with eps = 2^-24.
constexpr float gamma_bound(int n) {
    constexpr float eps = std::numeric_limits<float>::epsilon() * 0.5f;
    return (float(n) * eps) / (1 - float(n) * eps);
}

/// Ize 2013's factor on a far distance, 1 + 2 gamma(3): it bounds the rounding
/// of a slab distance (a subtraction, a multiplication, and the reciprocal of
/// the direction), so a box or cell the ray truly crosses is never culled.
inline constexpr float robust_scale = 1 + 2 * gamma_bound(3);

/// The largest computed entry distance at which a box or cell may still hold
/// a hit at `t`. Entry distances carry up to gamma(3) relative rounding (Ize
/// 2013), so a box that touches the closest hit (a vertex on its face) can be
/// computed as entered a few ulps beyond it, and it may hold a hit at the same
/// t that the lower-index tie rule prefers. Closest-hit pruning that compares
/// against this limit keeps every structure's answer equal to brute force's.
inline float entry_limit(float t) { return t * robust_scale; }

/// What a box traversal needs of a ray, computed once per ray.
///
/// `inv_dir` is 1/d: a direction component of +0 or -0 gives +inf or -inf, so
/// the slab distances of that axis become +-inf and the ray is inside the slab
/// exactly when its origin is. When the origin lies exactly on the slab plane
/// the product is 0 * inf = NaN; `slab_intersect` is written so that NaN never
/// tightens the interval (the ray then lies in the boundary plane and counts as
/// inside, which is the conservative answer).
struct BoxRay {
    Vec3f org;
    Vec3f inv_dir;
    explicit BoxRay(const Ray& r) : org(r.org), inv_dir{1.0f / r.dir.x, 1.0f / r.dir.y, 1.0f / r.dir.z} {}
};

/// Ordered max/min that ignore a NaN in their second argument (x86 minss/maxss
/// return the second operand when either is NaN; written this way the compiler
/// maps them to single instructions).
inline float max_ignoring_nan(float a, float b) { return b > a ? b : a; }
inline float min_ignoring_nan(float a, float b) { return b < a ? b : a; }

/// Slab test (Kay & Kajiya). Returns whether [tnear, tfar] of the ray through
/// `box`, clipped to [tmin, tmax], is non-empty, and writes tnear.
///
/// With `Robust`, tfar is scaled by 1 + 2 gamma(3) as in Ize 2013, "Robust BVH
/// Ray Traversal": it bounds the rounding of the subtraction and the
/// multiplication, so a ray that truly crosses the box is never culled by a
/// rounding error in the slab distances (which plain float slabs do at grazing
/// angles and on shared faces).
template <bool Robust>
inline bool slab_intersect(const BoxRay& r, const AABB& box, float tmin, float tmax, float& tnear, float& tfar) {
    float t0 = tmin, t1 = tmax;
    for (int a = 0; a < 3; ++a) {
        float tn = (box.lo[a] - r.org[a]) * r.inv_dir[a];
        float tf = (box.hi[a] - r.org[a]) * r.inv_dir[a];
        if (r.inv_dir[a] < 0) std::swap(tn, tf);
        if constexpr (Robust) tf *= robust_scale;
        t0 = max_ignoring_nan(t0, tn);
        t1 = min_ignoring_nan(t1, tf);
    }
    tnear = t0;
    tfar = t1;
    return t0 <= t1;
}

/// The same, for callers that need only the entry distance.
template <bool Robust>
inline bool slab_intersect(const BoxRay& r, const AABB& box, float tmin, float tmax, float& tnear) {
    float tfar;
    return slab_intersect<Robust>(r, box, tmin, tmax, tnear, tfar);
}

}  // namespace raybench
