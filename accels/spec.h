#pragma once
// Accelerator spec strings (`bvh:split=sah-binned,leaf=4`): the schema each
// structure declares, and the parser that checks a spec against it.
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/kernel.h"

namespace raybench {

class Accelerator;
class Mesh;

struct SpecError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// One `key=value` a structure accepts. A value is one of `words`, or (when
/// `number` is set) a number in [min, max].
struct ParamInfo {
    enum class Number { none, integer, real };
    std::string key;
    std::string default_value;
    std::string help;
    std::vector<std::string> words = {};
    Number number = Number::none;
    double min = 0, max = 0;
};

/// A spec checked against its schema, with every parameter filled in.
class Spec {
public:
    const std::string& name() const { return name_; }
    const std::string& get(const std::string& key) const;
    long get_int(const std::string& key) const;
    double get_real(const std::string& key) const;
    KernelKind kernel() const;
    /// `name:k1=v1,k2=v2` with every parameter, in schema order.
    std::string canonical() const;

private:
    friend Spec parse_spec(const std::string& text);
    std::string name_;
    std::vector<std::pair<std::string, std::string>> values_;
};

/// What a build may use besides the mesh and the spec: the run's thread count
/// (Embree sizes its device by it; the in-house builders are single-threaded).
struct BuildOptions {
    int threads = 1;
};

using AcceleratorFactory =
    std::function<std::unique_ptr<Accelerator>(const Spec&, const Mesh&, const BuildOptions&)>;

struct AcceleratorInfo {
    std::string name;
    std::string help;
    std::vector<ParamInfo> params;
    AcceleratorFactory make;
};

/// Every structure raybench knows, in the order `raybench list` prints them.
const std::vector<AcceleratorInfo>& accelerator_registry();

/// Throws SpecError: unknown structure (listing the known ones), unknown key
/// (listing the valid ones), a bad value (listing what is allowed).
Spec parse_spec(const std::string& text);

/// The values a parameter accepts, e.g. "mt, wt, mt64" or "auto, an integer
/// in [1, 4096]", joined by `separator`.
std::string describe_values(const ParamInfo& param, const std::string& separator = ", ");

/// The `kernel=` parameter shared by every in-house structure.
ParamInfo kernel_param();

}  // namespace raybench
