// One translation unit instantiates every BVH variant, so the registry stays
// cheap to compile.
#include "accels/bvh/make_bvh.h"

#include "accels/bvh/bvh.h"
#include "accels/bvh/wide_bvh.h"
#include "accels/traced.h"

namespace raybench {

std::unique_ptr<Accelerator> make_bvh(const Spec& spec, const Mesh& mesh, const BuildOptions&) {
    return with_kernel(spec.kernel(), [&]<class Kernel>() -> std::unique_ptr<Accelerator> {
        const std::string& width = spec.get("width");
        if (width == "8") return std::make_unique<Traced<WideBvh<Kernel, 8>>>(mesh, spec);
        if (width == "4") return std::make_unique<Traced<WideBvh<Kernel, 4>>>(mesh, spec);
        return std::make_unique<Traced<Bvh<Kernel>>>(mesh, spec);  // width 2
    });
}

}  // namespace raybench
