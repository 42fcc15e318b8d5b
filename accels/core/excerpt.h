#pragma once
// A piece of a user's file echoed in an error message: shortened, with bytes
// outside printable ASCII escaped, so that a 200 MB line or the first bytes
// of a binary file still make a readable one-line message.
#include <cstddef>
#include <string>
#include <string_view>

namespace raybench {

/// At most `limit` bytes of `text`, each byte outside printable ASCII as
/// \xNN; `cut` is appended when some are left out.
inline std::string printable(std::string_view text, std::size_t limit, std::string_view cut) {
    static constexpr char hex[] = "0123456789abcdef";
    std::string out;
    for (const unsigned char c : text.substr(0, limit)) {
        if (c >= 0x20 && c < 0x7f) {
            out += char(c);
        } else {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    if (text.size() > limit) out += cut;
    return out;
}

/// `text` in single quotes: at most `limit` bytes of it (then "..." and its
/// full length), each byte outside printable ASCII as \xNN.
inline std::string excerpt(std::string_view text, std::size_t limit = 64) {
    std::string out = "'";
    out += printable(text, limit, "...");
    out += "'";
    if (text.size() > limit) out += " (" + std::to_string(text.size()) + " bytes)";
    return out;
}

/// A whole message as one line of at most `limit` bytes: what every error
/// printed passes through, however it was built.
inline std::string one_line(std::string_view message, std::size_t limit = 1024) {
    return printable(message, limit, "...");
}

}  // namespace raybench
