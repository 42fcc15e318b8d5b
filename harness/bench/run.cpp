// A sweep, expanded, becomes one Google Benchmark entry per combination.
// What is timed is only the tracing of the scene's rays (wall time, all
// threads, and the tracing threads' CPU time beside it); the build is timed
// apart, over its own repetitions, and the counting traversal, the accuracy
// check and the sweep's baseline, traced between the timed passes, run
// outside the timed loop.
#include "harness/bench/run.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "accels/core/memory_budget.h"
#include "datasets_gen/atomic_file.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/mesh_io.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "datasets_gen/scene_cache.h"
#include "datasets_gen/simplify.h"
#include "harness/accuracy.h"
#include "harness/bench/counters.h"
#include "harness/bench/gathered_runs.h"
#include "harness/bench/instructions.h"
#include "harness/bench/interleave.h"
#include "harness/bench/json_text.h"
#include "harness/bench/median.h"
#include "harness/bench/resume.h"
#include "harness/bench/machine_load.h"
#include "harness/bench/sweep.h"
#include "harness/context.h"
#include "harness/sha256.h"
#include "harness/trace.h"

namespace raybench {

namespace {

/// A scene at one size, with its rays and the reference's answers to them
/// on the full mesh; `mesh` is what the structures are built from (the full
/// mesh, or a simplification of it traced with the same rays).
struct PreparedScene {
    Mesh mesh;
    double diagonal = 0;  ///< of the full mesh's bounds
    std::vector<Ray> rays;
    std::vector<Hit> reference_hits;
    std::vector<std::uint8_t> reference_occluded;
    std::unique_ptr<Accelerator> baseline;  ///< the sweep's baseline on `mesh`, made by the first case that needs it
};

std::string mesh_description(const SceneSpec& s, std::size_t tris) {
    std::string d = "mesh v1";
    if (!s.mesh.empty()) {
        // A file is identified by its path, size and modification time.
        if (!std::filesystem::is_regular_file(s.mesh))
            throw MeshFileError(s.mesh + (std::filesystem::exists(s.mesh) ? ": not a regular file" : ": no such file"));
        const auto size = std::filesystem::file_size(s.mesh);
        const auto mtime = std::filesystem::last_write_time(s.mesh).time_since_epoch().count();
        return d + "|file=" + std::filesystem::absolute(s.mesh).string() + "|size=" + std::to_string(size) +
               "|mtime=" + std::to_string(mtime);
    }
    d += "|generator=" + s.generator + "|tris=" + std::to_string(tris) + "|seed=" + std::to_string(s.seed);
    for (const auto& [k, v] : s.set) d += "|" + k + "=" + v;
    return d;
}

PreparedScene prepare(SceneCache& cache, const SceneSpec& s, std::size_t tris, double ratio) {
    PreparedScene p;
    const std::string md = mesh_description(s, tris);
    p.mesh = s.mesh.empty() ? cache.mesh(md, [&] { return generate(s.generator, tris, s.seed, s.set); })
                            : read_mesh(s.mesh);
    p.diagonal = p.mesh.bounds().diagonal();
    std::string rd = md + "|rays=" + s.rays + "|count=" + std::to_string(s.ray_count) + "|seed=" +
                     std::to_string(s.seed);
    for (const auto& [k, v] : s.ray_set) rd += "|" + k + "=" + v;
    p.rays = cache.rays(rd, [&] { return generate_rays(s.rays, p.mesh, s.ray_count, s.seed, s.ray_set); });
    // The reference is built only if one of its answers is not cached yet.
    std::unique_ptr<Accelerator> reference;
    auto ref = [&]() -> const Accelerator& {
        if (!reference) reference = make_accelerator(reference_spec, p.mesh);
        return *reference;
    };
    Tracer tracer(1);
    const std::string hd = rd + "|reference=" + reference_spec;
    p.reference_hits = cache.hits(hd + "|closest", [&] { return tracer.trace(ref(), p.rays, Query::closest).hits; });
    p.reference_occluded =
        cache.flags(hd + "|any", [&] { return tracer.trace(ref(), p.rays, Query::any).occluded; });
    if (ratio != 1.0) {
        reference.reset();
        const Mesh& full = p.mesh;
        p.mesh = cache.mesh(md + "|simplify=" + std::to_string(ratio), [&] { return simplify(full, ratio); });
    }
    return p;
}

std::string clock_text(double seconds) {
    const long s = long(seconds + 0.5);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
    return buf;
}

/// Runs the cases' repetitions in their interleaved order (interleave.h),
/// keeping the current scene in memory and, while they fit, its structures.
class BenchRunner {
public:
    BenchRunner(const Sweep& sweep, std::vector<BenchCase> cases, SceneCache& cache)
        : sweep_(sweep),
          most_threads_(*std::max_element(sweep.threads.begin(), sweep.threads.end())),
          cases_(std::move(cases)),
          cache_(cache),
          start_(std::chrono::steady_clock::now()),
          measured_(cases_.size()) {}

    /// One Google Benchmark entry per repetition, in the order `seed` draws.
    void register_all(std::uint64_t seed) {
        std::vector<std::size_t> scene_group(cases_.size());
        for (std::size_t i = 0; i < cases_.size(); ++i)
            scene_group[i] = i > 0 && scene_key(cases_[i]) == scene_key(cases_[i - 1]) ? scene_group[i - 1] : i;
        slots_ = interleaved_order(scene_group, sweep_.repetitions, seed);
        for (std::size_t slot = 0; slot < slots_.size(); ++slot) {
            const std::size_t i = slots_[slot];
            // Repetitions and min_time go in as global flags (see run_bench):
            // set per benchmark, Google Benchmark would append them to the
            // names, which must stay `scene/tris/rays/spec/query/threads`.
            benchmark::RegisterBenchmark(cases_[i].name().c_str(),
                                         [this, slot, i](benchmark::State& st) { run(slot, i, st); })
                ->Unit(benchmark::kMillisecond);
        }
    }

    /// Prepares every scene of the run once, one at a time, before anything
    /// is timed (its mesh, rays and reference answers go to the cache), so a
    /// scene that cannot be made is reported now, not after every other
    /// benchmark has run. Its benchmarks fail with the same error later.
    void check_scenes() {
        std::set<std::tuple<const SceneSpec*, std::size_t, double>> seen;
        for (const BenchCase& c : cases_) {
            if (!seen.insert(scene_key(c)).second) continue;
            try {
                prepare(cache_, *c.scene, c.tris, c.simplify);
            } catch (const std::exception& e) {
                std::cerr << "raybench: error: scene '" << c.scene->name << "'"
                          << (c.scene->mesh.empty() ? " at " + std::to_string(c.tris) + " triangles" : "")
                          << (c.simplify != 1.0 ? " simplified to " + std::to_string(c.simplify) : "") << ": "
                          << e.what() << " (its benchmarks fail; the others run)\n";
            }
        }
    }

    /// Under callgrind (`bench --instructions`): counts each distinct
    /// benchmark's build and one pass over its rays, on one thread, dumped
    /// as `build <i>` and `trace <i>`; nothing is timed.
    void count_instructions() {
        for (std::size_t i = 0; i < cases_.size(); ++i) {
            if (counted_as(i) != i) continue;
            const BenchCase& c = cases_[i];
            try {
                const PreparedScene& s = scene_for(c);
                std::unique_ptr<Accelerator> accel;
                count_instructions_of("build " + std::to_string(i),
                                      [&] { accel = make_accelerator(c.accel, s.mesh, BuildOptions{1}); });
                Tracer tracer(1);
                TraceResult result;
                tracer.trace(*accel, s.rays, c.query, result);  // its buffers are allocated outside the count
                count_instructions_of("trace " + std::to_string(i),
                                      [&] { tracer.trace(*accel, s.rays, c.query, result); });
            } catch (const std::exception&) {
                // Not counted: the timed run reports this benchmark's failure.
            }
        }
    }

    /// What `count_instructions` counted, by benchmark.
    void set_instructions(std::map<std::size_t, InstructionCounts> counts) { instructions_ = std::move(counts); }

    const std::vector<BenchCase>& cases() const { return cases_; }

    /// The benchmarks that failed, each with its reason, in run order.
    const std::vector<std::pair<std::string, std::string>>& failures() const { return failures_; }

private:
    using SceneKey = std::tuple<const SceneSpec*, std::size_t, double>;
    static SceneKey scene_key(const BenchCase& c) { return {c.scene, c.tris, c.simplify}; }

    /// What is measured once per benchmark, before its first repetition.
    struct Measured {
        bool done = false;
        double build_seconds = 0;
        TraversalCounts counts;
        bool counted = false;
        AccuracyMetrics accuracy;
        std::string error;
    };

    /// The first benchmark that does benchmark i's single-threaded work: the
    /// ones that differ only in their threads are counted once.
    std::size_t counted_as(std::size_t i) const {
        const auto work = [](const BenchCase& c) { return std::tie(c.scene, c.tris, c.simplify, c.accel, c.query); };
        for (std::size_t j = 0; j < i; ++j)
            if (work(cases_[j]) == work(cases_[i])) return j;
        return i;
    }

    PreparedScene& scene_for(const BenchCase& c) {
        if (scene_key_ != scene_key(c)) {
            built_.clear();  // the structures may point into the old scene's mesh
            scene_.reset();  // free the old scene before making the new one
            scene_ = std::make_unique<PreparedScene>(prepare(cache_, *c.scene, c.tris, c.simplify));
            scene_key_ = scene_key(c);
        }
        return *scene_;
    }

    /// Whether benchmark i's structure may be kept for its next repetition.
    /// Not an Embree one of fewer threads than the sweep's most: making an
    /// Embree device sets the TBB thread limit of the whole process to the
    /// device's threads until it is released (then to the most of those
    /// left), so kept, it would run every later benchmark of more threads,
    /// its builds and traces, on its few. It is built again, untimed, for
    /// each repetition.
    bool outlives_its_pass(std::size_t i) const {
        const BenchCase& c = cases_[i];
        return c.threads >= most_threads_ || parse_spec(c.accel).name() != "embree";
    }

    /// Benchmark i's structure: kept from an earlier repetition, or built
    /// again where it had to make room for others.
    const Accelerator& structure(std::size_t i) {
        const auto kept = std::find_if(built_.begin(), built_.end(), [i](const auto& b) { return b.first == i; });
        if (kept != built_.end()) {
            std::rotate(kept, kept + 1, built_.end());  // the most recently used last
            return *built_.back().second;
        }
        const BenchCase& c = cases_[i];
        return keep(i, make_accelerator(c.accel, scene_for(c).mesh, BuildOptions{c.threads}));
    }

    /// Keeps a structure beside the scene's others, first freeing the least
    /// recently used ones it does not fit beside.
    const Accelerator& keep(std::size_t i, std::unique_ptr<Accelerator> accel) {
        const auto bytes = [](const Accelerator& a) { return a.stats().structure_bytes + a.stats().geometry_bytes; };
        std::size_t total = bytes(*accel);
        for (const auto& b : built_) total += bytes(*b.second);
        while (!built_.empty() && total > structure_budget_) {
            total -= bytes(*built_.front().second);
            built_.erase(built_.begin());
        }
        return *built_.emplace_back(i, std::move(accel)).second;
    }

    void measure(std::size_t i) {
        const BenchCase& c = cases_[i];
        Measured& m = measured_[i];
        m.done = true;
        try {
            PreparedScene& s = scene_for(c);
            std::vector<double> builds;
            std::unique_ptr<Accelerator> accel;
            for (int r = 0; r < sweep_.build_repetitions; ++r) {
                accel.reset();
                accel = make_accelerator(c.accel, s.mesh, BuildOptions{c.threads});
                builds.push_back(accel->stats().build_seconds);
            }
            m.build_seconds = median(builds);
            // With the sweep's most threads (see outlives_its_pass).
            if (!sweep_.baseline.empty() && !s.baseline)
                s.baseline = make_accelerator(sweep_.baseline, s.mesh, BuildOptions{most_threads_});
            m.counted = accel->count(s.rays, c.query, m.counts);
            Tracer tracer(c.threads);
            const TraceResult r = tracer.trace(*accel, s.rays, c.query);
            m.accuracy = c.query == Query::any ? compare_any(s.reference_occluded, r.occluded)
                         : c.simplify == 1.0 ? compare_closest(s.reference_hits, r.hits)
                                             : compare_simplified(s.reference_hits, r.hits, s.rays, s.diagonal);
            keep(i, std::move(accel));
        } catch (const std::exception& e) {
            m.error = e.what();
            failures_.emplace_back(c.name(), e.what());
        }
    }

    void run(std::size_t slot, std::size_t i, benchmark::State& st) {
        if (slot_ != slot) progress(slot);
        slot_ = slot;
        if (!measured_[i].done) measure(i);
        const Measured& m = measured_[i];
        const Accelerator* accel = nullptr;
        if (m.error.empty()) {
            try {
                accel = &structure(i);
            } catch (const std::exception& e) {
                measured_[i].error = e.what();
                failures_.emplace_back(cases_[i].name(), e.what());
            }
        }
        if (!accel) {
            st.SkipWithError(m.error.c_str());
            for (auto _ : st) {
            }
            return;
        }
        const BenchCase& c = cases_[i];
        const PreparedScene& s = *scene_;
        const Accelerator* baseline = s.baseline && s.baseline->spec() != accel->spec() ? s.baseline.get() : nullptr;
        Tracer tracer(c.threads);
        TraceResult result, baseline_result;
        double wall = 0, cpu = 0, baseline_wall = 0;
        int traced_on = c.threads;
        // The baseline traces the same rays on the same threads between the
        // timed passes, before this benchmark on odd passes and after it on
        // even ones (ABBA), so that neither always finds the warmer cache.
        const auto trace_baseline = [&] {
            st.PauseTiming();
            tracer.trace(*baseline, s.rays, c.query, baseline_result);
            baseline_wall += baseline_result.seconds;
            st.ResumeTiming();
        };
        const CpuTimes machine_start = CpuTimes::now();
        std::size_t pass = 0;
        for (auto _ : st) {
            const bool baseline_first = pass++ % 2 == 1;
            if (baseline && baseline_first) trace_baseline();
            tracer.trace(*accel, s.rays, c.query, result);
            if (baseline && !baseline_first) trace_baseline();
            wall += result.seconds;
            cpu += result.cpu_seconds;
            traced_on = std::min(traced_on, result.threads);
            benchmark::DoNotOptimize(result.hits.data());
            benchmark::DoNotOptimize(result.occluded.data());
        }
        const double steal = CpuTimes::now().steal_fraction_since(machine_start);
        const BuildStats& b = accel->stats();
        const double tris = double(s.mesh.size());
        // From the wall time of the traces themselves: Google Benchmark's
        // rate counters divide by the main thread's CPU time, which is wrong
        // for multi-threaded traces and on a loaded machine.
        set_counter(st, counter::rays_per_second,
                    wall > 0 ? double(s.rays.size()) * double(st.iterations()) / wall : 0.0);
        set_counter(st, counter::trace_cpu_seconds, st.iterations() > 0 ? cpu / double(st.iterations()) : 0.0);
        if (baseline) set_counter(st, counter::baseline_ratio, wall > 0 ? baseline_wall / wall : 0.0);
        else if (s.baseline) set_counter(st, counter::baseline_ratio, 1.0);  // the baseline itself
        set_counter(st, counter::load_average, load_average());
        set_counter(st, counter::steal_fraction, steal);
        set_counter(st, counter::rays, double(s.rays.size()));
        set_counter(st, counter::triangles, tris);
        set_counter(st, counter::threads, c.threads);
        set_counter(st, counter::trace_threads, traced_on);
        set_counter(st, counter::build_seconds, m.build_seconds);
        set_counter(st, counter::memory_bytes, double(b.structure_bytes + b.geometry_bytes));
        set_counter(st, counter::structure_bytes, double(b.structure_bytes));
        set_counter(st, counter::geometry_bytes, double(b.geometry_bytes));
        set_counter(st, counter::bytes_per_triangle,
                    tris > 0 ? double(b.structure_bytes + b.geometry_bytes) / tris : 0.0);
        if (m.counted) {
            set_counter(st, counter::nodes_per_ray, m.counts.nodes_per_ray());
            set_counter(st, counter::tris_per_ray, m.counts.triangles_per_ray());
        }
        if (b.sah_cost >= 0) set_counter(st, counter::sah_cost, b.sah_cost);
        if (const auto it = instructions_.find(counted_as(i)); it != instructions_.end()) {
            set_counter(st, counter::trace_instructions_per_ray, double(it->second.trace) / double(s.rays.size()));
            set_counter(st, counter::build_instructions_per_triangle, tris > 0 ? double(it->second.build) / tris : 0.0);
        }
        const AccuracyMetrics& a = m.accuracy;
        set_counter(st, counter::misses, double(a.misses));
        set_counter(st, counter::false_hits, double(a.false_hits));
        set_counter(st, counter::wrong_prim, double(a.wrong_prim));
        set_counter(st, counter::max_rel_t_error, a.max_rel_t_error);
        set_counter(st, counter::p99_rel_t_error, a.p99_rel_t_error);
        set_counter(st, counter::simplify, c.simplify);
        if (c.simplify != 1.0 && c.query == Query::closest) {
            set_counter(st, counter::max_hit_distance, a.max_hit_distance);
            set_counter(st, counter::p99_hit_distance, a.p99_hit_distance);
        }
        st.SetLabel(accel->spec());
        if (!outlives_its_pass(i))
            std::erase_if(built_, [i](const auto& b) { return b.first == i; });
    }

    void progress(std::size_t slot) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        std::string eta = "?";
        if (slot > 0) eta = clock_text(elapsed / double(slot) * double(slots_.size() - slot));
        std::cerr << (isatty(STDERR_FILENO) ? "\r\033[K" : "") << "[" << slot + 1 << "/" << slots_.size() << " "
                  << clock_text(elapsed) << " elapsed, ~" << eta << " left] " << cases_[slots_[slot]].name()
                  << (isatty(STDERR_FILENO) ? "" : "\n") << std::flush;
    }

    const Sweep& sweep_;
    const int most_threads_;  ///< the sweep's largest `threads`
    std::vector<BenchCase> cases_;
    SceneCache& cache_;
    std::chrono::steady_clock::time_point start_;
    std::vector<Measured> measured_;
    std::vector<std::size_t> slots_;
    std::size_t slot_ = std::size_t(-1);
    std::unique_ptr<PreparedScene> scene_;
    SceneKey scene_key_{nullptr, 0, 0.0};
    /// The current scene's structures, the least recently used first. They
    /// may take a quarter of the memory free when the run starts: beyond
    /// that, a structure is built again for its next repetition.
    std::vector<std::pair<std::size_t, std::unique_ptr<Accelerator>>> built_;
    std::size_t structure_budget_ = available_memory().value_or(std::size_t(8) << 30) / 4;
    std::vector<std::pair<std::string, std::string>> failures_;
    std::map<std::size_t, InstructionCounts> instructions_;
};

/// The benchmarks' names, in their order.
std::vector<std::string> names_of(const std::vector<BenchCase>& cases) {
    std::vector<std::string> names;
    for (const BenchCase& c : cases) names.push_back(c.name());
    return names;
}

/// Google Benchmark's console table on stdout, and its JSON kept in memory
/// until the run is over, so that an interrupted run leaves no file behind.
/// Each benchmark's repetitions, measured apart, are gathered into one
/// benchmark (gathered_runs.h): on the console when its last has run, in the
/// JSON in the sweep's order.
class ConsoleAndJson final : public benchmark::BenchmarkReporter {
public:
    ConsoleAndJson(const std::vector<std::string>& names, int repetitions)
        : runs_(names.size()), repetitions_(std::size_t(repetitions)) {
        for (std::size_t i = 0; i < names.size(); ++i) index_[names[i]] = i;
        // Google Benchmark prints its context block (CPU, caches, load,
        // warnings about its own build) on the error stream: with the table
        // on stdout it is read with the numbers, and stderr keeps only
        // raybench's progress and errors.
        console_->SetErrorStream(&std::cout);
        json_.SetOutputStream(&json_text_);
        json_.SetErrorStream(&std::cerr);
    }
    bool ReportContext(const Context& context) override {
        json_.ReportContext(context);
        return console_->ReportContext(context);
    }
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs) {
            const std::size_t i = index_.at(run.benchmark_name());
            runs_[i].push_back(run);
            if (runs_[i].size() < repetitions_) continue;
            runs_[i] = gathered_runs(std::move(runs_[i]), std::int64_t(i));
            if (const std::vector<Run> rows = console_rows(runs_[i]); !rows.empty()) console_->ReportRuns(rows);
        }
    }
    void Finalize() override {
        for (const std::vector<Run>& runs : runs_)
            if (!runs.empty()) json_.ReportRuns(runs);
        console_->Finalize();
        json_.Finalize();
    }
    std::string json() const { return json_text_.str(); }

private:
    /// What the console shows of a benchmark: with repetitions their median
    /// and spread (cv), not each of them (the file has them all); a failure
    /// once; no counter a row cannot give (a cv of 0 / 0), and in the cv row
    /// only the counters that vary (not the build's, measured once).
    static std::vector<Run> console_rows(const std::vector<Run>& runs) {
        std::vector<Run> rows;
        for (const Run& run : runs) {
            const bool shown = run.error_occurred            ? run.repetition_index == 0
                               : run.run_type == Run::RT_Aggregate ? run.aggregate_name == "median" || run.aggregate_name == "cv"
                                                                   : run.repetitions == 1;
            if (!shown) continue;
            Run& row = rows.emplace_back(run);
            const bool spread = run.run_type == Run::RT_Aggregate && run.aggregate_name == "cv";
            std::erase_if(row.counters, [spread](const auto& counter) {
                // Google Benchmark's stddev, from the mean of the squares, leaves up to 1e-8 of a constant.
                return !std::isfinite(counter.second.value) || (spread && std::abs(counter.second.value) < 1e-6);
            });
        }
        return rows;
    }

    benchmark::BenchmarkReporter* console_ = benchmark::CreateDefaultDisplayReporter();  // a static of the library
    benchmark::JSONReporter json_;
    std::ostringstream json_text_;
    std::map<std::string, std::size_t> index_;  ///< benchmark name -> its place in the sweep
    std::vector<std::vector<Run>> runs_;         ///< by benchmark: its repetitions so far, then gathered
    std::size_t repetitions_;
};

nlohmann::ordered_json optional_json(const std::optional<bool>& v) {
    return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}

/// What the results' readers cannot look up themselves: each structure's
/// family and traits from the registry, and each scene's needs.
nlohmann::ordered_json raybench_block(const Sweep& sweep, const std::vector<BenchCase>& cases) {
    nlohmann::ordered_json block, families = nlohmann::ordered_json::array(), accels, scenes;
    for (const AcceleratorInfo& info : accelerator_registry()) families.push_back(info.name);
    for (const BenchCase& c : cases) {
        if (accels.contains(c.accel)) continue;
        const Spec spec = parse_spec(c.accel);
        const AcceleratorTraits& traits = info_of(spec).traits;
        const std::optional<KernelKind> kernel = spec_kernel(spec);
        accels[c.accel] = {{"canonical", spec.canonical()},
                           {"family", spec.name()},
                           {"in_house", traits.in_house},
                           {"watertight", spec_watertight(spec)},
                           {"kernel", kernel ? nlohmann::ordered_json(std::string(kernel_name(*kernel)))
                                             : nlohmann::ordered_json(nullptr)},
                           {"robust", optional_json(spec_robust(spec))}};
    }
    for (const SceneSpec& scene : sweep.scenes) {
        nlohmann::ordered_json needs = nlohmann::ordered_json::object();
        if (scene.needs.query) needs["query"] = query_name(*scene.needs.query);
        if (scene.needs.max_error) needs["max_error"] = *scene.needs.max_error;
        if (scene.needs.rays) needs["rays"] = *scene.needs.rays;
        scenes[scene.name] = {{"needs", needs}};
        // A mesh file is named by its contents: one replaced under the same
        // path is another scene, and the reports must not compare the two.
        if (!scene.mesh.empty()) {
            std::ifstream in(scene.mesh, std::ios::binary);
            const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
            if (in) scenes[scene.name]["mesh_sha256"] = sha256_hex(bytes);  // else its benchmarks fail
            try {  // its size, which the benchmark names (.../0/...) cannot give
                scenes[scene.name]["mesh_triangles"] = read_mesh(scene.mesh).size();
            } catch (const std::exception&) {  // its benchmarks fail and say why
            }
        }
    }
    block["families"] = families;
    block["accelerators"] = accels;
    block["scenes"] = scenes;
    return block;
}

}  // namespace

int run_bench(const BenchOptions& o) {
    if (o.instructions) check_countable();
    Sweep sweep = load_sweep(o.config);
    if (o.threads) sweep.threads = {*o.threads};
    std::vector<BenchCase> cases = select_cases(sweep, o.filter, o.shard, o.only_needed);
    if (cases.empty()) throw std::invalid_argument(o.config + ": no benchmark matches the filter and shard");

    SceneCache cache(o.cache_dir.empty() ? SceneCache::default_dir() : std::filesystem::path(o.cache_dir));
    RunIdentity context = run_context();
    context.insert(context.end(), {{"sweep_file", o.config},
                                   {"sweep_sha256", sweep.sha256},
                                   {"shard", std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count)},
                                   {"raybench_reference", reference_spec},
                                   {"raybench_baseline", sweep.baseline}});
    for (const auto& [key, value] : context) benchmark::AddCustomContext(key, value);

    // The whole selection, in its order: a resumed run writes all of it.
    const nlohmann::ordered_json block = raybench_block(sweep, cases);
    const std::vector<std::string> names = names_of(cases);
    MeasuredEntries earlier;
    if (o.resume && std::filesystem::exists(o.out)) {
        if (o.instructions) context.emplace_back("raybench_instructions", "");  // compared as present or absent
        earlier = read_earlier_run(o.out, o.instructions && under_valgrind() ? nullptr : &context, names);
        std::erase_if(cases, [&](const BenchCase& c) { return earlier.count(c.name()) > 0; });
        std::cerr << o.out << ": " << earlier.size() << " of " << names.size() << " benchmarks measured already, "
                  << cases.size() << " to run\n";
        if (cases.empty()) return 0;  // nothing to do: the file stays as it is
    }

    // The results are written only when the run is over: first make sure
    // they can be (the folder exists and takes a file), not after an hour.
    if (!o.out.empty()) AtomicFile probe(o.out);
    // Each repetition is registered as a benchmark of its own (register_all).
    std::vector<std::string> args = {"raybench", "--benchmark_repetitions=1",
                                     "--benchmark_min_time=" + std::to_string(sweep.min_time)};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    int argc = int(argv.size());
    benchmark::Initialize(&argc, argv.data());

    BenchRunner runner(sweep, std::move(cases), cache);
    if (o.instructions && under_valgrind()) {
        runner.count_instructions();  // the run_counted below, inside valgrind
        return 0;
    }
    runner.check_scenes();
    if (o.instructions) {
        // The same benchmarks (same sweep, filter, shard and cache; the
        // scenes made above are read from the cache), counted under valgrind.
        std::cerr << "counting instructions under callgrind\n";
        std::vector<std::string> args = {"bench", "--config", o.config, "--shard",
                                         std::to_string(o.shard.index) + "/" + std::to_string(o.shard.count),
                                         "--cache", cache.dir().string(), "--instructions"};
        if (!o.filter.empty()) args.insert(args.end(), {"--filter", o.filter});
        if (o.threads) args.insert(args.end(), {"--threads", std::to_string(*o.threads)});
        if (o.only_needed) args.push_back("--only-needed");
        if (o.resume) args.insert(args.end(), {"--out", o.out, "--resume"});  // the same benchmarks left to run
        CountedRun counted = run_counted(args);
        benchmark::AddCustomContext("raybench_instructions", counted.valgrind + " callgrind, Ir, one thread");
        runner.set_instructions(std::move(counted.counts));
    }
    const std::uint64_t seed = o.order_seed ? *o.order_seed : std::random_device{}();
    benchmark::AddCustomContext("raybench_order_seed", std::to_string(seed));
    runner.register_all(seed);
    ConsoleAndJson reporter(names_of(runner.cases()), sweep.repetitions);
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    std::cerr << (isatty(STDERR_FILENO) ? "\r\033[K" : "") << "done\n";
    if (!o.out.empty()) {
        // Failed benchmarks stay in the file as Google Benchmark reports them
        // (error_occurred, error_message): the others' results are kept.
        nlohmann::ordered_json results = nlohmann::ordered_json::parse(non_finite_to_null(reporter.json()));
        if (o.resume) put_back(results, earlier, names);
        results["raybench"] = block;
        AtomicFile file(o.out);
        file.stream() << results.dump(2) << "\n";
        file.commit();
    }
    for (const auto& [name, error] : runner.failures()) std::cerr << "raybench: error: " << name << ": " << error << "\n";
    if (runner.failures().empty()) return 0;
    std::cerr << "raybench: error: " << runner.failures().size() << " benchmark(s) failed"
              << (o.out.empty() ? "" : "; the others' results are in " + o.out) << "\n";
    return 1;
}

}  // namespace raybench
