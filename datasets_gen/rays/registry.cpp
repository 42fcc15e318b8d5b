// The ray-kind registry and the checks every kind shares.
#include "datasets_gen/rays/kinds.h"

#include "accels/core/memory_budget.h"

namespace raybench {

const std::vector<RayKindInfo>& ray_kind_registry() {
    static const std::vector<RayKindInfo> registry = {random_rays(),  camera_rays(),  inside_rays(), diffuse_rays(),
                                                      shadow_rays(),  edges_rays(),   grazing_rays(), axis_rays()};
    return registry;
}

const RayKindInfo& ray_kind_info(const std::string& name) {
    return find_named<RayKindError>(ray_kind_registry(), "ray kind", name);
}

std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed,
                               const std::map<std::string, std::string>& params) {
    const RayKindInfo& info = ray_kind_info(kind);
    const ParamValues resolved =
        resolve_params<RayKindError>("ray kind '" + kind + "'", info.params, ParamValues(params.begin(), params.end()));
    if (count == 0) throw RayKindError("ray kind '" + kind + "': --count must be at least 1");
    if (count > max_rays)
        throw RayKindError("ray kind '" + kind + "': --count " + std::to_string(count) + " is more than " +
                           std::to_string(max_rays));
    if (auto shortfall = memory_shortfall(count * sizeof(Ray)))
        throw RayKindError("ray kind '" + kind + "': --count " + std::to_string(count) + " " + *shortfall);
    if (mesh.empty()) throw RayKindError("ray kind '" + kind + "': the mesh has no triangles");
    return info.make(mesh, count, seed, RayKindParams(resolved.begin(), resolved.end()));
}

std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed) {
    return generate_rays(kind, mesh, count, seed, {});
}

}  // namespace raybench
