#pragma once
// Procedural mesh generators: `raybench gen NAME --tris N --seed S --set k=v`.
#include <cstdint>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace raybench {

struct GeneratorError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// One `--set key=value` a generator accepts: a real number with a default
/// and an allowed range.
struct GeneratorParam {
    std::string key;
    double default_value;
    double min, max;
    std::string help;
};

/// What a generator is called with: the target triangle count, the seed and
/// every parameter (defaults filled in, ranges checked).
struct GeneratorRequest {
    std::size_t tris;
    std::uint64_t seed;
    std::map<std::string, double> params;
};

struct GeneratorInfo {
    std::string name;
    std::string help;
    bool closed;  ///< produces a closed, consistently oriented 2-manifold
    std::vector<GeneratorParam> params;
    std::function<Mesh(const GeneratorRequest&)> make;
};

const std::vector<GeneratorInfo>& generator_registry();

/// Checks the name, `tris` (> 0), the keys and values of `set` and runs the
/// generator; throws GeneratorError saying what is wrong. Deterministic: the
/// same arguments give the same mesh on every machine.
Mesh generate(const std::string& name, std::size_t tris, std::uint64_t seed,
              const std::map<std::string, std::string>& set);

}  // namespace raybench
