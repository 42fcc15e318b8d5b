#pragma once
// The one interface every structure is driven through, in-house or external.
// Dispatch is virtual per batch of rays, never per ray, so a timing measures
// the structure and not the call.
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "accels/core/hit.h"
#include "accels/core/mesh.h"
#include "accels/core/ray.h"
#include "accels/core/stats.h"
#include "accels/spec.h"

namespace raybench {

enum class Query { closest, any };

/// `closest` or `any`, as on the command line and in benchmark names.
constexpr const char* query_name(Query q) { return q == Query::closest ? "closest" : "any"; }

class Accelerator {
public:
    virtual ~Accelerator() = default;

    /// Closest hit of each ray; `hits[i]` answers `rays[i]`. Thread-safe: the
    /// harness traces disjoint batches from several threads at once.
    virtual void intersect(std::span<const Ray> rays, std::span<Hit> hits) const = 0;
    /// Whether each ray hits anything in [tmin, tmax] (1) or not (0).
    virtual void occluded(std::span<const Ray> rays, std::span<std::uint8_t> occluded) const = 0;
    /// Runs the counting build of the traversal over `rays` and adds what it
    /// visited to `counts`. Structures that cannot count (Embree, CGAL) leave
    /// `counts` untouched and return false.
    virtual bool count(std::span<const Ray> rays, Query query, TraversalCounts& counts) const {
        (void)rays, (void)query, (void)counts;
        return false;
    }

    const BuildStats& stats() const { return stats_; }
    /// The canonical spec string this structure was made from.
    const std::string& spec() const { return spec_; }

protected:
    BuildStats stats_;
    std::string spec_;
    friend std::unique_ptr<Accelerator> make_accelerator(const std::string&, const Mesh&, const BuildOptions&);
};

/// Parses `spec`, builds the structure over `mesh`, and fills in its build
/// time and canonical spec. Throws SpecError on a bad spec.
std::unique_ptr<Accelerator> make_accelerator(const std::string& spec, const Mesh& mesh,
                                              const BuildOptions& options = {});

}  // namespace raybench
