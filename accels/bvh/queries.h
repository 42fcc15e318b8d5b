#pragma once
// The two queries every BVH answers, written once for any tree whose
// traversal is `traverse<Robust, AnyHit>(ray, best, count)` searching
// [ray.tmin, best.t]: the robust or plain box test is chosen once per ray,
// outside the traversal loop.
#include <cmath>

#include "accels/core/hit.h"
#include "accels/core/ray.h"

namespace raybench {

struct BvhQueries {
    template <class Tree, class Count>
    static Hit closest(const Tree& tree, bool robust, const Ray& ray, Count& count) {
        Hit best;
        best.t = ray.tmax;
        robust ? tree.template traverse<true, false>(ray, best, count)
               : tree.template traverse<false, false>(ray, best, count);
        if (!best.found()) best.t = INFINITY;
        return best;
    }

    template <class Tree, class Count>
    static bool any(const Tree& tree, bool robust, const Ray& ray, Count& count) {
        Hit best;
        best.t = ray.tmax;
        return robust ? tree.template traverse<true, true>(ray, best, count)
                      : tree.template traverse<false, true>(ray, best, count);
    }
};

}  // namespace raybench
