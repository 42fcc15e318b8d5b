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

#include "accelerator.h"

namespace raybench {

struct SweepError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// One `[[scene]]`: a generated mesh at several sizes, or a mesh file.
struct SceneSpec {
    std::string name;
    std::string generator;             ///< empty when `mesh` is set
    std::string mesh;                  ///< a mesh file, relative to the sweep file's folder
    std::vector<std::size_t> tris;     ///< one entry (0) for a mesh file
    std::map<std::string, std::string> set;
    std::string rays = "random";
    std::size_t ray_count = 100000;
    std::uint64_t seed = 1;
};

struct Sweep {
    std::string path;
    std::string sha256;  ///< of the file's bytes, for the results' context
    std::vector<std::string> accels;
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
    std::string accel;  ///< as written in the sweep
    Query query;
    int threads;

    /// `scene/tris/rays/spec/query/threads`, stable across runs.
    std::string name() const;
};

Sweep load_sweep(const std::string& path);

/// Every combination, in file order: scenes, sizes, accels, queries, threads.
std::vector<BenchCase> expand(const Sweep& sweep);

}  // namespace raybench
