#pragma once
// `raybench bench`: a sweep run on Google Benchmark.
#include <optional>
#include <string>
#include <vector>

#include "harness/bench/sweep.h"

namespace raybench {

/// `--shard i/N`: the i-th of N disjoint parts of a sweep (1 <= i <= N).
struct Shard {
    int index = 1, count = 1;
    static Shard parse(const std::string& text);
};

struct BenchOptions {
    std::string config;
    std::string out;            ///< Google Benchmark JSON; empty = console only
    std::string filter;         ///< ECMAScript regex over benchmark names
    std::optional<int> threads; ///< replaces the sweep's thread list
    Shard shard;
    std::string cache_dir;      ///< empty = SceneCache::default_dir()
    bool only_needed = false;   ///< skip what cannot meet a scene's `needs`
};

/// The cases of `sweep` in `shard` whose names match `filter`. Shards cut the
/// full expansion before the filter, so a sweep's shards are disjoint and
/// together cover it whatever the filter.
/// With `only_needed`, cases a scene's `needs` rule out are dropped (after
/// sharding, so shards stay aligned with an unfiltered run's).
std::vector<BenchCase> select_cases(const Sweep& sweep, const std::string& filter, Shard shard,
                                    bool only_needed = false);

/// Returns the process exit code.
int run_bench(const BenchOptions& options);

}  // namespace raybench
