#pragma once
// A piece of a user's file echoed in an error message: shortened, with bytes
// outside printable ASCII escaped, so that a 200 MB line or the first bytes
// of a binary file still make a readable one-line message.
#include <cstddef>
#include <string>
#include <string_view>

namespace raybench {

/// `text` in single quotes: at most `limit` bytes of it (then "..." and its
/// full length), each byte outside printable ASCII as \xNN.
inline std::string excerpt(std::string_view text, std::size_t limit = 64) {
    static constexpr char hex[] = "0123456789abcdef";
    std::string out = "'";
    for (const unsigned char c : text.substr(0, limit)) {
        if (c >= 0x20 && c < 0x7f) {
            out += char(c);
        } else {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    out += text.size() > limit ? "...' (" + std::to_string(text.size()) + " bytes)" : "'";
    return out;
}

}  // namespace raybench
