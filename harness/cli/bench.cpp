// `raybench bench --config SWEEP.toml [--out RESULTS.json] [--filter REGEX]
//                 [--threads T] [--shard i/N] [--cache DIR] [--only-needed] [--instructions]
//                 [--resume] [--order-seed N]`
#include <memory>

#include "harness/bench/run.h"
#include "harness/cli/commands.h"

namespace raybench::cli {

void add_bench(CLI::App& app) {
    auto o = std::make_shared<BenchOptions>();
    auto shard = std::make_shared<std::string>("1/1");
    auto threads = std::make_shared<int>(0);
    CLI::App* cmd = app.add_subcommand("bench", "Run a TOML sweep on Google Benchmark");
    cmd->add_option("--config", o->config, "sweep file (.toml)")->required();
    CLI::Option* out = cmd->add_option("--out", o->out, "write Google Benchmark JSON results here");
    cmd->add_option("--filter", o->filter, "only benchmarks whose name matches this regex");
    cmd->add_option("--threads", *threads, "trace with T threads, replacing the sweep's list")->check(
        CLI::Range(1, 1024));
    cmd->add_option("--shard", *shard, "run the i-th of N disjoint parts (1 <= i <= N)")->capture_default_str();
    cmd->add_option("--cache", o->cache_dir, "scene cache folder (default $RAYBENCH_CACHE or ~/.cache/raybench)");
    cmd->add_flag("--only-needed", o->only_needed, "measure only what can meet each scene's declared needs");
    cmd->add_flag("--instructions", o->instructions,
                  "also count each benchmark's build and trace instructions under valgrind's callgrind "
                  "(deterministic; slow: use a small sweep)");
    cmd->add_flag("--resume", o->resume,
                  "finish the partial run in --out: run only the benchmarks it lacks or that failed there")
        ->needs(out);
    cmd->add_option("--order-seed", o->order_seed,
                    "the order of the interleaved repetitions (a run's context records its raybench_order_seed)");
    cmd->callback([o, shard, threads] {
        o->shard = Shard::parse(*shard);
        if (*threads > 0) o->threads = *threads;
        if (const int rc = run_bench(*o); rc != 0) throw CLI::RuntimeError(rc);
    });
}

}  // namespace raybench::cli
