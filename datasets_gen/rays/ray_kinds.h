#pragma once
// Ray generators: `raybench rays KIND --mesh M --count N --seed S`.
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/ray.h"

namespace raybench {

struct RayKindError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct RayKindInfo {
    std::string name;
    std::string help;
    std::function<std::vector<Ray>(const Mesh&, std::size_t count, std::uint64_t seed)> make;
};

const std::vector<RayKindInfo>& ray_kind_registry();

/// Throws RayKindError for an unknown kind (listing the known ones), a zero
/// count, or a mesh the kind cannot serve (an empty mesh).
std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed);

}  // namespace raybench
