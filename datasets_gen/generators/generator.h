#pragma once
// Procedural mesh generators: `raybench gen NAME --tris N --seed S --set k=v`.
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "accels/core/mesh.h"
#include "accels/core/params.h"

namespace raybench {

struct GeneratorError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The largest --tris: soup has 3 vertices per triangle and indices are
/// 32-bit; it also keeps a typo from exhausting memory.
inline constexpr std::size_t max_tris = 100'000'000;

/// What a generator is called with: the target triangle count, the seed,
/// every parameter (defaults filled in, ranges checked) and the most
/// triangles it may make, which a shape that only comes in certain sizes
/// must not round past.
struct GeneratorRequest {
    std::size_t tris;
    std::uint64_t seed;
    std::map<std::string, double> params;
    std::size_t most = max_tris;
};

struct GeneratorInfo {
    std::string name;
    std::string help;
    bool closed;  ///< produces a closed, consistently oriented 2-manifold
    std::vector<ParamInfo> params;  ///< every one a real number in a range
    std::function<Mesh(const GeneratorRequest&)> make;
};

const std::vector<GeneratorInfo>& generator_registry();

/// The generator called `name`; throws GeneratorError naming the known ones.
const GeneratorInfo& generator_info(const std::string& name);

/// Checks the name, `tris` (> 0), the keys and values of `set` and runs the
/// generator; throws GeneratorError saying what is wrong. Deterministic: the
/// same arguments give the same mesh on every machine.
Mesh generate(const std::string& name, std::size_t tris, std::uint64_t seed,
              const std::map<std::string, std::string>& set);

}  // namespace raybench
