// raybench_overhead: what the harness adds over a hand-written timing loop
// around the same structure on the same rays, in one process.
//
//   build/bin/raybench_overhead [SPEC] [TRIS] [RAYS] [ROUNDS]
//
// Three ways of timing one closest-hit pass over the rays, interleaved round
// by round so that machine noise hits all three alike: a bare loop calling
// intersect() once on the whole batch; the harness's Tracer (batches, FTZ,
// reusable buffers); and the Tracer inside a Google Benchmark loop, as
// `raybench bench` runs it. Prints the median rays/s of each and the ratios.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "accels/accelerator.h"
#include "accels/core/excerpt.h"
#include "accels/core/fp_mode.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "harness/bench/median.h"
#include "harness/context.h"
#include "harness/trace.h"

using namespace raybench;
using Clock = std::chrono::steady_clock;

namespace {

/// Captures the real time per iteration of the one registered benchmark.
class Capture : public benchmark::BenchmarkReporter {
public:
    double seconds_per_iteration = 0;
    bool ReportContext(const Context&) override { return true; }
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& r : runs)
            if (r.run_type == Run::RT_Iteration) seconds_per_iteration = r.real_accumulated_time / double(r.iterations);
    }
};

constexpr const char* usage = "usage: raybench_overhead [SPEC] [TRIS] [RAYS] [ROUNDS]";

/// A positive count given as the argument `what`.
std::size_t positive(const char* text, const char* what) {
    std::size_t value = 0, used = 0;
    try {
        value = std::stoul(text, &used);
    } catch (const std::exception&) {
    }
    if (used == 0 || text[used] != '\0' || value == 0 || text[0] == '-')
        throw std::invalid_argument(std::string(what) + " '" + text + "' is not a positive integer");
    return value;
}

int measure(int argc, char** argv) {
    const std::string spec = argc > 1 ? argv[1] : "bvh:split=sah-binned";
    const std::size_t tris = argc > 2 ? positive(argv[2], "TRIS") : 100000;
    const std::size_t count = argc > 3 ? positive(argv[3], "RAYS") : 100000;
    const int rounds = argc > 4 ? int(std::min<std::size_t>(positive(argv[4], "ROUNDS"), 1000)) : 9;

    const Mesh mesh = generate("sphere", tris, 1, {{"bumps", "0.05"}});
    const std::vector<Ray> rays = generate_rays("random", mesh, count, 1);
    const auto accel = make_accelerator(spec, mesh);
    std::vector<Hit> hits(rays.size());
    Tracer tracer(1);
    TraceResult result;

    int one_arg = 1;
    char name[] = "raybench_overhead";
    char* args[] = {name, nullptr};
    benchmark::Initialize(&one_arg, args);
    benchmark::RegisterBenchmark("harness", [&](benchmark::State& st) {
        for (auto _ : st) tracer.trace(*accel, rays, Query::closest, result);
    })->Unit(benchmark::kMillisecond)->Iterations(3);

    std::vector<double> bare, harness, google;
    for (int r = 0; r < rounds; ++r) {
        {
            const ScopedFlushDenormals ftz;  // the same floating-point mode as the Tracer
            const auto t0 = Clock::now();
            accel->intersect(rays, hits);
            bare.push_back(double(rays.size()) / std::chrono::duration<double>(Clock::now() - t0).count());
        }
        tracer.trace(*accel, rays, Query::closest, result);
        harness.push_back(double(rays.size()) / result.seconds);
        Capture capture;
        benchmark::RunSpecifiedBenchmarks(&capture);
        google.push_back(double(rays.size()) / capture.seconds_per_iteration);
    }
    const double b = median(bare), h = median(harness), g = median(google);
    std::printf("CPU: %s\nspec: %s, %zu triangles, %zu random rays, %d rounds, 1 thread\n", cpu_model().c_str(),
                accel->spec().c_str(), mesh.size(), rays.size(), rounds);
    std::printf("%-28s %12s %10s\n", "timing path", "Mrays/s", "vs bare");
    std::printf("%-28s %12.3f %9.1f%%\n", "bare intersect() loop", b / 1e6, 100.0);
    std::printf("%-28s %12.3f %9.1f%%\n", "Tracer (raybench trace)", h / 1e6, 100.0 * h / b);
    std::printf("%-28s %12.3f %9.1f%%\n", "Google Benchmark + Tracer", g / 1e6, 100.0 * g / b);
    benchmark::Shutdown();
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 1 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
        std::printf("%s\n", usage);
        return 0;
    }
    try {
        if (argc > 5) throw std::invalid_argument(std::to_string(argc - 1) + " arguments, at most 4 expected");
        return measure(argc, argv);
    } catch (const std::exception& e) {
        // One line, as every raybench error: the usage rides along in it.
        std::fprintf(stderr, "raybench_overhead: error: %s (%s)\n", raybench::one_line(e.what()).c_str(), usage);
        return 1;
    }
}
