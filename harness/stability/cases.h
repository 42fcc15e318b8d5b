#pragma once
// The numerical-stability catalogue (DESIGN.md, "Numerical stability at the
// extremes"): each case is a mesh, a set of rays and the property those rays
// check. A case is judged either by a closed-form answer known from its
// construction (every ray from inside a closed mesh hits; no ray hits a
// zero-area triangle) or, where no such answer exists, by the double-precision
// reference on the same float inputs.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accels/core/mesh.h"
#include "accels/core/ray.h"

namespace raybench {

/// How many triangles and rays a case uses: `small` for the test suite (the
/// whole catalogue in seconds), `full` for `raybench stability`.
enum class CaseSize { small, full };

CaseSize parse_case_size(const std::string& text);

struct StabilityCase {
    Mesh mesh;
    std::vector<Ray> rays;
    /// Per ray, whether it must hit, when the construction decides it; empty
    /// when the reference decides.
    std::vector<std::uint8_t> must_hit = {};
    /// Case 10: per ray, the triangle it was spawned from; empty otherwise.
    std::vector<std::int32_t> source = {};
    /// A hit on the source triangle closer than this is a self-hit.
    float self_hit_epsilon = 0;
};

struct CaseInfo {
    std::string id;           ///< "1", "3b", ...: the item of the catalogue it belongs to
    std::string name;         ///< short, for the table
    std::string description;  ///< what the mesh and the rays are
    std::string property;     ///< what a correct configuration does on them
    std::function<StabilityCase(CaseSize)> make;
};

/// Every case, in catalogue order. Deterministic: the same size gives the
/// same meshes and rays on every machine.
const std::vector<CaseInfo>& stability_cases();

}  // namespace raybench
