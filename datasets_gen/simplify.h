#pragma once
// Mesh simplification through OpenMesh's decimater (Garland-Heckbert quadric
// error collapses), for the speed-against-accuracy trade of a coarser mesh.
#include <stdexcept>

#include "accels/core/mesh.h"

namespace raybench {

struct SimplifyError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The mesh decimated to about `ratio` x its triangles (within 5%), ratio in
/// (0, 1]; ratio 1 returns it unchanged. A closed mesh stays closed. Throws
/// SimplifyError for a bad ratio, a face the half-edge mesh refuses (named by
/// its index) or a target the decimater cannot reach.
Mesh simplify(const Mesh& mesh, double ratio);

}  // namespace raybench
