#pragma once
// Sweep files (DESIGN.md, "Sweep files"): a TOML file whose every combination
// of lists is one benchmark. Parsing checks everything — keys, types, specs,
// generators and their parameters, ray kinds — before anything runs, and an
// error names the file, the line and the key.
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "accels/accelerator.h"

namespace raybench {

struct SweepError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// One `[[scene]]`: a generated mesh at several sizes, or a mesh file.
/// What a scene declares it requires (`needs = { query = "any",
/// max_error = 1e-4, rays = 1e8 }`): `bench --only-needed` measures only what
/// can meet it, and `advise` takes it as the scene's defaults.
struct SceneNeeds {
    std::optional<Query> query;
    std::optional<double> max_error;  ///< largest acceptable fraction of wrong answers
    std::optional<double> rays;       ///< rays traced per build

    bool empty() const { return !query && !max_error && !rays; }
    /// Whether a configuration can meet these needs before it is measured:
    /// the query matches, and an exact requirement (max_error = 0) admits
    /// only what guarantees watertightness — the in-house structures with
    /// the watertight kernels, and CGAL's exact predicates.
    bool admits(const std::string& accel, Query q) const;
};

struct SceneSpec {
    std::string name;
    std::string generator;             ///< empty when `mesh` is set
    std::string mesh;                  ///< a mesh file, relative to the sweep file's folder
    std::vector<std::size_t> tris;     ///< one entry (0) for a mesh file
    std::map<std::string, std::string> set;
    std::string rays = "random";
    std::map<std::string, std::string> ray_set;  ///< the ray kind's parameters
    std::size_t ray_count = 100000;
    std::uint64_t seed = 1;
    /// Simplification ratios (1 = the full mesh): each ratio < 1 traces the
    /// same rays through the decimated mesh, scored against the full one.
    std::vector<double> simplify = {1.0};
    SceneNeeds needs;
    /// Replaces the run's `accels` for this scene when not empty.
    std::vector<std::string> accels;
};

struct Sweep {
    std::string path;
    std::string sha256;  ///< of the file's bytes, for the results' context
    std::vector<std::string> accels;
    /// Traced interleaved with every benchmark on the same rays, so that its
    /// `baseline_ratio` cancels what slows both (a busy machine); empty: none.
    std::string baseline;
    std::vector<Query> queries = {Query::closest};
    std::vector<int> threads = {1};
    int repetitions = 5;
    int build_repetitions = 3;
    double min_time = 0.1;  ///< seconds per repetition (Google Benchmark's min_time)
    std::vector<SceneSpec> scenes;
};

/// One benchmark of the expanded sweep.
struct BenchCase {
    const SceneSpec* scene;
    std::size_t tris;
    double simplify;    ///< 1 = the full mesh
    std::string accel;  ///< as written in the sweep
    Query query;
    int threads;

    /// `scene/tris/rays/spec/query/threads`, stable across runs; a simplified
    /// mesh shows as `scene@ratio`.
    std::string name() const;
};

/// The keys a sweep file may use, per table: the one list load_sweep checks
/// every table against (an unknown key is an error), and what the test that
/// keeps DESIGN.md's sweep tables true compares them with.
struct SweepKeys {
    std::vector<std::string> file;   ///< top level: `run`, `scene`
    std::vector<std::string> run;    ///< `[run]`
    std::vector<std::string> scene;  ///< `[[scene]]`
    std::vector<std::string> needs;  ///< a scene's `needs = { ... }`
};
const SweepKeys& sweep_keys();

Sweep load_sweep(const std::string& path);

/// Every combination, in file order: scenes, sizes, simplification ratios,
/// accels, queries, threads.
std::vector<BenchCase> expand(const Sweep& sweep);

}  // namespace raybench
