#pragma once
// A text file (an OBJ mesh, a rays CSV) read whole, in pieces, so that a
// file of one huge line is refused after a few megabytes instead of being
// read whole first: a one-line 200 MB file costs milliseconds, not seconds
// and its size in memory.
#include <cstddef>
#include <istream>
#include <memory>
#include <string>
#include <string_view>

#include "accels/core/excerpt.h"

namespace raybench {

/// Longer than any line a mesh or a ray file needs (an OBJ face of half a
/// million corners).
inline constexpr std::size_t longest_text_line = std::size_t(4) << 20;

/// The whole of `in`. A line longer than `longest_text_line` is refused, as
/// soon as that much of it is read, by `fail("line N: ...")`, which throws;
/// so is a read error. `kind` says what the file is not, in the message.
template <class Fail>
std::string read_text(std::istream& in, std::string_view kind, Fail fail) {
    constexpr std::size_t piece = std::size_t(64) << 10;
    const auto buffer = std::make_unique_for_overwrite<char[]>(piece);
    std::string text;
    std::size_t line = 1, line_start = 0;
    while (in) {
        const std::size_t old_size = text.size();
        in.read(buffer.get(), std::streamsize(piece));
        text.append(buffer.get(), std::size_t(in.gcount()));
        for (std::size_t nl = text.find('\n', old_size); nl != std::string::npos; nl = text.find('\n', nl + 1)) {
            ++line;
            line_start = nl + 1;
        }
        if (text.size() - line_start > longest_text_line)
            fail("line " + std::to_string(line) + ": longer than " + std::to_string(longest_text_line) + " bytes ('" +
                 printable(std::string_view(text).substr(line_start), 32, "...") + "'): not " + std::string(kind));
    }
    if (in.bad()) fail(std::string("read error"));
    return text;
}

}  // namespace raybench
