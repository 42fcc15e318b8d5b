// The ray-kind registry and the checks every kind shares.
#include <algorithm>

#include "rays/kinds.h"

namespace raybench {

const std::vector<RayKindInfo>& ray_kind_registry() {
    static const std::vector<RayKindInfo> registry = {random_rays(), camera_rays(), inside_rays()};
    return registry;
}

std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed) {
    const auto& registry = ray_kind_registry();
    const auto info = std::find_if(registry.begin(), registry.end(), [&](const auto& k) { return k.name == kind; });
    if (info == registry.end()) {
        std::string known;
        for (const RayKindInfo& k : registry) known += (known.empty() ? "" : ", ") + k.name;
        throw RayKindError("unknown ray kind '" + kind + "' (known: " + known + ")");
    }
    if (count == 0) throw RayKindError("ray kind '" + kind + "': --count must be at least 1");
    if (mesh.empty()) throw RayKindError("ray kind '" + kind + "': the mesh has no triangles");
    return info->make(mesh, count, seed);
}

}  // namespace raybench
