#pragma once
// The `bvh:` spec: its parameters and what they mean for the build.
#include <vector>

#include "accels/bvh/builder.h"
#include "accels/kernels/kernel.h"
#include "accels/spec.h"

namespace raybench {

inline std::vector<ParamInfo> bvh_params() {
    return {
        {"split", "sah-binned",
         "median = object median (nth_element), sah-binned = binned SAH (Wald 2007), sah-sweep = full-sweep SAH",
         {"median", "sah-binned", "sah-sweep"}},
        {"bins", "16", "bins per axis of the binned SAH", {}, ParamInfo::Number::integer, 2, 256},
        {"leaf", "4",
         "most triangles in a leaf: larger nodes are always split; the SAH builders stop earlier where "
         "splitting does not pay",
         {}, ParamInfo::Number::integer, 1, 255},
        kernel_param(),
        {"robust", "1", "box test: 1 = robust slabs (Ize 2013 tMax scaling), 0 = plain float slabs", {"0", "1"}},
        {"width", "2", "children per node: 2 = binary BVH, 4 or 8 = wide BVH collapsed from it (SIMD box tests)",
         {"2", "4", "8"}},
        in_flight_param(),
    };
}

inline BvhSplit bvh_split(const Spec& spec) {
    const std::string& s = spec.get("split");
    return s == "median" ? BvhSplit::median : s == "sah-sweep" ? BvhSplit::sah_sweep : BvhSplit::sah_binned;
}

inline BuildParams bvh_build_params(const Spec& spec) {
    return {std::uint32_t(spec.get_int("leaf")), std::uint32_t(spec.get_int("bins")), leaf_block(spec.kernel())};
}

inline bool bvh_robust(const Spec& spec) { return spec.get("robust") == "1"; }

}  // namespace raybench
