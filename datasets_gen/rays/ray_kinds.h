#pragma once
// Ray generators: `raybench rays KIND --mesh M --count N --seed S --set k=v`.
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "accels/core/mesh.h"
#include "accels/core/params.h"
#include "accels/core/ray.h"

namespace raybench {

struct RayKindError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Every parameter of a kind, its default filled in where it was not given.
using RayKindParams = std::map<std::string, std::string>;

struct RayKindInfo {
    std::string name;
    std::string help;
    std::function<std::vector<Ray>(const Mesh&, std::size_t count, std::uint64_t seed, const RayKindParams&)> make;
    std::vector<ParamInfo> params = {};  ///< every one a word from a fixed list
};

/// The largest --count: 3.2 GB of rays, and as much again of hits; it keeps
/// a typo from exhausting memory.
inline constexpr std::size_t max_rays = 100'000'000;

const std::vector<RayKindInfo>& ray_kind_registry();

/// The ray kind called `name`; throws RayKindError naming the known ones.
const RayKindInfo& ray_kind_info(const std::string& name);

/// Throws RayKindError for an unknown kind (listing the known ones), a zero
/// count or one above max_rays, a mesh the kind cannot serve (an empty mesh), an unknown key in
/// `params` (listing the valid ones) or a value the key does not allow.
/// Deterministic: the same arguments give the same rays on every machine.
std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed,
                               const std::map<std::string, std::string>& params);

/// The same with every parameter at its default.
std::vector<Ray> generate_rays(const std::string& kind, const Mesh& mesh, std::size_t count, std::uint64_t seed);

}  // namespace raybench
