#pragma once
// Which benchmarks of a sweep a run measures: a shard of the expanded sweep,
// a name filter, and the scenes' needs.
#include <string>
#include <vector>

#include "harness/bench/sweep.h"

namespace raybench {

/// `--shard i/N`: the i-th of N disjoint parts of a sweep (1 <= i <= N).
struct Shard {
    int index = 1, count = 1;
    static Shard parse(const std::string& text);
};

/// The cases of `sweep` in `shard` whose names match `filter`. Shards cut the
/// full expansion before the filter, so a sweep's shards are disjoint and
/// together cover it whatever the filter.
/// With `only_needed`, cases a scene's `needs` rule out are dropped (after
/// sharding, so shards stay aligned with an unfiltered run's).
std::vector<BenchCase> select_cases(const Sweep& sweep, const std::string& filter, Shard shard,
                                    bool only_needed = false);

}  // namespace raybench
