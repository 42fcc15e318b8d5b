#pragma once
// Accuracy against the double-precision reference on the same rays
// (DESIGN.md, "Accuracy").
#include <cstdint>
#include <span>

#include "accels/core/hit.h"
#include "accels/core/ray.h"

namespace raybench {

/// The reference every run is checked against: the watertight kernel in
/// double over a SAH BVH (the BVH itself is tested against brute force).
inline constexpr const char* reference_spec = "bvh:split=sah-binned,kernel=wt64";

struct AccuracyMetrics {
    std::size_t rays = 0;
    std::size_t reference_hits = 0;
    std::size_t misses = 0;      ///< reference hit, candidate missed (a leak on a closed mesh)
    std::size_t false_hits = 0;  ///< reference missed, candidate hit
    std::size_t wrong_prim = 0;  ///< both hit, other triangle, t differs by more than the tolerance
    double max_rel_t_error = 0;  ///< over rays both hit, wrong primitives excluded
    double p99_rel_t_error = 0;
    /// Simplified meshes only: distance between the candidate's and the
    /// reference's hit points, relative to the scene's diagonal.
    double max_hit_distance = 0;
    double p99_hit_distance = 0;
};

/// `rel_t_tolerance` decides when a hit on another triangle is a tie (a
/// shared edge, a duplicate) rather than a wrong answer.
AccuracyMetrics compare_closest(std::span<const Hit> reference, std::span<const Hit> candidate,
                                double rel_t_tolerance = 1e-5);

/// A simplified mesh against the full mesh's reference on the same rays:
/// hit/miss disagreement (as misses and false hits) and hit-point distance.
/// Primitives are not compared: the triangles are not the same ones.
AccuracyMetrics compare_simplified(std::span<const Hit> reference, std::span<const Hit> candidate,
                                   std::span<const Ray> rays, double scene_diagonal);

/// Any-hit answers have no t or primitive: only misses and false hits.
AccuracyMetrics compare_any(std::span<const std::uint8_t> reference, std::span<const std::uint8_t> candidate);

}  // namespace raybench
