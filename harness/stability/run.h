#pragma once
// Running the catalogue: every case on every configuration, each answer
// measured against what the case demands and against the double-precision
// reference's set of tied primitives.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "harness/stability/cases.h"

namespace raybench {

/// Every in-house structure at its defaults (the BVH with robust and with
/// plain slabs) with each float and double kernel, then Embree plain and
/// robust on every instruction set this CPU has (native first), and CGAL.
std::vector<std::string> default_stability_configurations();

/// How far the hit point at `t` lies from the reference's, in float ulps of
/// the largest coordinate of the ray's origin and the reference hit point: a
/// float kernel computes with both, so it cannot place the point closer than
/// that. In ulps of t itself a ray starting on the triangle (reference t = 0,
/// whose ulp is a denormal 1e-45) read as 1e28 ulps for a hit one rounding
/// away.
double t_error_ulps(const Ray& ray, float t, float reference);

/// What one configuration did on one case.
struct CaseOutcome {
    std::string configuration;  ///< as given
    std::string spec;           ///< canonical
    std::size_t rays = 0;
    std::size_t hits = 0;
    std::size_t misses = 0;      ///< expected to hit (by construction or the reference), missed: leaks
    std::size_t false_hits = 0;  ///< expected to miss, hit
    std::size_t wrong_prim = 0;  ///< hit, but not a primitive of the reference's tie set
    std::size_t multi_hit_rays = 0;  ///< rays whose reference tie set has more than one primitive
    std::size_t self_hits = 0;       ///< case 10: the source triangle, closer than its epsilon
    /// Rays the same kernel hits by brute force and the structure misses, and
    /// rays where the two give any other different answer; absent where there
    /// is no same-kernel brute force (brute itself, Embree, CGAL).
    std::optional<std::size_t> traversal_misses = {}, traversal_mismatches = {};
    double max_t_error_ulps = 0;  ///< hit point's distance from the reference's (DESIGN.md)
    double trace_seconds = 0;
    std::size_t degenerate_triangles = 0;  ///< what the structure says it left out
    std::string error = {};                ///< the exception a build or trace threw, if any

    std::size_t errors() const { return misses + false_hits + wrong_prim; }
};

/// A case's own figures (not per configuration) and every configuration's outcome.
struct CaseReport {
    const CaseInfo* info;
    std::size_t triangles = 0, degenerate_triangles = 0, rays = 0;
    std::size_t multi_hit_rays = 0;
    std::size_t reference_misses = 0;  ///< the reference against the construction (should be 0)
    std::vector<CaseOutcome> outcomes = {};
};

struct StabilityReport {
    std::string size;
    std::vector<std::string> configurations;
    std::vector<CaseReport> cases;
};

/// Runs `cases` (every case when empty) at `size` on `configurations`.
/// Throws SpecError for a bad spec before anything runs; a configuration
/// that throws on a case has the message recorded in its outcome.
StabilityReport run_stability(const std::vector<std::string>& configurations, CaseSize size,
                              const std::vector<std::string>& case_ids = {});

}  // namespace raybench
