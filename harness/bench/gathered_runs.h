#pragma once
// A benchmark's repetitions, measured apart (each its own Google Benchmark
// entry, interleaved with other benchmarks' repetitions: interleave.h), put
// back together as Google Benchmark reports repetitions: numbered
// 0..n-1 in the order they ran, followed by the statistics it computes over
// them (mean, median, stddev, cv) with its own statistic functions.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace raybench {

using BenchmarkRun = benchmark::BenchmarkReporter::Run;

/// `runs`: one benchmark's repetitions, in the order they ran. Returns them
/// numbered as benchmark `family` of the run, and their aggregates where two
/// or more succeeded.
inline std::vector<BenchmarkRun> gathered_runs(std::vector<BenchmarkRun> runs, std::int64_t family) {
    std::vector<double> real, cpu;  // per iteration: each repetition ran its own number of them
    std::map<std::string, std::vector<double>> counters;
    const BenchmarkRun* first_ok = nullptr;
    for (std::size_t r = 0; r < runs.size(); ++r) {
        BenchmarkRun& run = runs[r];
        run.family_index = family;
        run.per_family_instance_index = 0;
        run.repetition_index = std::int64_t(r);
        run.repetitions = std::int64_t(runs.size());
        if (run.error_occurred) continue;
        if (!first_ok) first_ok = &run;
        real.push_back(run.real_accumulated_time / double(run.iterations));
        cpu.push_back(run.cpu_accumulated_time / double(run.iterations));
        for (const auto& [name, counter] : run.counters) counters[name].push_back(counter.value);
    }
    if (real.size() < 2) return runs;  // as Google Benchmark: no statistics of one repetition

    std::vector<BenchmarkRun> aggregates;
    for (const benchmark::internal::Statistics& statistic : *first_ok->statistics) {
        BenchmarkRun a = *first_ok;
        a.run_type = BenchmarkRun::RT_Aggregate;
        a.aggregate_name = statistic.name_;
        a.aggregate_unit = statistic.unit_;
        a.repetition_index = BenchmarkRun::no_repetition_index;
        // Google Benchmark's convention: an aggregate's iterations are the
        // repetitions, and its times are reported divided by them (a cv,
        // a percentage, is reported as it is).
        a.iterations = benchmark::IterationCount(real.size());
        const double scale = statistic.unit_ == benchmark::kTime ? double(real.size()) : 1.0;
        a.real_accumulated_time = statistic.compute_(real) * scale;
        a.cpu_accumulated_time = statistic.compute_(cpu) * scale;
        // Every repetition of a benchmark sets the same counters (BenchRunner::run).
        for (auto& [name, counter] : a.counters) counter.value = statistic.compute_(counters.at(name));
        aggregates.push_back(std::move(a));
    }
    runs.insert(runs.end(), aggregates.begin(), aggregates.end());
    return runs;
}

}  // namespace raybench
