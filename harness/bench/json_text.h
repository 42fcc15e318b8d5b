#pragma once
// Google Benchmark writes the coefficient of variation of an all-zero counter
// (0 / 0) as a bare `NaN`, which is not JSON: strict readers (nlohmann, jq,
// browsers) reject the whole file. raybench's result files carry `null`
// there instead.
#include <string>
#include <string_view>

namespace raybench {

/// Replaces the bare tokens NaN, -NaN, nan, -nan, inf, -inf, Infinity and
/// -Infinity outside strings by null.
inline std::string non_finite_to_null(std::string_view json) {
    std::string out;
    out.reserve(json.size());
    bool in_string = false;
    for (std::size_t i = 0; i < json.size(); ++i) {
        const char c = json[i];
        if (in_string) {
            out += c;
            if (c == '\\' && i + 1 < json.size()) out += json[++i];
            else if (c == '"') in_string = false;
            continue;
        }
        if (c == '"') {
            in_string = true;
            out += c;
            continue;
        }
        bool replaced = false;
        for (std::string_view token : {"-Infinity", "Infinity", "-NaN", "NaN", "-nan", "nan", "-inf", "inf"})
            if (json.substr(i, token.size()) == token) {
                out += "null";
                i += token.size() - 1;
                replaced = true;
                break;
            }
        if (!replaced) out += c;
    }
    return out;
}

}  // namespace raybench
