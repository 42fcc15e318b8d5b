#pragma once
// Several rays in flight on one thread. An incoherent ray through a large
// tree waits on one cache miss after another: each node's address is known
// only once its parent is tested. Stepping K rays in turn, one node or leaf
// each, lets a step's fetch of its next node run while the other K - 1 rays
// step, so K misses overlap where one ray alone would wait on each in turn.
// A slot whose ray finishes takes the batch's next ray at once, so K stay in
// flight (Kocberber et al. 2015, "Asynchronous Memory Access Chaining", for
// pointer-chasing lookups, applied here to traversal). Every ray takes
// exactly the steps it would alone: only their order across rays changes,
// never an answer.
//
// A tree walks a ray a step at a time: `Walk(tree, ray)` begins a walk over
// [ray.tmin, ray.tmax] (its `best`, the closest hit so far, or `found`, an
// any-hit answer), and `tree.step<Alone>(walk, count)` tests one node or
// leaf, fetches what the walk tests next and returns false once it is
// finished (`Alone`: no other ray is in flight on the thread, so the step
// may also fetch what it will only need later). `tree.empty()` says there is
// nothing to walk.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>

#include "accels/core/hit.h"
#include "accels/core/ray.h"
#include "accels/core/stats.h"

namespace raybench {

/// The most rays one thread keeps in flight, and how many by default: one,
/// since walking several pays only where the rays miss the caches one after
/// another (incoherent rays through a tree larger than the caches) and costs
/// where they do not (the 8-wide BVH loses 8-37% on coherent rays or a tree
/// that fits the caches: PERFORMANCE.md).
inline constexpr int max_in_flight = 32;
inline constexpr int default_in_flight = 1;

/// Answers queries 0..n-1 on the calling thread with up to `slots` (at most
/// max_in_flight) in flight, each slot stepped once per round:
///   start(slot, i)  begins query i in `slot`; returns false if it is already
///                   answered and needs no step (an untraceable ray);
///   step(slot)      advances the query in `slot` by one step; returns false
///                   once it is finished;
///   finish(slot, i) writes the answer of query i, finished in `slot`.
template <class Start, class Step, class Finish>
[[gnu::always_inline]] inline void in_flight(std::size_t n, int slots, Start&& start, Step&& step, Finish&& finish) {
    std::size_t query[max_in_flight];
    int live_slot[max_in_flight];  // live_slot[0, live) are the slots in flight
    int live = 0;
    std::size_t next = 0;
    // Begins the next query that needs steps in `slot`; false if none is left.
    const auto begin_next = [&](int slot) {
        for (; next < n; ++next)
            if (start(slot, next)) {
                query[slot] = next++;
                return true;
            }
        return false;
    };
    for (int slot = 0; slot < slots && begin_next(slot); ++slot) live_slot[live++] = slot;
    while (live > 0)
        for (int k = 0; k < live;) {
            const int slot = live_slot[k];
            if (!step(slot)) {
                finish(slot, query[slot]);
                if (!begin_next(slot)) {
                    live_slot[k] = live_slot[--live];  // no query left for it: the last live slot steps here
                    continue;
                }
            }
            ++k;
        }
}

/// The answer of a closest-hit walk: its best hit, at t = inf if none.
inline Hit closest_hit(Hit best) {
    if (!best.found()) best.t = INFINITY;
    return best;
}

/// One ray walked alone; the finished walk holds the answer.
template <class Walk, class Tree, class Count>
[[gnu::always_inline]] inline Walk walk_alone(const Tree& tree, const Ray& ray, Count& count) {
    Walk walk(tree, ray);
    if (!tree.empty())
        while (tree.template step<true>(walk, count)) {
        }
    return walk;
}

/// Walks every ray of `rays` with `slots` in flight and calls
/// `answer(i, walk)` as ray i's walk finishes; the walk is null for a ray
/// with nothing to walk (untraceable, or an empty tree).
template <class Walk, class Tree, class Answer>
void walk_in_flight(const Tree& tree, int slots, std::span<const Ray> rays, const Answer& answer) {
    union Slot {
        Slot() {}  // each walk is constructed as its ray begins
        Walk walk;
    };
    Slot slot[max_in_flight];
    NoCounter none;
    const bool empty = tree.empty();
    in_flight(
        rays.size(), slots,
        [&](int s, std::size_t i) {
            if (empty || !is_traceable(rays[i])) {
                answer(i, static_cast<const Walk*>(nullptr));
                return false;
            }
            new (&slot[s].walk) Walk(tree, rays[i]);
            return true;
        },
        // Inlined into the loop (GCC's attribute, the one a lambda takes):
        // as a call, a step traced the 1M sphere 10-15% slower.
        [&](int s) __attribute__((always_inline)) { return tree.template step<false>(slot[s].walk, none); },
        [&](int s, std::size_t i) { answer(i, &slot[s].walk); });
}

template <class Walk, class Tree>
void closest_in_flight(const Tree& tree, int slots, std::span<const Ray> rays, std::span<Hit> hits) {
    walk_in_flight<Walk>(tree, slots, rays,
                         [&](std::size_t i, const Walk* walk) { hits[i] = walk ? closest_hit(walk->best) : Hit{}; });
}

template <class Walk, class Tree>
void any_in_flight(const Tree& tree, int slots, std::span<const Ray> rays, std::span<std::uint8_t> occluded) {
    walk_in_flight<Walk>(tree, slots, rays,
                         [&](std::size_t i, const Walk* walk) { occluded[i] = walk && walk->found; });
}

}  // namespace raybench
