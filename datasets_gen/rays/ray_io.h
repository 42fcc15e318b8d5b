#pragma once
// The RAYS file of DESIGN.md: CSV with the header ox,oy,oz,dx,dy,dz and
// optionally tmin,tmax (defaults 0 and +inf).
#include <stdexcept>
#include <string>
#include <vector>

#include "accels/core/ray.h"

namespace raybench {

struct RayFileError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Throws RayFileError naming the file, line and column of the first problem.
std::vector<Ray> read_rays(const std::string& path);

/// Writes atomically, with tmin,tmax columns, values printed so that they read
/// back to the same floats.
void write_rays(const std::vector<Ray>& rays, const std::string& path);

}  // namespace raybench
