#pragma once
// Reading and writing meshes through OpenMesh (.obj .ply .off .stl in,
// .ply .obj .off out). See DESIGN.md: polygons are fan-triangulated in file
// order, no face is ever dropped, and bad input names the file and element.
#include <stdexcept>
#include <string>

#include "accels/core/mesh.h"

namespace raybench {

/// Thrown for any unreadable or malformed mesh file; what() names the file
/// and, where there is one, the element ("mesh.obj: line 12: ...").
struct MeshFileError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

Mesh read_mesh(const std::string& path);

/// Writes atomically (temporary file, then rename); the format follows the
/// extension.
void write_mesh(const Mesh& mesh, const std::string& path);

/// The OpenMesh version the readers and writers were compiled against, e.g. "9.0.0".
std::string openmesh_version();

}  // namespace raybench
