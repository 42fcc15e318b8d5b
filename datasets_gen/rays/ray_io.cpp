#include "datasets_gen/rays/ray_io.h"

#include <array>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "accels/core/excerpt.h"
#include "datasets_gen/atomic_file.h"
#include "datasets_gen/read_text.h"

namespace raybench {
namespace {

constexpr std::array<std::string_view, 8> columns = {"ox", "oy", "oz", "dx", "dy", "dz", "tmin", "tmax"};
constexpr std::size_t required_columns = 6;

std::string_view trim(std::string_view s) {
    constexpr std::string_view blanks = " \t\r";
    const std::size_t first = s.find_first_not_of(blanks);
    if (first == std::string_view::npos) return {};
    return s.substr(first, s.find_last_not_of(blanks) - first + 1);
}

/// Splits a line at its commas, each field trimmed; `fields` is reused so a
/// million rows cost no allocation each.
void split(std::string_view line, std::vector<std::string_view>& fields) {
    fields.clear();
    for (std::size_t start = 0;;) {
        const std::size_t comma = line.find(',', start);
        fields.push_back(trim(line.substr(start, comma - start)));
        if (comma == std::string_view::npos) return;
        start = comma + 1;
    }
}

/// The header's column count (6 or 8), or 0 when it is not one of the two.
std::size_t header_columns(const std::vector<std::string_view>& fields) {
    if (fields.size() != required_columns && fields.size() != columns.size()) return 0;
    for (std::size_t i = 0; i < fields.size(); ++i)
        if (fields[i] != columns[i]) return 0;
    return fields.size();
}

}  // namespace

std::vector<Ray> read_rays(const std::string& path) {
    auto fail = [&](const std::string& what) -> void { throw RayFileError(path + ": " + what); };
    std::ifstream in(path, std::ios::binary);
    if (!in) fail(std::filesystem::exists(path) ? "cannot open the file" : "no such file");
    const std::string text = read_text(in, "a rays CSV file", fail);

    std::vector<Ray> rays;
    std::vector<std::string_view> fields;
    std::size_t width = 0, line_number = 0;
    for (std::string_view rest = text; !rest.empty();) {
        const std::size_t end = rest.find('\n');
        const std::string_view line = trim(rest.substr(0, end));
        rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
        ++line_number;
        if (line.empty()) continue;  // a trailing newline, or a blank line
        split(line, fields);
        auto where = [&] { return "line " + std::to_string(line_number); };  // built only for a message
        if (width == 0) {
            width = header_columns(fields);
            if (width == 0)
                fail(where() + ": expected the header 'ox,oy,oz,dx,dy,dz' (optionally ',tmin,tmax'), found " + excerpt(line));
            continue;
        }
        if (fields.size() != width)
            fail(where() + ": " + std::to_string(fields.size()) + " fields, the header has " + std::to_string(width));
        std::array<float, columns.size()> v{0, 0, 0, 0, 0, 0, 0, INFINITY};
        for (std::size_t c = 0; c < width; ++c) {
            std::string_view f = fields[c];
            if (f.size() > 1 && f[0] == '+') f.remove_prefix(1);  // from_chars refuses a '+'
            const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v[c]);
            auto cell = [&] { return where() + ", column " + std::string(columns[c]) + ": " + excerpt(fields[c]); };
            if (ec == std::errc::result_out_of_range) fail(cell() + " is out of the range of a float");
            if (ec != std::errc() || ptr != f.data() + f.size() || f.empty()) fail(cell() + " is not a number");
        }
        rays.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6], v[7]});
    }
    if (width == 0) fail("empty file (expected the header 'ox,oy,oz,dx,dy,dz')");
    return rays;
}

void write_rays(const std::vector<Ray>& rays, const std::string& path) {
    AtomicFile out(path);
    std::ostream& os = out.stream();
    os << "ox,oy,oz,dx,dy,dz,tmin,tmax\n";
    // Shortest representation that reads back to the same float (inf, nan and
    // -0 included).
    std::array<char, 32> buffer;
    for (const Ray& r : rays) {
        const std::array<float, columns.size()> v{r.org.x, r.org.y, r.org.z, r.dir.x, r.dir.y, r.dir.z, r.tmin, r.tmax};
        for (std::size_t c = 0; c < v.size(); ++c) {
            const auto end = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v[c]).ptr;
            os.write(buffer.data(), end - buffer.data());
            os.put(c + 1 < v.size() ? ',' : '\n');
        }
    }
    out.commit();
}

}  // namespace raybench
