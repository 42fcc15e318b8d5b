#pragma once
// Accelerator spec strings (`bvh:split=sah-binned,leaf=4`): the schema each
// structure declares, and the parser that checks a spec against it.
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "accels/core/params.h"
#include "accels/kernels/kernel.h"

namespace raybench {

class Accelerator;
class Mesh;

struct SpecError : std::runtime_error {
    using std::runtime_error::runtime_error;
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
/// (make_accelerator builds in a TBB arena of that many threads, and Embree
/// sizes its device by it).
struct BuildOptions {
    int threads = 1;
};

using AcceleratorFactory =
    std::function<std::unique_ptr<Accelerator>(const Spec&, const Mesh&, const BuildOptions&)>;

/// What the harness, the stability catalogue and the results need to know of
/// a structure beyond its parameters, so that none of them matches names.
struct AcceleratorTraits {
    /// raybench's own: it breaks equal-t ties by the lower primitive index and
    /// has a counting build of its traversal.
    bool in_house = true;
    /// Exact predicates (CGAL): no leaks, whatever its parameters.
    bool exact_predicates = false;
    /// The parameter naming raybench's triangle kernel (`kernel`), if any.
    std::string kernel_key = {};
    /// How its traversal stands to rounding: no traversal (brute force, and
    /// CGAL whose predicates are exact), always robust, or switched by the
    /// 0/1 parameter `robust_key`.
    enum class Robustness { none, always, switchable } robustness = Robustness::none;
    std::string robust_key = {};
    /// The configurations `raybench stability` runs by default.
    std::function<std::vector<std::string>()> stability_configurations = {};
};

struct AcceleratorInfo {
    std::string name;  ///< also its family in results and reports
    std::string help;
    std::vector<ParamInfo> params;
    AcceleratorFactory make;
    AcceleratorTraits traits = {};
};

/// Every structure raybench knows, in the order `raybench list` prints them.
const std::vector<AcceleratorInfo>& accelerator_registry();

/// Throws SpecError: unknown structure (listing the known ones), unknown key
/// (listing the valid ones), a bad value (listing what is allowed).
Spec parse_spec(const std::string& text);

/// The registry entry of a parsed spec.
const AcceleratorInfo& info_of(const Spec& spec);

/// The raybench triangle kernel the spec picks; none for Embree and CGAL.
std::optional<KernelKind> spec_kernel(const Spec& spec);

/// Whether the traversal is robust (Ize 2013); none where there is no
/// traversal to be robust or not (brute force, CGAL).
std::optional<bool> spec_robust(const Spec& spec);

/// No leaks through shared edges and vertices by construction: a watertight
/// kernel (wt, wt64) or exact predicates.
bool spec_watertight(const Spec& spec);

/// The `kernel=` parameter shared by every in-house structure.
ParamInfo kernel_param();

/// The `inflight=` parameter of the structures that walk several rays of a
/// batch at once (core/in_flight.h), and its value.
ParamInfo in_flight_param();
int spec_in_flight(const Spec& spec);

}  // namespace raybench
