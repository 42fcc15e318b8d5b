#pragma once
// The `bvh:` entry of the accelerator registry.
#include <memory>

#include "accels/accelerator.h"

namespace raybench {

/// Builds the BVH a checked `bvh:` spec names (its kernel and width).
std::unique_ptr<Accelerator> make_bvh(const Spec& spec, const Mesh& mesh, const BuildOptions& options);

}  // namespace raybench
