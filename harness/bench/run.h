#pragma once
// `raybench bench`: a sweep run on Google Benchmark.
#include <optional>
#include <string>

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
};

/// Returns the process exit code.
int run_bench(const BenchOptions& options);

}  // namespace raybench
