// `raybench trace --mesh MESH --rays RAYS --accel SPEC [--query closest|any]
//                 --out HITS [--stats FILE.json] [--threads T]`
#include <nlohmann/json.hpp>

#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>

#include "datasets_gen/atomic_file.h"
#include "datasets_gen/mesh_io.h"
#include "datasets_gen/rays/ray_io.h"
#include "harness/bench/counters.h"
#include "harness/cli/commands.h"
#include "harness/trace.h"

namespace raybench::cli {
namespace {

struct TraceOptions {
    std::string mesh, rays, accel, query = "closest", out, stats;
    int threads = 1;
};

void write_stats(const Accelerator& accel, const TraceResult& r, std::size_t rays, int threads, std::ostream& out) {
    const BuildStats& s = accel.stats();
    nlohmann::ordered_json j;
    // The figures a bench counter also has go by its name (bench/counters.h).
    const auto key = [](const CounterInfo& c) { return std::string(c.name); };
    j["spec"] = accel.spec();
    j["query"] = query_name(r.query);
    j[key(counter::threads)] = threads;
    j[key(counter::rays)] = rays;
    j[key(counter::build_seconds)] = s.build_seconds;
    j["trace_seconds"] = r.seconds;
    j[key(counter::rays_per_second)] = r.seconds > 0 ? double(rays) / r.seconds : 0.0;
    j[key(counter::memory_bytes)] = s.structure_bytes + s.geometry_bytes;
    j[key(counter::structure_bytes)] = s.structure_bytes;
    j[key(counter::geometry_bytes)] = s.geometry_bytes;
    if (s.shape_known) {
        j["nodes"] = s.nodes;
        j["leaves"] = s.leaves;
        j["max_depth"] = s.max_depth;
        j["triangle_references"] = s.triangle_references;
    }
    j["degenerate_triangles"] = s.degenerate_triangles;
    if (s.sah_cost >= 0) j[key(counter::sah_cost)] = s.sah_cost;
    out << std::setw(2) << j << "\n";
}

void run(const TraceOptions& o) {
    const Query query = parse_query(o.query);
    // Both outputs are opened (as temporary files) before the trace, so a
    // bad path fails at once; both are written and synced before either
    // replaces its target, so a failure leaves neither.
    AtomicFile hits(o.out);
    std::optional<AtomicFile> stats;
    if (!o.stats.empty()) stats.emplace(o.stats);
    const Mesh mesh = read_mesh(o.mesh);
    const std::vector<Ray> rays = read_rays(o.rays);
    const auto accel = make_accelerator(o.accel, mesh, BuildOptions{o.threads});
    const TraceResult result = Tracer(o.threads).trace(*accel, rays, query);
    write_hits(result, hits.stream());
    hits.sync();
    if (stats) {
        write_stats(*accel, result, rays.size(), o.threads, stats->stream());
        stats->commit();
    }
    hits.commit();
    std::cerr << accel->spec() << ": " << rays.size() << " rays in " << result.seconds << " s ("
              << (result.seconds > 0 ? double(rays.size()) / result.seconds / 1e6 : 0.0) << " Mrays/s), build "
              << accel->stats().build_seconds << " s\n";
}

}  // namespace

void add_trace(CLI::App& app) {
    auto o = std::make_shared<TraceOptions>();
    CLI::App* cmd = app.add_subcommand("trace", "Trace a ray file through one accelerator and write the hits");
    cmd->add_option("--mesh", o->mesh, "mesh file (.obj .ply .off .stl)")->required();
    cmd->add_option("--rays", o->rays, "ray file (.csv)")->required();
    cmd->add_option("--accel", o->accel, "accelerator spec (see `raybench list`)")->required();
    cmd->add_option("--query", o->query, "closest or any")->capture_default_str()->check(
        CLI::IsMember({"closest", "any"}));
    cmd->add_option("--out", o->out, "output hits (.csv)")->required();
    cmd->add_option("--stats", o->stats, "also write build and trace figures as JSON");
    cmd->add_option("--threads", o->threads, "tracing and build threads")->capture_default_str()->check(
        CLI::Range(1, 1024));
    cmd->callback([o] { run(*o); });
}

}  // namespace raybench::cli
