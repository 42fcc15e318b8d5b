// The ray-kind registry and the checks every kind shares.
#include <algorithm>

#include "rays/kinds.h"

#include "core/text.h"

namespace raybench {
namespace {

/// `given` checked against the kind's schema, with every default filled in.
RayKindParams resolve_params(const RayKindInfo& info, const std::map<std::string, std::string>& given) {
    std::vector<std::string> keys;
    for (const RayKindParam& p : info.params) keys.push_back(p.key);
    RayKindParams out;
    for (const auto& [key, value] : given) {
        const auto param =
            std::find_if(info.params.begin(), info.params.end(), [&](const auto& p) { return p.key == key; });
        if (param == info.params.end())
            throw RayKindError("ray kind '" + info.name + "': unknown parameter '" + key + "', expected " +
                               (keys.empty() ? "none" : "one of " + join(keys)));
        if (std::find(param->values.begin(), param->values.end(), value) == param->values.end())
            throw RayKindError("ray kind '" + info.name + "': unknown value '" + value + "' for '" + key +
                               "', expected one of " + join(param->values));
        out[key] = value;
    }
    for (const RayKindParam& p : info.params) out.emplace(p.key, p.default_value);
    return out;
}

}  // namespace

const std::vector<RayKindInfo>& ray_kind_registry() {
    static const std::vector<RayKindInfo> registry = {random_rays(),  camera_rays(),  inside_rays(), diffuse_rays(),
                                                      shadow_rays(),  edges_rays(),   grazing_rays(), axis_rays()};
    return registry;
}

std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed,
                               const std::map<std::string, std::string>& params) {
    const auto& registry = ray_kind_registry();
    const auto info = std::find_if(registry.begin(), registry.end(), [&](const auto& k) { return k.name == kind; });
    if (info == registry.end()) {
        std::vector<std::string> known;
        for (const RayKindInfo& k : registry) known.push_back(k.name);
        throw RayKindError("unknown ray kind '" + kind + "' (known: " + join(known) + ")");
    }
    const RayKindParams resolved = resolve_params(*info, params);
    if (count == 0) throw RayKindError("ray kind '" + kind + "': --count must be at least 1");
    if (mesh.empty()) throw RayKindError("ray kind '" + kind + "': the mesh has no triangles");
    return info->make(mesh, count, seed, resolved);
}

std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed) {
    return generate_rays(kind, mesh, count, seed, {});
}

}  // namespace raybench
