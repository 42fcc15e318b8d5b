#pragma once
// `raybench bench`: a sweep run on Google Benchmark.
#include <cstdint>
#include <optional>
#include <string>

#include "harness/bench/select.h"

namespace raybench {

struct BenchOptions {
    std::string config;
    std::string out;            ///< Google Benchmark JSON; empty = console only
    std::string filter;         ///< ECMAScript regex over benchmark names
    std::optional<int> threads; ///< replaces the sweep's thread list
    Shard shard;
    std::string cache_dir;      ///< empty = SceneCache::default_dir()
    bool only_needed = false;   ///< skip what cannot meet a scene's `needs`
    bool instructions = false;  ///< also count each build's and trace's instructions under callgrind
    bool resume = false;        ///< run only what `out` lacks (missing or failed), keeping the rest
    std::optional<std::uint64_t> order_seed;  ///< the repetitions' order (interleave.h); none = a random one
};

/// Returns the process exit code.
int run_bench(const BenchOptions& options);

}  // namespace raybench
