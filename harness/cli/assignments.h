#pragma once
// The `--set key=value ...` options of `raybench gen` and `raybench rays`.
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace raybench::cli {

/// Throws std::invalid_argument naming the item that has no '=', an empty
/// key, or a key given twice.
inline std::map<std::string, std::string> parse_assignments(const std::vector<std::string>& items) {
    std::map<std::string, std::string> out;
    for (const std::string& item : items) {
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--set '" + item + "': expected key=value");
        if (!out.emplace(item.substr(0, eq), item.substr(eq + 1)).second)
            throw std::invalid_argument("--set '" + item + "': key given twice");
    }
    return out;
}

}  // namespace raybench::cli
