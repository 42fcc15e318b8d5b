#pragma once
#include <cstddef>
#include <cstdint>

namespace raybench {

/// What a structure reports about itself after its build. Fields that do not
/// apply to a structure stay at their defaults (`sah_cost` < 0 = undefined).
struct BuildStats {
    double build_seconds = 0;
    std::size_t structure_bytes = 0;           ///< the acceleration structure itself
    std::size_t geometry_bytes = 0;         ///< triangle data the structure keeps
    std::size_t nodes = 0;
    std::size_t leaves = 0;
    std::size_t max_depth = 0;
    std::size_t triangle_references = 0;    ///< > triangles when a structure duplicates
    std::size_t degenerate_triangles = 0;   ///< left out of the structure
    double sah_cost = -1;
    /// False where the engine does not expose its tree (Embree): nodes,
    /// leaves, max_depth and triangle_references are then unknown, not 0.
    bool shape_known = true;
};

/// Per-ray work, gathered by the counting build of a traversal.
struct TraversalCounts {
    std::uint64_t rays = 0;
    std::uint64_t nodes_visited = 0;
    std::uint64_t triangles_tested = 0;

    double nodes_per_ray() const { return rays ? double(nodes_visited) / double(rays) : 0.0; }
    double triangles_per_ray() const { return rays ? double(triangles_tested) / double(rays) : 0.0; }
};

/// The counter a traversal is templated on: the timed build uses `NoCounter`,
/// whose calls compile to nothing, so counting never slows the timed path.
struct NoCounter {
    void node() {}
    void triangle() {}
};
struct Counter {
    TraversalCounts* counts;
    void node() { ++counts->nodes_visited; }
    void triangle() { ++counts->triangles_tested; }
};

}  // namespace raybench
