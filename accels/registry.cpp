// The table of every structure raybench knows, and the one place a spec turns
// into a built accelerator.
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>

#include "accels/accelerator.h"
#include "accels/brute.h"
#include "accels/bvh/bvh_spec.h"
#include "accels/bvh/make_bvh.h"
#include "accels/grid/grid.h"
#include "accels/kdtree/kdtree.h"
#include "accels/spec.h"
#include "accels/traced.h"
#if RAYBENCH_WITH_CGAL
#include "accels/external/cgal_accel.h"
#endif
#if RAYBENCH_WITH_EMBREE
#include "accels/external/embree_accel.h"
#endif

namespace raybench {
namespace {

/// Builds `Structure<Kernel>(mesh, spec)` for the spec's kernel.
template <template <class> class Structure>
AcceleratorFactory kernel_templated() {
    return [](const Spec& spec, const Mesh& mesh, const BuildOptions&) {
        return with_kernel(spec.kernel(), [&]<class Kernel>() -> std::unique_ptr<Accelerator> {
            return std::make_unique<Traced<Structure<Kernel>>>(mesh, spec);
        });
    };
}

/// An in-house structure: each configuration of `bases` with the two float
/// kernels and double Möller–Trumbore (wt64 is the stability reference itself).
AcceleratorTraits in_house(AcceleratorTraits::Robustness robustness, std::vector<std::string> bases,
                           std::string robust_key = {}) {
    return {true, false, "kernel", robustness, std::move(robust_key), [bases = std::move(bases)] {
                std::vector<std::string> out;
                for (const std::string& base : bases)
                    for (const char* kernel : {"mt", "wt", "mt64"})
                        out.push_back(base + (base.find(':') == std::string::npos ? ":" : ",") + "kernel=" + kernel);
                return out;
            }};
}

using Robustness = AcceleratorTraits::Robustness;

}  // namespace

const std::vector<AcceleratorInfo>& accelerator_registry() {
    static const std::vector<AcceleratorInfo> registry = {
        {"brute", "every triangle against every ray (the baseline)", {kernel_param()}, kernel_templated<BruteForce>(),
         in_house(Robustness::none, {"brute"})},
        {"grid", "uniform grid, 3D-DDA traversal (Amanatides & Woo; compact cells of Lagae & Dutre)",
         grid_param_info(), kernel_templated<Grid>(), in_house(Robustness::always, {"grid:res=auto"})},
        {"kdtree", "kd-tree: spatial middle, object median (nth_element or median of medians) or SAH "
         "(Wald & Havran 2006, perfect splits; exact sweep or binned)", kdtree_params(), kernel_templated<KdTree>(),
         in_house(Robustness::always, {"kdtree:split=sah"})},
        {"bvh", "bounding volume hierarchy: median, binned SAH or sweep SAH build, binary or wide nodes",
         bvh_params(), make_bvh,
         in_house(Robustness::switchable, {"bvh:split=sah-binned,robust=1", "bvh:split=sah-binned,robust=0"},
                  "robust")},
#if RAYBENCH_WITH_EMBREE
        {"embree", "Intel Embree " + embree_version() + " (its BVH and traversal; Embree ignores quality=high in robust mode)",
         embree_params(), make_embree,
         {false, false, "", Robustness::switchable, "robust", embree_stability_configurations}},
#endif
#if RAYBENCH_WITH_CGAL
        {"cgal", "CGAL " + cgal_version() + " AABB_tree (first_intersection, do_intersect); kernel= is CGAL's geometric kernel",
         {cgal_kernel_param()}, make_cgal_accelerator,
         {false, true, "", Robustness::none, "", [] { return std::vector<std::string>{"cgal"}; }}},
#endif
    };
    return registry;
}

std::unique_ptr<Accelerator> make_accelerator(const std::string& text, const Mesh& mesh,
                                              const BuildOptions& options) {
    const Spec spec = parse_spec(text);
    for (const AcceleratorInfo& info : accelerator_registry()) {
        if (info.name != spec.name()) continue;
        // The build runs in an arena of the run's threads: the in-house
        // builders' TBB tasks use that many and no more (one: the calling
        // thread alone). Embree builds in its device's own arena, as large.
        tbb::task_arena arena(std::max(options.threads, 1));
        const auto start = std::chrono::steady_clock::now();
        std::unique_ptr<Accelerator> accel;
        arena.execute([&] { accel = info.make(spec, mesh, options); });
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        // A structure that times its own build (Embree: without the geometry
        // upload) keeps its figure; otherwise the whole construction counts.
        if (accel->stats_.build_seconds == 0) accel->stats_.build_seconds = seconds;
        accel->spec_ = spec.canonical();
        return accel;
    }
    throw SpecError("unknown accelerator '" + spec.name() + "'");  // unreachable: parse_spec checked it
}

}  // namespace raybench
