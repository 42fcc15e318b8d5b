// Mesh files through OpenMesh, without OpenMesh's silences.
//
// OpenMesh's readers skip what they cannot parse and report it (if at all) on
// omerr: a bad coordinate in an OFF file shifts every number after it, the OBJ
// reader drops vertices it cannot parse but keeps the faces that refer to
// them, the OBJ and STL readers drop or shorten faces with a repeated corner,
// and a truncated binary STL reads as an empty mesh. So every file is first
// scanned for what it declares (element counts, and for the text formats every
// face and every number, with its line), OpenMesh then reads it into a plain
// indexed polygon list (our importer never refuses a face, unlike the
// half-edge mesh), and the two must agree. Faces with a repeated corner are
// kept as the file has them: they are zero-area triangles, and DESIGN.md keeps
// those at their index.
#include "datasets_gen/mesh_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/exporter/BaseExporter.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <sstream>
#include <string_view>
#include <vector>

#include "accels/core/excerpt.h"
#include "accels/core/ray.h"
#include "datasets_gen/atomic_file.h"
#include "datasets_gen/read_text.h"

namespace raybench {
namespace {

namespace om = OpenMesh;
namespace fs = std::filesystem;

/// A polygon as vertex indices into the file's vertex list, in file order.
/// Signed, so that a bad index from a binary file survives to be reported.
using Polygon = std::vector<std::int64_t>;

/// Embree silently ignores vertices beyond this magnitude; such a mesh would
/// compare Embree against a different scene, so the file is refused instead.
constexpr double max_coordinate = max_magnitude;

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

/// Why a coordinate is unusable, or nothing when it is fine.
std::optional<std::string> coordinate_problem(double x) {
    if (!std::isfinite(x)) return "non-finite coordinate";
    if (std::abs(x) > max_coordinate) {
        std::ostringstream s;
        s << "coordinate " << x << " exceeds " << max_coordinate << " in magnitude";
        return s.str();
    }
    return std::nullopt;
}

/// Why face `f` is unusable (too few corners, a corner naming no vertex), or
/// nothing when it is fine.
std::optional<std::string> face_problem(const Polygon& face, std::size_t f, std::size_t vertex_count) {
    if (face.size() < 3)
        return "face " + std::to_string(f) + " has " + std::to_string(face.size()) + " corners (3 or more needed)";
    for (std::int64_t i : face)
        if (i < 0 || std::uint64_t(i) >= vertex_count)
            return "face " + std::to_string(f) + " refers to vertex " + std::to_string(i) + " of " +
                   std::to_string(vertex_count) + " (counting from 0)";
    return std::nullopt;
}

bool has_repeated_corner(const Polygon& p) {
    for (std::size_t i = 0; i < p.size(); ++i)
        for (std::size_t j = i + 1; j < p.size(); ++j)
            if (p[i] == p[j]) return true;
    return false;
}

// ---------------------------------------------------------------------------
// The importer: every add_vertex / add_face call, recorded as it comes.

class PolygonImporter final : public om::IO::BaseImporter {
public:
    std::vector<om::Vec3d> vertices;
    std::vector<Polygon> faces;

    om::VertexHandle add_vertex(const om::Vec3f& p) override { return add_vertex(om::Vec3d(p)); }
    om::VertexHandle add_vertex(const om::Vec3d& p) override {
        vertices.push_back(p);
        return om::VertexHandle(int(vertices.size()) - 1);
    }
    // The PLY reader adds vertices first and sets their points afterwards.
    om::VertexHandle add_vertex() override { return add_vertex(om::Vec3d(0, 0, 0)); }
    void set_point(om::VertexHandle v, const om::Vec3f& p) override { vertices.at(std::size_t(v.idx())) = om::Vec3d(p); }

    om::FaceHandle add_face(const VHandles& corners) override {
        Polygon& face = faces.emplace_back();
        for (om::VertexHandle v : corners) face.push_back(v.idx());
        return om::FaceHandle(int(faces.size()) - 1);
    }

    std::size_t n_vertices() const override { return vertices.size(); }
    std::size_t n_faces() const override { return faces.size(); }
    std::size_t n_edges() const override { return 0; }

    // Half-edge connectivity and attributes: an indexed triangle list has no
    // place for them.
    om::HalfedgeHandle add_edge(om::VertexHandle, om::VertexHandle) override { return om::HalfedgeHandle(); }
    om::FaceHandle add_face(om::HalfedgeHandle) override { return om::FaceHandle(); }
    void add_face_texcoords(om::FaceHandle, om::VertexHandle, const std::vector<om::Vec2f>&) override {}
    void add_face_texcoords(om::FaceHandle, om::VertexHandle, const std::vector<om::Vec3f>&) override {}
    void set_face_texindex(om::FaceHandle, int) override {}
    void set_halfedge(om::VertexHandle, om::HalfedgeHandle) override {}
    void set_normal(om::VertexHandle, const om::Vec3f&) override {}
    void set_normal(om::VertexHandle, const om::Vec3d&) override {}
    void set_color(om::VertexHandle, const om::Vec3uc&) override {}
    void set_color(om::VertexHandle, const om::Vec4uc&) override {}
    void set_color(om::VertexHandle, const om::Vec3f&) override {}
    void set_color(om::VertexHandle, const om::Vec4f&) override {}
    void set_texcoord(om::VertexHandle, const om::Vec2f&) override {}
    void set_texcoord(om::VertexHandle, const om::Vec3f&) override {}
    void set_status(om::VertexHandle, const om::Attributes::StatusInfo&) override {}
    void set_next(om::HalfedgeHandle, om::HalfedgeHandle) override {}
    void set_face(om::HalfedgeHandle, om::FaceHandle) override {}
    void request_face_texcoords2D() override {}
    void set_texcoord(om::HalfedgeHandle, const om::Vec2f&) override {}
    void set_texcoord(om::HalfedgeHandle, const om::Vec3f&) override {}
    void set_status(om::HalfedgeHandle, const om::Attributes::StatusInfo&) override {}
    void set_color(om::EdgeHandle, const om::Vec3uc&) override {}
    void set_color(om::EdgeHandle, const om::Vec4uc&) override {}
    void set_color(om::EdgeHandle, const om::Vec3f&) override {}
    void set_color(om::EdgeHandle, const om::Vec4f&) override {}
    void set_status(om::EdgeHandle, const om::Attributes::StatusInfo&) override {}
    void set_normal(om::FaceHandle, const om::Vec3f&) override {}
    void set_normal(om::FaceHandle, const om::Vec3d&) override {}
    void set_color(om::FaceHandle, const om::Vec3uc&) override {}
    void set_color(om::FaceHandle, const om::Vec4uc&) override {}
    void set_color(om::FaceHandle, const om::Vec3f&) override {}
    void set_color(om::FaceHandle, const om::Vec4f&) override {}
    void set_status(om::FaceHandle, const om::Attributes::StatusInfo&) override {}
    void add_texture_information(int, std::string) override {}
};

// ---------------------------------------------------------------------------
// The exporter: our Mesh as OpenMesh's writers see it, one triangle a face, in
// mesh order, with nothing but positions.

class MeshExporter final : public om::IO::BaseExporter {
public:
    explicit MeshExporter(const Mesh& mesh) : mesh_(mesh) {}

    om::Vec3f point(om::VertexHandle v) const override {
        const Vec3f& p = mesh_.vertices()[std::size_t(v.idx())];
        return {p.x, p.y, p.z};
    }
    om::Vec3d pointd(om::VertexHandle v) const override { return om::Vec3d(point(v)); }
    bool is_point_double() const override { return false; }
    unsigned int get_vhandles(om::FaceHandle f, std::vector<om::VertexHandle>& corners) const override {
        corners.clear();
        for (std::uint32_t i : mesh_.indices()[std::size_t(f.idx())]) corners.emplace_back(int(i));
        return 3;
    }
    std::size_t n_vertices() const override { return mesh_.vertices().size(); }
    std::size_t n_faces() const override { return mesh_.size(); }
    std::size_t n_edges() const override { return 0; }
    bool is_triangle_mesh() const override { return true; }
    // The PLY writer walks the kernel's custom properties: ours has none.
    const om::BaseKernel* kernel() override { return &no_properties_; }

    // Attributes the writers only ask for when an option requests them.
    om::Vec3f normal(om::VertexHandle) const override { return {0, 0, 0}; }
    om::Vec3d normald(om::VertexHandle) const override { return {0, 0, 0}; }
    bool is_normal_double() const override { return false; }
    om::Vec3uc color(om::VertexHandle) const override { return {0, 0, 0}; }
    om::Vec4uc colorA(om::VertexHandle) const override { return {0, 0, 0, 0}; }
    om::Vec3ui colori(om::VertexHandle) const override { return {0, 0, 0}; }
    om::Vec4ui colorAi(om::VertexHandle) const override { return {0, 0, 0, 0}; }
    om::Vec3f colorf(om::VertexHandle) const override { return {0, 0, 0}; }
    om::Vec4f colorAf(om::VertexHandle) const override { return {0, 0, 0, 0}; }
    om::Vec2f texcoord(om::VertexHandle) const override { return {0, 0}; }
    om::Vec2f texcoord(om::HalfedgeHandle) const override { return {0, 0}; }
    om::Attributes::StatusInfo status(om::VertexHandle) const override { return {}; }
    om::HalfedgeHandle getHeh(om::FaceHandle, om::VertexHandle) const override { return om::HalfedgeHandle(); }
    unsigned int get_face_texcoords(std::vector<om::Vec2f>&) const override { return 0; }
    om::Vec3f normal(om::FaceHandle) const override { return {0, 0, 0}; }
    om::Vec3d normald(om::FaceHandle) const override { return {0, 0, 0}; }
    om::Vec3uc color(om::FaceHandle) const override { return {0, 0, 0}; }
    om::Vec4uc colorA(om::FaceHandle) const override { return {0, 0, 0, 0}; }
    om::Vec3ui colori(om::FaceHandle) const override { return {0, 0, 0}; }
    om::Vec4ui colorAi(om::FaceHandle) const override { return {0, 0, 0, 0}; }
    om::Vec3f colorf(om::FaceHandle) const override { return {0, 0, 0}; }
    om::Vec4f colorAf(om::FaceHandle) const override { return {0, 0, 0, 0}; }
    om::Attributes::StatusInfo status(om::FaceHandle) const override { return {}; }
    om::Vec3uc color(om::EdgeHandle) const override { return {0, 0, 0}; }
    om::Vec4uc colorA(om::EdgeHandle) const override { return {0, 0, 0, 0}; }
    om::Vec3ui colori(om::EdgeHandle) const override { return {0, 0, 0}; }
    om::Vec4ui colorAi(om::EdgeHandle) const override { return {0, 0, 0, 0}; }
    om::Vec3f colorf(om::EdgeHandle) const override { return {0, 0, 0}; }
    om::Vec4f colorAf(om::EdgeHandle) const override { return {0, 0, 0, 0}; }
    om::Attributes::StatusInfo status(om::EdgeHandle) const override { return {}; }
    int get_halfedge_id(om::VertexHandle) override { return -1; }
    int get_halfedge_id(om::FaceHandle) override { return -1; }
    int get_next_halfedge_id(om::HalfedgeHandle) override { return -1; }
    int get_to_vertex_id(om::HalfedgeHandle) override { return -1; }
    int get_face_id(om::HalfedgeHandle) override { return -1; }
    om::Attributes::StatusInfo status(om::HalfedgeHandle) const override { return {}; }

private:
    const Mesh& mesh_;
    om::BaseKernel no_properties_;
};

// ---------------------------------------------------------------------------
// Scanning text: lines, whitespace-separated tokens, numbers.

class LineScanner {
public:
    explicit LineScanner(std::string_view text) : rest_(text) {}

    /// The next line with its comment ('#' onwards, where the format has them)
    /// and surrounding blanks removed, skipping empty ones; false at the end.
    bool next(std::string_view& line, bool hash_comments) {
        while (!rest_.empty()) {
            const std::size_t end = rest_.find('\n');
            line = rest_.substr(0, end);
            rest_ = end == std::string_view::npos ? std::string_view() : rest_.substr(end + 1);
            ++line_;
            if (hash_comments) line = line.substr(0, line.find('#'));
            if (!tokens(line).empty()) return true;
        }
        return false;
    }
    std::size_t line_number() const { return line_; }
    /// What follows the current line.
    std::string_view rest() const { return rest_; }

    static std::vector<std::string_view> tokens(std::string_view line) {
        std::vector<std::string_view> out;
        constexpr std::string_view blanks = " \t\r\n\f\v";
        for (std::size_t i = line.find_first_not_of(blanks); i != std::string_view::npos;
             i = line.find_first_not_of(blanks, i)) {
            const std::size_t end = std::min(line.find_first_of(blanks, i), line.size());
            out.push_back(line.substr(i, end - i));
            i = end;
        }
        return out;
    }

private:
    std::string_view rest_;
    std::size_t line_ = 0;
};

/// A count a file's header declares, with the fewest bytes each item takes.
struct DeclaredCount {
    std::size_t count;
    std::size_t min_bytes;
    std::string what;
};

/// Errors about one file, each naming the file and where in it.
class FileContext {
public:
    explicit FileContext(std::string path) : path_(std::move(path)) {}
    [[noreturn]] void fail(const std::string& what) const { throw MeshFileError(path_ + ": " + what); }
    [[noreturn]] void fail_at(std::size_t line, const std::string& what) const {
        fail("line " + std::to_string(line) + ": " + what);
    }

    template <class T>
    T number(std::string_view token, std::size_t line) const {
        if (!token.empty() && token[0] == '+') token.remove_prefix(1);  // from_chars refuses a '+'
        T value{};
        const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
        if (ec != std::errc() || end != token.data() + token.size() || token.empty())
            fail_at(line, excerpt(token) + " is not " + (std::is_integral_v<T> ? "an integer" : "a number"));
        return value;
    }

    /// Parses x y z of vertex `v` and checks each is usable.
    void check_vertex(std::span<const std::string_view> xyz, std::size_t v, std::size_t line) const {
        if (xyz.size() < 3) fail_at(line, "vertex " + std::to_string(v) + " has fewer than 3 coordinates");
        for (std::size_t a = 0; a < 3; ++a)
            if (auto problem = coordinate_problem(number<double>(xyz[a], line)))
                fail_at(line, "vertex " + std::to_string(v) + ": " + *problem);
    }
    /// Checks that what a binary header declares fits in the `bytes` after it,
    /// so that no count allocates more than the file can hold.
    void check_fits(std::size_t bytes, const std::vector<DeclaredCount>& counts, std::string_view format) const {
        std::size_t left = bytes;
        bool fits = true;
        std::string declared;
        for (const DeclaredCount& c : counts) {
            declared += (declared.empty() ? "" : ", ") + std::to_string(c.count) + " " + std::string(c.what);
            if (c.min_bytes == 0) continue;
            if (c.count > left / c.min_bytes) fits = false;
            else left -= c.count * c.min_bytes;
        }
        if (!fits)
            fail("truncated or corrupt " + std::string(format) + " header: it declares " + declared + ", more than " +
                 std::to_string(bytes) + " bytes of data can hold");
    }
    /// Checks a face's size and that each corner names one of `vertex_count` vertices.
    void check_face(const Polygon& face, std::size_t f, std::size_t vertex_count, std::size_t line) const {
        if (auto problem = face_problem(face, f, vertex_count)) fail_at(line, *problem);
    }

private:
    std::string path_;
};

// ---------------------------------------------------------------------------
// What each format declares.

/// A file's own account of its contents: the vertex and face counts, and for
/// the text formats every face (so that OpenMesh's reading can be checked).
struct Declared {
    std::size_t vertices = 0;
    std::size_t faces = 0;
    std::optional<std::vector<Polygon>> polygons;
    /// What OpenMesh is given to read instead of the file, where its reader
    /// misreads valid files (empty: the file itself).
    std::string openmesh_text;
};

/// OBJ: "v x y z [w]" and "f v[/vt[/vn]] ..." lines; indices from 1, negative
/// ones count back from the latest vertex (-1 is the one just before).
Declared scan_obj(const FileContext& file, std::string_view text) {
    Declared d;
    d.polygons.emplace();
    std::vector<std::size_t> face_lines;
    LineScanner lines(text);
    for (std::string_view line; lines.next(line, true);) {
        const auto tok = LineScanner::tokens(line);
        const std::size_t n = lines.line_number();
        if (tok[0] == "v") {
            file.check_vertex(std::span(tok).subspan(1), d.vertices++, n);
        } else if (tok[0] == "f") {
            Polygon& face = d.polygons->emplace_back();
            for (std::size_t c = 1; c < tok.size(); ++c) {
                const auto i = file.number<std::int64_t>(tok[c].substr(0, tok[c].find('/')), n);
                if (i == 0) file.fail_at(n, "face " + std::to_string(d.faces) + ": vertex index 0 (OBJ counts from 1)");
                face.push_back(i > 0 ? i - 1 : std::int64_t(d.vertices) + i);
            }
            face_lines.push_back(n);
            ++d.faces;
        }
    }
    // Positive indices may name vertices defined further down: check at the end.
    for (std::size_t f = 0; f < d.faces; ++f) file.check_face((*d.polygons)[f], f, d.vertices, face_lines[f]);
    return d;
}

/// OFF: a header word ending in "OFF", the counts "V F E", V vertex lines and F
/// face lines "n i0 .. in-1 [colour]". OpenMesh's reader takes '#'
/// comments (CGAL's OFF files open with a block of them) and float face
/// colours for data, so it is given the file without either.
Declared scan_off(const FileContext& file, std::string_view text) {
    LineScanner lines(text);
    std::string_view line;
    if (!lines.next(line, true)) file.fail("no OFF header: the file holds only comments");
    auto tok = LineScanner::tokens(line);
    if (tok[0].size() < 3 || tok[0].substr(tok[0].size() - 3) != "OFF")
        file.fail_at(lines.line_number(), "expected an OFF header, found " + excerpt(tok[0]));
    Declared d;
    // Geomview's OFF BINARY is big-endian; OpenMesh reads it in the
    // machine's byte order, takes a valid file's counts for others and adds
    // faces past its end until memory runs out. So it is not read at all.
    if (tok.size() > 1 && tok[1] == "BINARY")
        file.fail_at(lines.line_number(), "binary OFF is not read (OpenMesh misreads its big-endian counts): "
                                          "convert it to ASCII OFF or PLY");
    std::string& clean = d.openmesh_text;
    clean.reserve(text.size());
    clean.append(tok[0]).append("\n");
    tok.erase(tok.begin());  // counts may follow the header word on its line
    if (tok.empty()) {
        if (!lines.next(line, true)) file.fail("truncated: no vertex and face counts");
        tok = LineScanner::tokens(line);
    }
    if (tok.size() < 2) file.fail_at(lines.line_number(), "expected the counts 'vertices faces edges'");
    d.vertices = file.number<std::size_t>(tok[0], lines.line_number());
    d.faces = file.number<std::size_t>(tok[1], lines.line_number());
    clean.append(tok[0]).append(" ").append(tok[1]).append(" 0\n");
    for (std::size_t v = 0; v < d.vertices; ++v) {
        if (!lines.next(line, true))
            file.fail("truncated: " + std::to_string(v) + " of " + std::to_string(d.vertices) + " vertices");
        file.check_vertex(LineScanner::tokens(line), v, lines.line_number());
        clean.append(line).append("\n");
    }
    d.polygons.emplace();
    for (std::size_t f = 0; f < d.faces; ++f) {
        if (!lines.next(line, true))
            file.fail("truncated: " + std::to_string(f) + " of " + std::to_string(d.faces) + " faces");
        tok = LineScanner::tokens(line);
        const std::size_t n = lines.line_number();
        const auto corners = file.number<std::size_t>(tok[0], n);
        if (corners > tok.size() - 1)  // not `tok.size() < corners + 1`: a count of 2^64 - 1 would wrap
            file.fail_at(n, "face " + std::to_string(f) + " lists " + std::to_string(tok.size() - 1) + " of " +
                                std::to_string(corners) + " corners");
        Polygon& face = d.polygons->emplace_back();
        for (std::size_t c = 1; c <= corners; ++c) {
            face.push_back(file.number<std::int64_t>(tok[c], n));
            clean.append(tok[c - 1]).append(" ");
        }
        clean.append(tok[corners]).append("\n");
        file.check_face(face, f, d.vertices, n);
    }
    return d;
}

/// PLY: a header of elements and their properties, then the elements in
/// order. The ASCII body is scanned in full; for a binary one the header's
/// counts are what the reading must match.
Declared scan_ply(const FileContext& file, std::string_view text) {
    struct Property {
        std::string name;
        bool list = false;
        std::size_t min_bytes = 0;  // in a binary body: a scalar's size, a list's count's size
        std::string type, count_type;  // a scalar's or a list item's; a list's count's
    };
    // The scalar types of the PLY specification, with the sized aliases most writers use.
    auto type_size = [&](std::string_view type, std::size_t line) -> std::size_t {
        static const std::map<std::string_view, std::size_t> sizes = {
            {"char", 1},   {"uchar", 1},  {"int8", 1},    {"uint8", 1},   {"short", 2},  {"ushort", 2},
            {"int16", 2},  {"uint16", 2}, {"int", 4},     {"uint", 4},    {"float", 4},  {"int32", 4},
            {"uint32", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
        const auto it = sizes.find(type);
        if (it == sizes.end()) file.fail_at(line, "unknown PLY type " + excerpt(type));
        return it->second;
    };
    struct Element {
        std::string name;
        std::size_t count = 0;
        std::vector<Property> properties;
    };
    // OpenMesh's binary reader reads some types of the specification wrongly
    // (coordinates as zeros, float corner indices as garbage, a corner count
    // of most types as nothing at all), often without failing: such a file
    // is refused by what it declares, with the types the reader does take.
    const auto check_openmesh_reads = [](const FileContext& file, const std::vector<Element>& elements) {
        const auto refuse = [&](const Property& p, std::string_view what, std::string_view types,
                                const std::string& type) {
            file.fail("binary PLY property " + excerpt(p.name) + ": OpenMesh reads its " + std::string(what) +
                      " only as " + std::string(types) + ", not " + excerpt(type));
        };
        static const std::set<std::string_view> reals = {"float", "float32", "double", "float64"};
        static const std::set<std::string_view> counts = {"uchar", "uint8", "uint16", "int"};
        for (const Element& e : elements)
            for (const Property& p : e.properties) {
                if (e.name == "vertex" && !p.list && (p.name == "x" || p.name == "y" || p.name == "z") &&
                    !reals.contains(p.type))
                    refuse(p, "coordinates", "float, float32, double or float64", p.type);
                if (e.name == "face" && p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
                    if (!counts.contains(p.count_type))
                        refuse(p, "corner count", "uchar, uint8, uint16 or int", p.count_type);
                    if (reals.contains(p.type)) refuse(p, "corner indices", "integers", p.type);
                }
            }
    };
    // OpenMesh reads the header as a stream of words, not lines, and loops
    // forever on a word it cannot read where it expects a count. So each
    // line must hold exactly the words its keyword takes: then the two
    // readings agree, and every count OpenMesh reads is one checked here.
    LineScanner lines(text);
    std::string_view line;
    lines.next(line, false);
    if (LineScanner::tokens(line)[0] != "ply") file.fail("line 1: expected 'ply', found " + excerpt(line));
    // PLY has one version; OpenMesh's reader never returns from some others.
    const auto format_line = [&] {
        const auto tok = lines.next(line, false) ? LineScanner::tokens(line) : std::vector<std::string_view>{};
        if (tok.size() != 3 || tok[0] != "format" || tok[2] != "1.0")
            file.fail_at(lines.line_number(), "expected 'format ascii|binary_little_endian|binary_big_endian 1.0'");
        return std::string(tok[1]);
    };
    const std::string format = format_line();
    std::vector<Element> elements;
    std::size_t end_header_at = 0;  // the offset of the end_header line
    for (;;) {
        if (!lines.next(line, false)) file.fail("truncated: the header has no end_header");
        const auto tok = LineScanner::tokens(line);
        const std::size_t n = lines.line_number();
        const auto words = [&](std::size_t count, const char* form) {
            if (tok.size() != count) file.fail_at(n, "expected '" + std::string(form) + "', found " + excerpt(line));
        };
        if (tok[0] == "end_header") {
            words(1, "end_header");
            end_header_at = std::size_t(line.data() - text.data());
            break;
        }
        if (tok[0] == "element") {
            words(3, "element NAME COUNT");
            const auto count = file.number<std::size_t>(tok[2], n);
            if (count > std::numeric_limits<std::uint32_t>::max())
                file.fail_at(n, "element " + excerpt(tok[1]) + " declares " + std::to_string(count) +
                                    " items, more than OpenMesh reads (2^32 - 1)");
            elements.push_back({std::string(tok[1]), count, {}});
        } else if (tok[0] == "property") {
            if (elements.empty()) file.fail_at(n, "property before any element");
            const bool list = tok.size() > 1 && tok[1] == "list";
            words(list ? 5 : 3, list ? "property list COUNT_TYPE ITEM_TYPE NAME" : "property TYPE NAME");
            if (list) type_size(tok[3], n);
            elements.back().properties.push_back({std::string(tok.back()), list, type_size(tok[list ? 2 : 1], n),
                                                  std::string(tok[list ? 3 : 1]), list ? std::string(tok[2]) : ""});
        } else if (tok[0] == "obj_info") {
            // OpenMesh reads its words as keywords.
            for (const std::string_view word : std::span(tok).subspan(1))
                if (word == "element" || word == "property" || word == "end_header" || word == "comment")
                    file.fail_at(n, "obj_info holds the keyword " + excerpt(word));
        } else if (tok[0] != "comment") {
            file.fail_at(n, "unexpected header line " + excerpt(line));
        }
    }
    Declared d;
    for (const Element& e : elements) {
        if (e.name == "vertex") d.vertices = e.count;
        if (e.name == "face") d.faces = e.count;
    }
    if (format != "ascii") {
        if (format != "binary_little_endian" && format != "binary_big_endian")
            file.fail("unknown PLY format " + excerpt(format));
        std::vector<DeclaredCount> counts;
        for (const Element& e : elements) {
            std::size_t bytes = 0;
            for (const Property& p : e.properties) bytes += p.min_bytes;
            if (bytes == 0 && e.count > 0)
                file.fail("element " + excerpt(e.name) + " declares " + std::to_string(e.count) + " items and no properties");
            counts.push_back({e.count, bytes, excerpt(e.name) + " elements"});
        }
        // OpenMesh takes the body to start 12 bytes after the end of the
        // line before end_header ("\nend_header\n"), or 14 after a "\r\n";
        // blanks around end_header would have it read the body shifted.
        std::size_t last_word_end = end_header_at;
        while (last_word_end > 0 && std::isspace(static_cast<unsigned char>(text[last_word_end - 1]))) --last_word_end;
        const bool crlf = text.substr(last_word_end, 2) == "\r\n";
        if (last_word_end + (crlf ? 14 : 12) != text.size() - lines.rest().size())
            file.fail_at(lines.line_number(), "binary PLY: blanks around 'end_header' (OpenMesh would misread the data "
                                              "after it): expected a line of just 'end_header'");
        file.check_fits(lines.rest().size(), counts, "binary PLY");
        check_openmesh_reads(file, elements);
        return d;
    }
    d.polygons.emplace();
    for (const Element& e : elements) {
        const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
        for (std::size_t i = 0; i < e.count; ++i) {
            if (!lines.next(line, false))
                file.fail("truncated: " + std::to_string(i) + " of " + std::to_string(e.count) + " " + excerpt(e.name) +
                          " elements");
            const auto tok = LineScanner::tokens(line);
            const std::size_t n = lines.line_number();
            std::size_t t = 0;
            auto take = [&] {
                if (t == tok.size()) file.fail_at(n, excerpt(e.name) + " element " + std::to_string(i) + " has too few values");
                return tok[t++];
            };
            std::array<std::string_view, 3> xyz;
            for (const Property& p : e.properties) {
                if (p.list) {
                    const auto size = file.number<std::size_t>(take(), n);
                    const bool corners = is_face && (p.name == "vertex_indices" || p.name == "vertex_index");
                    Polygon* face = corners ? &d.polygons->emplace_back() : nullptr;
                    for (std::size_t k = 0; k < size; ++k) {
                        if (face) face->push_back(file.number<std::int64_t>(take(), n));
                        else file.number<double>(take(), n);
                    }
                    if (face) file.check_face(*face, i, d.vertices, n);
                } else {
                    const std::string_view value = take();
                    file.number<double>(value, n);
                    if (is_vertex && p.name.size() == 1 && p.name[0] >= 'x' && p.name[0] <= 'z') xyz[p.name[0] - 'x'] = value;
                }
            }
            if (t != tok.size()) file.fail_at(n, excerpt(e.name) + " element " + std::to_string(i) + " has too many values");
            if (is_vertex) file.check_vertex(xyz, i, n);
        }
    }
    return d;
}

/// An STL file's facets, corner coordinates only.
using Facet = std::array<Vec3f, 3>;

/// Binary STL: 80 header bytes, a little-endian facet count, 50 bytes a facet.
/// Anything else that starts with "solid" is ASCII.
std::vector<Facet> scan_stl(const FileContext& file, std::string_view text) {
    std::vector<Facet> facets;
    std::uint32_t count = 0;
    if (text.size() >= 84) std::memcpy(&count, text.data() + 80, 4);
    static_assert(std::endian::native == std::endian::little, "binary STL is little-endian");
    const bool binary_size = text.size() >= 84 && text.size() == 84 + 50 * std::uint64_t(count);
    if (!binary_size && text.substr(0, 5) == "solid") {
        LineScanner lines(text);
        std::string_view line;
        lines.next(line, false);  // "solid name"
        std::size_t corners = 3, facet_line = 0;
        Facet facet;
        while (lines.next(line, false)) {
            const auto tok = LineScanner::tokens(line);
            const std::size_t n = lines.line_number();
            if (tok[0] == "facet") {
                if (corners != 3) file.fail_at(facet_line, "facet " + std::to_string(facets.size()) + " is not closed");
                corners = 0;
                facet_line = n;
            } else if (tok[0] == "vertex") {
                if (corners >= 3) file.fail_at(n, "facet " + std::to_string(facets.size()) + " has more than 3 vertices");
                if (tok.size() != 4) file.fail_at(n, "a vertex needs 3 coordinates");
                for (int a = 0; a < 3; ++a) {
                    const auto x = file.number<double>(tok[std::size_t(a) + 1], n);
                    if (auto problem = coordinate_problem(x))
                        file.fail_at(n, "facet " + std::to_string(facets.size()) + ": " + *problem);
                    facet[corners][a] = float(x);
                }
                ++corners;
            } else if (tok[0] == "endfacet") {
                if (corners != 3)
                    file.fail_at(n, "facet " + std::to_string(facets.size()) + " has " + std::to_string(corners) + " vertices");
                facets.push_back(facet);
            }
        }
        if (corners != 3) file.fail("truncated: facet " + std::to_string(facets.size()) + " is not closed");
        return facets;
    }
    if (text.size() < 84) file.fail("truncated: " + std::to_string(text.size()) + " bytes, a binary STL header has 84");
    if (!binary_size)
        file.fail("truncated: " + std::to_string((text.size() - 84) / 50) + " of " + std::to_string(count) +
                  " facets (binary STL, " + std::to_string(text.size()) + " bytes)");
    facets.resize(count);
    for (std::uint32_t i = 0; i < count; ++i) {
        std::memcpy(facets[i].data(), text.data() + 84 + 50 * std::size_t(i) + 12, 36);
        for (const Vec3f& p : facets[i])
            for (int a = 0; a < 3; ++a)
                if (auto problem = coordinate_problem(p[a])) file.fail("facet " + std::to_string(i) + ": " + *problem);
    }
    return facets;
}

// ---------------------------------------------------------------------------
// Reconciling what OpenMesh read with what the file declares.

/// The file's faces, with OpenMesh's reading of each checked: they must be
/// equal, except that a face with a repeated corner may have been dropped or
/// had the repeats removed, and then the file's face is kept.
std::vector<Polygon> reconcile_faces(const FileContext& file, const std::vector<Polygon>& declared,
                                     const std::vector<Polygon>& read) {
    auto describe = [](const Polygon& p) {
        std::string s = "(";
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (i) s += ' ';
            s += std::to_string(p[i]);
        }
        return s + ")";
    };
    std::size_t k = 0;
    for (std::size_t f = 0; f < declared.size(); ++f) {
        const Polygon& want = declared[f];
        const bool same = k < read.size() && read[k] == want;
        if (same) {
            ++k;
            continue;
        }
        if (!has_repeated_corner(want))
            file.fail("face " + std::to_string(f) + ": OpenMesh read " + (k < read.size() ? describe(read[k]) : "nothing") +
                      ", the file has " + describe(want));
        Polygon unique;
        for (std::int64_t i : want)
            if (std::find(unique.begin(), unique.end(), i) == unique.end()) unique.push_back(i);
        if (k < read.size() && read[k] == unique) ++k;
    }
    if (k != read.size()) file.fail("OpenMesh read " + std::to_string(read.size()) + " faces, the file has " + std::to_string(declared.size()));
    return declared;
}

/// STL facets as faces over OpenMesh's merged vertices; a corner OpenMesh
/// kept no vertex for (every facet at it had a repeated corner) is appended.
std::vector<Polygon> stl_faces(const std::vector<Facet>& facets, std::vector<om::Vec3d>& vertices) {
    auto key = [](const Vec3f& p) { return std::array<float, 3>{p.x, p.y, p.z}; };
    std::map<std::array<float, 3>, std::int64_t> index;
    for (std::size_t v = 0; v < vertices.size(); ++v)
        index.emplace(std::array<float, 3>{float(vertices[v][0]), float(vertices[v][1]), float(vertices[v][2])},
                      std::int64_t(v));
    std::vector<Polygon> faces;
    faces.reserve(facets.size());
    for (const Facet& f : facets) {
        Polygon& face = faces.emplace_back();
        for (const Vec3f& p : f) {
            auto [it, added] = index.emplace(key(p), std::int64_t(vertices.size()));
            if (added) vertices.emplace_back(p.x, p.y, p.z);
            face.push_back(it->second);
        }
    }
    return faces;
}

/// Fan triangulation from each polygon's first corner, in file order.
Mesh build_mesh(const FileContext& file, const std::vector<om::Vec3d>& points, const std::vector<Polygon>& faces) {
    std::vector<Vec3f> vertices;
    vertices.reserve(points.size());
    for (std::size_t v = 0; v < points.size(); ++v) {
        for (int a = 0; a < 3; ++a)
            if (auto problem = coordinate_problem(points[v][a])) file.fail("vertex " + std::to_string(v) + ": " + *problem);
        vertices.emplace_back(float(points[v][0]), float(points[v][1]), float(points[v][2]));
    }
    std::vector<TriangleIndices> triangles;
    triangles.reserve(faces.size());
    for (std::size_t f = 0; f < faces.size(); ++f) {
        const Polygon& face = faces[f];
        if (auto problem = face_problem(face, f, vertices.size())) file.fail(*problem);
        for (std::size_t c = 2; c < face.size(); ++c)
            triangles.push_back({std::uint32_t(face[0]), std::uint32_t(face[c - 1]), std::uint32_t(face[c])});
    }
    return Mesh(std::move(vertices), std::move(triangles));
}

/// Some of OpenMesh's complaints bypass omerr and go straight to std::cerr:
/// it is muted while OpenMesh reads (meshes are read before any thread
/// starts, so nothing else is writing to it then).
class MutedCerr {
public:
    MutedCerr() : saved_(std::cerr.rdbuf(nullptr)) {}
    ~MutedCerr() { std::cerr.rdbuf(saved_); }  // rdbuf() also clears the badbit a null buffer set
    MutedCerr(const MutedCerr&) = delete;
    MutedCerr& operator=(const MutedCerr&) = delete;

private:
    std::streambuf* saved_;
};

/// OpenMesh reports on omerr/omlog; we report errors ourselves.
void silence_openmesh() {
    static const bool silenced = [] {
        omerr().disable();
        omlog().disable();
        omout().disable();
        return true;
    }();
    (void)silenced;
}

std::string extension_of(const FileContext& file, const std::string& path, bool writing) {
    const std::string ext = lower(fs::path(path).extension().string());
    const bool known = writing ? (ext == ".obj" || ext == ".ply" || ext == ".off")
                               : (ext == ".obj" || ext == ".ply" || ext == ".off" || ext == ".stl");
    if (!known)
        file.fail("unknown mesh format '" + ext + "' (expected " + (writing ? ".obj, .ply or .off" : ".obj, .ply, .off or .stl") + ")");
    return ext;
}

}  // namespace

Mesh read_mesh(const std::string& path) {
    const FileContext file(path);
    const std::string ext = extension_of(file, path, false);
    std::ifstream in(path, std::ios::binary);
    if (!in) file.fail(fs::exists(path) ? "cannot open the file" : "no such file");
    // An OBJ is text throughout; the other formats may be binary, which has no lines.
    const auto fail = [&](const std::string& what) { file.fail(what); };
    const std::string text = ext == ".obj" ? read_text(in, "an OBJ mesh", fail)
                                           : std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    if (in.bad()) file.fail("read error");
    if (LineScanner::tokens(text).empty()) file.fail("empty file");

    Declared declared;
    std::vector<Facet> facets;
    if (ext == ".obj") declared = scan_obj(file, text);
    else if (ext == ".off") declared = scan_off(file, text);
    else if (ext == ".ply") declared = scan_ply(file, text);
    else {
        facets = scan_stl(file, text);
        declared.faces = facets.size();
    }
    // A file of another kind (an image, a binary blob) often declares
    // nothing the reader takes for a face: say what it starts with.
    if (declared.faces == 0)
        file.fail("no faces: nothing to trace (the file starts with " + excerpt(text.substr(0, text.find('\n')), 32) +
                  ")");

    silence_openmesh();
    PolygonImporter read;
    om::IO::Options options;
    std::istringstream clean(declared.openmesh_text);
    const bool read_ok = [&] {
        const MutedCerr muted;
        return declared.openmesh_text.empty() ? om::IO::IOManager().read(path, read, options)
                                              : om::IO::IOManager().read(clean, ext.substr(1), read, options);
    }();
    if (!read_ok) {
        // The readers add a face once its corner list is read, so the last
        // face they added is the one the file ended in.
        if (read.faces.empty())
            file.fail("truncated or malformed: OpenMesh read " + std::to_string(read.vertices.size()) + " of " +
                      std::to_string(declared.vertices) + " vertices and no face");
        file.fail("truncated or malformed: OpenMesh stopped at face " + std::to_string(read.faces.size() - 1) + " of " +
                  std::to_string(declared.faces));
    }

    if (ext == ".stl") {
        std::vector<Polygon> faces = stl_faces(facets, read.vertices);
        reconcile_faces(file, faces, read.faces);
        return build_mesh(file, read.vertices, faces);
    }
    if (read.vertices.size() != declared.vertices)
        file.fail("OpenMesh read " + std::to_string(read.vertices.size()) + " of the " + std::to_string(declared.vertices) +
                  " vertices the file declares (a layout it does not support, or a truncated file)");
    if (declared.polygons) return build_mesh(file, read.vertices, reconcile_faces(file, *declared.polygons, read.faces));
    if (read.faces.size() != declared.faces)
        file.fail("truncated: " + std::to_string(read.faces.size()) + " of " + std::to_string(declared.faces) + " faces");
    return build_mesh(file, read.vertices, read.faces);
}

void write_mesh(const Mesh& mesh, const std::string& path) {
    const FileContext file(path);
    const std::string ext = extension_of(file, path, true);
    silence_openmesh();
    MeshExporter exporter(mesh);
    // Binary PLY stores the floats themselves; the text formats print 9
    // significant digits, enough for every float to read back exactly.
    const om::IO::Options options = ext == ".ply" ? om::IO::Options(om::IO::Options::Binary | om::IO::Options::LSB)
                                                  : om::IO::Options();
    AtomicFile out(path, std::ios::binary);
    if (!om::IO::IOManager().write(out.stream(), ext.substr(1), exporter, options, 9))
        file.fail("OpenMesh could not write the file");
    out.commit();
}

std::string openmesh_version() {
    return std::to_string(OM_VERSION >> 16) + "." + std::to_string((OM_VERSION >> 8) & 0xff) + "." +
           std::to_string(OM_VERSION & 0xff);
}

}  // namespace raybench
