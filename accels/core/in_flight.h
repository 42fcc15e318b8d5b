#pragma once
// Several rays in flight on one thread. An incoherent ray through a large
// tree waits on one cache miss after another: each node's address is known
// only once its parent is tested. Stepping K rays in turn, one node or leaf
// each, lets a step's fetch of its next node run while the other K - 1 rays
// step, so K misses overlap where one ray alone would wait on each in turn
// (the memory-level parallelism of interleaved lookups, as in Chen et al.
// 2007, "Improving hash join performance through prefetching", applied to
// traversal). Every ray takes exactly the steps it would alone: only their
// order across rays changes, never an answer.
#include <cstddef>

namespace raybench {

/// The most rays one thread keeps in flight.
inline constexpr int max_in_flight = 16;

/// Answers queries 0..n-1 on the calling thread with up to `slots` (at most
/// max_in_flight) in flight, each slot stepped once per round:
///   start(slot, i)  begins query i in `slot`; returns false if it is already
///                   answered and needs no step (an untraceable ray);
///   step(slot)      advances the query in `slot` by one step; returns false
///                   once it is finished;
///   finish(slot, i) writes the answer of query i, finished in `slot`.
template <class Start, class Step, class Finish>
void in_flight(std::size_t n, int slots, Start&& start, Step&& step, Finish&& finish) {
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

}  // namespace raybench
