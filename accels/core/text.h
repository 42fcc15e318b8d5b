#pragma once
// Joining names for messages ("expected one of a, b, c").
#include <string>
#include <vector>

namespace raybench {

inline std::string join(const std::vector<std::string>& items, const std::string& separator = ", ") {
    std::string out;
    for (const std::string& s : items) out += (out.empty() ? "" : separator) + s;
    return out;
}

}  // namespace raybench
