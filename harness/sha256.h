#pragma once
// SHA-256 of a file's bytes, for the results to name exactly what was read
// (the sweep file, a scene's mesh file).
#include <string>
#include <string_view>

namespace raybench {

/// The digest in lowercase hex.
std::string sha256_hex(std::string_view bytes);

}  // namespace raybench
