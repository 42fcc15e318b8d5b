#pragma once
// The two queries every BVH answers, for one ray or for a batch with several
// rays in flight (core/in_flight.h), written once for any tree that walks a
// ray a step at a time: `Tree::Walk<Robust, AnyHit>(ray)` begins a walk over
// [ray.tmin, ray.tmax] (its `best` and `found` are the answer so far) and
// `tree.step<Alone>(walk, count)` advances it, false once it is finished
// (`Alone`: no other ray is in flight on the thread). The robust
// or plain box test is chosen once per ray or batch, outside the loops.
#include <cmath>
#include <cstdint>
#include <span>

#include "accels/core/hit.h"
#include "accels/core/in_flight.h"
#include "accels/core/ray.h"
#include "accels/core/stats.h"

namespace raybench {

struct BvhQueries {
    template <class Tree, class Count>
    static Hit closest(const Tree& tree, bool robust, const Ray& ray, Count& count) {
        return robust ? closest_hit(alone<true, false>(tree, ray, count))
                      : closest_hit(alone<false, false>(tree, ray, count));
    }

    template <class Tree, class Count>
    static bool any(const Tree& tree, bool robust, const Ray& ray, Count& count) {
        return robust ? alone<true, true>(tree, ray, count).found : alone<false, true>(tree, ray, count).found;
    }

    template <class Tree>
    static void closest(const Tree& tree, bool robust, int slots, std::span<const Ray> rays, std::span<Hit> hits) {
        const auto answer = [&](std::size_t i, const auto* walk) { hits[i] = walk ? closest_hit(*walk) : Hit{}; };
        robust ? together<true, false>(tree, slots, rays, answer) : together<false, false>(tree, slots, rays, answer);
    }

    template <class Tree>
    static void any(const Tree& tree, bool robust, int slots, std::span<const Ray> rays,
                    std::span<std::uint8_t> occluded) {
        const auto answer = [&](std::size_t i, const auto* walk) { occluded[i] = walk && walk->found; };
        robust ? together<true, true>(tree, slots, rays, answer) : together<false, true>(tree, slots, rays, answer);
    }

private:
    template <class Walk>
    static Hit closest_hit(const Walk& walk) {
        Hit best = walk.best;
        if (!best.found()) best.t = INFINITY;
        return best;
    }

    template <bool Robust, bool AnyHit, class Tree, class Count>
    [[gnu::always_inline]] static auto alone(const Tree& tree, const Ray& ray, Count& count) {
        typename Tree::template Walk<Robust, AnyHit> walk(ray);
        if (!tree.empty())
            while (tree.template step<true>(walk, count)) {
            }
        return walk;
    }

    /// `answer(i, walk)` for each ray i, walked with `slots` in flight; the
    /// walk is null for a ray with nothing to walk (untraceable, or an empty
    /// tree).
    template <bool Robust, bool AnyHit, class Tree, class Answer>
    static void together(const Tree& tree, int slots, std::span<const Ray> rays, const Answer& answer) {
        using Walk = typename Tree::template Walk<Robust, AnyHit>;
        union Slot {
            Slot() {}  // each walk is constructed as its ray begins
            Walk walk;
        };
        Slot slot[max_in_flight];
        NoCounter none;
        in_flight(
            rays.size(), slots,
            [&](int s, std::size_t i) {
                if (!is_traceable(rays[i]) || tree.empty()) {
                    answer(i, static_cast<const Walk*>(nullptr));
                    return false;
                }
                new (&slot[s].walk) Walk(rays[i]);
                return true;
            },
            [&](int s) { return tree.template step<false>(slot[s].walk, none); },
            [&](int s, std::size_t i) { answer(i, &slot[s].walk); });
    }
};

}  // namespace raybench
