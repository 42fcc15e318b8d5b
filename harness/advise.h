#pragma once
// `raybench advise`: from measured results only, the cheapest configuration
// for a scene that is accurate enough (DESIGN.md, question 3).
#include <optional>
#include <string>
#include <vector>

#include "accelerator.h"

namespace raybench {

struct AdviceRequest {
    std::string results;  ///< a `raybench bench` result file
    std::string scene;
    std::optional<std::size_t> tris;  ///< required when the scene was measured at several sizes
    // Unset: the scene's declared `needs` (in the results' context), else
    // 1e6 rays, closest hits, no error allowed.
    std::optional<double> rays;       ///< how many rays the user will trace with one build
    std::optional<Query> query;
    /// Largest acceptable fraction of wrong answers; for a simplified mesh it
    /// also bounds the 99th-percentile hit-point distance to the full mesh's
    /// hit, relative to the scene's diagonal.
    std::optional<double> max_error;
    int threads = 1;
};

/// One measured configuration and what it would cost the user.
struct Candidate {
    std::string name;  ///< the benchmark's name
    std::string spec;  ///< canonical spec (the benchmark's label)
    double simplify = 1;  ///< the fraction of the scene's triangles kept (`raybench simplify`); 1: the full mesh
    double build_seconds = 0;
    double rays_per_second = 0;  ///< median over repetitions
    /// (misses + false hits + wrong primitive) / rays against the full mesh's
    /// reference; for a simplified mesh, the larger of that and its p99
    /// hit-point distance relative to the diagonal.
    double error = 0;
    double cost_seconds = 0;     ///< build + rays / rays_per_second
    std::string verdict;         ///< why it lost, or "chosen" / "runner-up"
};

struct Advice {
    AdviceRequest request;                 ///< with every default filled in
    std::vector<Candidate> ranked;         ///< chosen first, then runner-up, then the rest by cost
    std::vector<std::string> unmeasured;   ///< structure families with no result for this scene
};

/// Throws std::runtime_error when the file is unusable, the scene, size,
/// query or thread count has no results, or nothing meets max_error.
Advice advise(const AdviceRequest& request);

}  // namespace raybench
