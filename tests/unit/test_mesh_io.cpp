// Mesh file I/O: every writable format round-trips bit-exactly in triangle
// order, every readable format reads hand-written files to the coordinates
// and faces they spell out, and every kind of bad file is an error naming the
// file and the element.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "datasets_gen/mesh_io.h"

using namespace raybench;
namespace fs = std::filesystem;

namespace {

class MeshIO : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("raybench_mesh_io_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    std::string write_file(const std::string& name, const std::string& bytes) const {
        std::ofstream(path(name), std::ios::binary) << bytes;
        return path(name);
    }
    /// The message of the MeshFileError reading `file` throws, or "" if none.
    static std::string read_error(const std::string& file) {
        try {
            read_mesh(file);
        } catch (const MeshFileError& e) {
            return e.what();
        }
        return "";
    }

    fs::path dir_;
};

/// Little-endian bytes of a value, for hand-made binary files.
template <class T>
std::string bytes(T value) {
    std::string s(sizeof(T), '\0');
    std::memcpy(s.data(), &value, sizeof(T));
    return s;
}

std::string binary_stl(std::uint32_t declared, const std::vector<std::array<Vec3f, 3>>& facets) {
    std::string s(80, ' ');
    s += bytes(declared);
    for (const auto& f : facets) {
        for (int i = 0; i < 3; ++i) s += bytes(0.0f);  // normal: readers must not need it
        for (const Vec3f& p : f) s += bytes(p.x) + bytes(p.y) + bytes(p.z);
        s += bytes(std::uint16_t(0));
    }
    return s;
}

std::string binary_ply(const std::vector<Vec3f>& vertices, const std::vector<std::vector<std::int32_t>>& faces,
                       std::size_t declared_faces) {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(declared_faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const Vec3f& p : vertices) s += bytes(p.x) + bytes(p.y) + bytes(p.z);
    for (const auto& f : faces) {
        s += bytes(std::uint8_t(f.size()));
        for (std::int32_t i : f) s += bytes(i);
    }
    return s;
}

void expect_same_bits(const Vec3f& a, const Vec3f& b, std::size_t v) {
    for (int k = 0; k < 3; ++k)
        EXPECT_EQ(std::bit_cast<std::uint32_t>(a[k]), std::bit_cast<std::uint32_t>(b[k]))
            << "vertex " << v << " axis " << k << ": " << a[k] << " vs " << b[k];
}

void expect_triangles(const Mesh& mesh, const std::vector<TriangleIndices>& expected) {
    ASSERT_EQ(mesh.size(), expected.size());
    for (std::size_t t = 0; t < expected.size(); ++t) EXPECT_EQ(mesh.indices()[t], expected[t]) << "triangle " << t;
}

/// Floats that are hard to print: random bit patterns over the whole usable
/// range (|x| <= 1.8e18), subnormals, -0 and neighbours of round numbers.
std::vector<Vec3f> awkward_vertices(std::size_t count) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<std::uint32_t> bits;
    auto awkward = [&] {
        for (;;) {
            const float x = std::bit_cast<float>(bits(rng));
            if (std::isfinite(x) && std::abs(x) <= 1.8e18f) return x;
        }
    };
    std::vector<Vec3f> v = {{-0.0f, 0.0f, std::nextafter(1.0f, 2.0f)},
                            {1e-45f, -1.17549435e-38f, 0.1f},
                            {1.7e18f, -1.7e18f, 16777217.0f},
                            {std::nextafter(0.3f, 1.0f), 1.0f / 3.0f, -2.5e-20f}};
    while (v.size() < count) v.push_back({awkward(), awkward(), awkward()});
    return v;
}

// ---------------------------------------------------------------------------

TEST_F(MeshIO, EveryWritableFormatRoundTripsBitExactInOrder) {
    const std::vector<Vec3f> vertices = awkward_vertices(40);
    std::mt19937 rng(3);
    std::uniform_int_distribution<std::uint32_t> index(0, 38);  // vertex 39 is unused and must survive
    std::vector<TriangleIndices> triangles;
    for (int t = 0; t < 60; ++t) triangles.push_back({index(rng), index(rng), index(rng)});
    // Non-manifold: three triangles on the edge 0-1, and a duplicated triangle.
    triangles.push_back({0, 1, 2});
    triangles.push_back({1, 0, 3});
    triangles.push_back({0, 1, 4});
    triangles.push_back({0, 1, 2});
    triangles.push_back({5, 5, 6});  // a repeated corner: zero area, kept
    const Mesh mesh(vertices, triangles);

    for (const std::string ext : {".ply", ".obj", ".off", ".OBJ"}) {
        SCOPED_TRACE(ext);
        const std::string file = path("mesh" + ext);
        write_mesh(mesh, file);
        const Mesh back = read_mesh(file);
        ASSERT_EQ(back.vertices().size(), vertices.size());
        for (std::size_t v = 0; v < vertices.size(); ++v) expect_same_bits(back.vertices()[v], vertices[v], v);
        expect_triangles(back, triangles);
        EXPECT_EQ(back.degenerate_count(), mesh.degenerate_count());
        // Nothing but the target is left in the folder (the temporary file was renamed).
        EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
        fs::remove(file);
    }
}

TEST_F(MeshIO, WritingRefusesUnknownFormatsAndLeavesNoFile) {
    const Mesh mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
    try {
        write_mesh(mesh, path("mesh.xyz"));
        FAIL() << "no error";
    } catch (const MeshFileError& e) {
        EXPECT_NE(std::string(e.what()).find("mesh.xyz"), std::string::npos) << e.what();
    }
    EXPECT_THROW(write_mesh(mesh, path("no/such/folder/mesh.ply")), std::runtime_error);
    EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(MeshIO, ReadsEachTextFormatAsWritten) {
    // One square (two triangles once fanned) and one triangle, five vertices.
    const std::vector<Vec3f> v = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5f, 0.5f, 2}};
    const std::vector<TriangleIndices> fanned = {{0, 1, 2}, {0, 2, 3}, {0, 1, 4}};
    const std::string obj =
        "# comment\nmtllib none.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n"
        "g square\nf 1/1/1 2/1/1 3//1 4\nv 0.5 0.5 2\nf -5 -4 -1\n";
    const std::string off = "OFF\n5 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 2\n4 0 1 2 3\n3 0 1 4\n";
    const std::string ply =
        "ply\nformat ascii 1.0\ncomment hand-made\nelement vertex 5\nproperty float x\nproperty float y\n"
        "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 2\n4 0 1 2 3\n3 0 1 4\n";
    for (const auto& [name, text] : {std::pair{"a.obj", obj}, {"a.off", off}, {"a.ply", ply}}) {
        SCOPED_TRACE(name);
        const Mesh m = read_mesh(write_file(name, text));
        ASSERT_EQ(m.vertices(), v);
        expect_triangles(m, fanned);
    }
}

TEST_F(MeshIO, ReadsBinaryPly) {
    const std::vector<Vec3f> v = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, -0.0f}, {3e-39f, 0.1f, 1e18f}};
    const Mesh m = read_mesh(write_file("b.ply", binary_ply(v, {{0, 1, 2, 3}, {4, 1, 0}}, 2)));
    ASSERT_EQ(m.vertices().size(), v.size());
    for (std::size_t i = 0; i < v.size(); ++i) expect_same_bits(m.vertices()[i], v[i], i);
    expect_triangles(m, {{0, 1, 2}, {0, 2, 3}, {4, 1, 0}});
}

TEST_F(MeshIO, ReadsAsciiAndBinaryStlFacetByFacet) {
    // Facet 2 repeats a corner: OpenMesh's STL reader drops such facets; the
    // mesh keeps it as a zero-area triangle at its index.
    const std::vector<std::array<Vec3f, 3>> facets = {{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}},
                                                      {{{0, 0, 0}, {1, 1, 0}, {0, 1, 0}}},
                                                      {{{0, 0, 0}, {2, 2, 2}, {2, 2, 2}}},
                                                      {{{0.1f, 0.2f, 0.3f}, {1, 0, 0}, {0, 0, 0}}}};
    std::string ascii = "solid test\n";
    for (const auto& f : facets) {
        ascii += "  facet normal 0 0 1\n    outer loop\n";
        for (const Vec3f& p : f) {
            char line[128];
            std::snprintf(line, sizeof line, "      vertex %.9g %.9g %.9g\n", p.x, p.y, p.z);
            ascii += line;
        }
        ascii += "    endloop\n  endfacet\n";
    }
    ascii += "endsolid test\n";
    for (const auto& [name, text] : {std::pair{"a.stl", ascii}, {"b.stl", binary_stl(4, facets)}}) {
        SCOPED_TRACE(name);
        const Mesh m = read_mesh(write_file(name, text));
        ASSERT_EQ(m.size(), facets.size());
        for (std::size_t t = 0; t < facets.size(); ++t) {
            const Triangle tri = m.triangle(t);
            EXPECT_EQ(tri.p0, facets[t][0]) << "facet " << t;
            EXPECT_EQ(tri.p1, facets[t][1]) << "facet " << t;
            EXPECT_EQ(tri.p2, facets[t][2]) << "facet " << t;
        }
        EXPECT_EQ(m.degenerate_count(), 1u);
        EXPECT_TRUE(m.is_degenerate(2));
        // Shared corners are one vertex: 0 0 0, 1 0 0, 1 1 0, 0 1 0, 2 2 2, 0.1 0.2 0.3.
        EXPECT_EQ(m.vertices().size(), 6u);
    }
}

TEST_F(MeshIO, PolygonsAreFannedFromTheirFirstCornerInFileOrder) {
    // A quad then a pentagon: fan (a,b,c),(a,c,d)[,(a,d,e)] starting at the
    // first corner as the file lists it, not at the lowest index.
    const std::string obj =
        "v 0 0 0\nv 1 0 0\nv 2 1 0\nv 1 2 0\nv 0 1 0\nv 5 5 5\nf 2 3 4 5\nf 6 1 2 3 4\n";
    const std::string off = "OFF\n6 2 0\n0 0 0\n1 0 0\n2 1 0\n1 2 0\n0 1 0\n5 5 5\n4 1 2 3 4\n5 5 0 1 2 3\n";
    const std::vector<TriangleIndices> expected = {{1, 2, 3}, {1, 3, 4}, {5, 0, 1}, {5, 1, 2}, {5, 2, 3}};
    expect_triangles(read_mesh(write_file("fan.obj", obj)), expected);
    expect_triangles(read_mesh(write_file("fan.off", off)), expected);
}

TEST_F(MeshIO, NonManifoldAndDuplicatedFacesAreAllKeptInOrder) {
    // Three faces on the edge 0-1 (no half-edge mesh takes the third), the
    // first face again, a face with a repeated corner, and the same edge
    // reversed: OpenMesh's own meshes refuse or drop several of these.
    const std::vector<TriangleIndices> faces = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}, {0, 1, 2}, {2, 2, 3}, {1, 0, 2}};
    std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n";
    std::string off = "OFF\n5 6 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n";
    std::vector<std::vector<std::int32_t>> ply_faces;
    for (const auto& f : faces) {
        obj += "f " + std::to_string(f[0] + 1) + " " + std::to_string(f[1] + 1) + " " + std::to_string(f[2] + 1) + "\n";
        off += "3 " + std::to_string(f[0]) + " " + std::to_string(f[1]) + " " + std::to_string(f[2]) + "\n";
        ply_faces.push_back({std::int32_t(f[0]), std::int32_t(f[1]), std::int32_t(f[2])});
    }
    const std::vector<Vec3f> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    for (const auto& [name, text] : {std::pair{"nm.obj", obj}, {"nm.off", off}, {"nm.ply", binary_ply(v, ply_faces, 6)}}) {
        SCOPED_TRACE(name);
        const Mesh m = read_mesh(write_file(name, text));
        expect_triangles(m, faces);
        EXPECT_EQ(m.degenerate_count(), 1u);
    }
}

// ---------------------------------------------------------------------------
// Bad files: each error names the file and the element.

struct BadFile {
    const char* name;
    std::string content;
    std::vector<std::string> message;  // substrings the error must contain (besides the file name)
};

class BadMeshFile : public MeshIO, public ::testing::WithParamInterface<BadFile> {};

TEST_P(BadMeshFile, IsAnErrorNamingTheFileAndTheElement) {
    const BadFile& bad = GetParam();
    const std::string file = write_file(bad.name, bad.content);
    const std::string e = read_error(file);
    ASSERT_FALSE(e.empty()) << bad.name << " was read without error";
    EXPECT_NE(e.find(bad.name), std::string::npos) << e;
    for (const std::string& part : bad.message) EXPECT_NE(e.find(part), std::string::npos) << e;
    EXPECT_LT(e.size(), file.size() + 240) << "a one-line message, whatever the file holds";
}

const std::string ply_ascii_header =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
const std::vector<Vec3f> tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

std::string ply_binary_header(const std::string& vertices, const std::string& faces) {
    return "ply\nformat binary_little_endian 1.0\nelement vertex " + vertices +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " + faces +
           "\nproperty list uchar int vertex_indices\nend_header\n";
}

/// One triangle's binary PLY header with the given types of coordinates,
/// corner count and corner indices, and zeros for a body.
std::string typed_ply(const std::string& coordinate, const std::string& count, const std::string& index) {
    return "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty " + coordinate + " x\nproperty " +
           coordinate + " y\nproperty " + coordinate + " z\nelement face 1\nproperty list " + count + " " + index +
           " vertex_indices\nend_header\n" + std::string(64, '\0');
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, BadMeshFile,
    ::testing::Values(
        BadFile{"empty.obj", "", {"empty"}},
        BadFile{"blank.off", "  \n\n", {"empty"}},
        BadFile{"comments_only.off", "# a comment block and nothing else\n", {"no OFF header", "only comments"}},
        BadFile{"junk.obj", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16), {"no faces", "'\\x89PNG\\x0d'"}},
        BadFile{"vertices_only.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", {"no faces"}},
        BadFile{"no_facets.stl", "solid x\nendsolid x\n", {"no faces", "'solid x'"}},
        BadFile{"mesh.xyz", "v 0 0 0\n", {"unknown mesh format", ".xyz"}},
        // Truncated.
        BadFile{"short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"truncated", "1 of 2 faces"}},
        BadFile{"short_v.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n", {"truncated", "2 of 3 vertices"}},
        BadFile{"short.ply", ply_ascii_header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", {"truncated", "1 of 2 'face' elements"}},
        BadFile{"short_bin.ply", binary_ply(tri, {{0, 1, 2}}, 2), {"truncated", "face 1 of 2"}},
        BadFile{"short.stl", binary_stl(3, {{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}}), {"truncated", "1 of 3 facets"}},
        BadFile{"stub.stl", std::string(40, '\0'), {"truncated"}},
        BadFile{"open.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n", {"truncated", "facet 0"}},
        BadFile{"short_face.ply", ply_ascii_header + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n3 0 1 2\n", {"line 13", "'face' element 0"}},
        // Not numbers.
        BadFile{"word.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n", {"line 2", "'zero'"}},
        BadFile{"word_face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 two 3\n", {"line 4", "'two'"}},
        BadFile{"word.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 x\n3 0 1 2\n", {"line 5", "'x'"}},
        BadFile{"word.ply", ply_ascii_header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 a 2\n", {"line 14", "'a'"}},
        BadFile{"word.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1e0.5 0\nendloop\nendfacet\nendsolid\n",
                {"line 6", "'1e0.5'"}},
        BadFile{"counts.off", "OFF\nthree 1 0\n", {"line 2", "'three'"}},
        // Out-of-range indices (OBJ counts from 1; -1 is the latest vertex).
        BadFile{"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\n", {"line 5", "face 1", "vertex 3 of 3"}},
        BadFile{"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", {"line 4", "face 0"}},
        BadFile{"relative.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n", {"line 3", "face 0", "vertex -1 of 3"}},
        BadFile{"range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", {"line 6", "face 0", "vertex 3 of 3"}},
        BadFile{"negative.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", {"line 6", "face 0", "vertex -1 of 3"}},
        BadFile{"range.ply", ply_ascii_header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 7\n", {"line 14", "face 1", "vertex 7 of 3"}},
        BadFile{"range_bin.ply", binary_ply(tri, {{0, 1, 2}, {0, -2, 1}}, 2), {"face 1", "vertex -2 of 3"}},
        BadFile{"two.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", {"line 6", "face 0", "2 corners"}},
        BadFile{"huge_corners.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n18446744073709551615 0 1 2\n",
                {"line 6", "face 0", "3 of 18446744073709551615 corners"}},
        BadFile{"version.ply", "ply\nformat ascii x\nelement vertex 0\nend_header\n", {"line 2", "1.0"}},
        BadFile{"huge_version.ply", "ply\nformat binary_little_endian 1e999999\nelement vertex 0\nend_header\n",
                {"line 2", "1.0"}},
        BadFile{"two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", {"line 3", "face 0", "2 corners"}},
        // Binary OFF, which OpenMesh misreads: refused before anything is allocated.
        BadFile{"ascii_counts.off", "OFF BINARY\n100 196 0\n0 0 1\n", {"line 1", "binary OFF is not read"}},
        BadFile{"binary.off", std::string("OFF BINARY\n") + std::string("\0\0\0\3\0\0\0\1\0\0\0\0", 12) +
                                  std::string(36 + 16, '\0'),
                {"line 1", "binary OFF is not read"}},
        // Header counts more than the file can hold: refused before anything is allocated.
        BadFile{"huge_faces.ply", ply_binary_header("3", "4000000000") + std::string(36, '\0'),
                {"binary PLY", "4000000000 'face' elements", "more than 36 bytes"}},
        BadFile{"huge_vertices.ply", ply_binary_header("4000000000", "1") + std::string(49, '\0'),
                {"binary PLY", "4000000000 'vertex' elements"}},
        BadFile{"no_properties.ply", "ply\nformat binary_little_endian 1.0\nelement junk 999999999\nend_header\n",
                {"'junk'", "no properties"}},
        BadFile{"type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flaot x\nend_header\n0\n",
                {"line 4", "unknown PLY type 'flaot'"}},
        // Types OpenMesh's binary reader misreads: zeros, garbage, or nothing.
        BadFile{"int_coordinates.ply", typed_ply("int", "uchar", "int"), {"property 'x'", "coordinates", "not 'int'"}},
        BadFile{"ushort_count.ply", typed_ply("float", "ushort", "int"), {"'vertex_indices'", "corner count", "not 'ushort'"}},
        BadFile{"float_indices.ply", typed_ply("float", "uchar", "float"), {"'vertex_indices'", "corner indices", "not 'float'"}},
        // What a message echoes of the file is short and printable.
        BadFile{"long.obj", "v 0 0 " + std::string(100000, 'x') + "\n", {"line 1", "'xxxx", "...' (100000 bytes)"}},
        // Refused as it is read, long before the line's end (issue 15: a one-line 200 MB OBJ).
        BadFile{"long_line.obj", "v 0 0 0\nv " + std::string(std::size_t(5) << 20, '1'),
                {"line 2", "longer than 4194304 bytes", "'v 1111", "not an OBJ mesh"}},
        BadFile{"junk.off", std::string("\x7f" "ELF\x02\x01\x01\n", 8), {"line 1", "'\\x7fELF\\x02\\x01\\x01'"}},
        // Non-finite coordinates and ones Embree would ignore.
        BadFile{"nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", {"line 2", "vertex 1", "non-finite"}},
        BadFile{"inf.off", "OFF\n3 1 0\n0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n", {"line 4", "vertex 1", "non-finite"}},
        BadFile{"overflow.ply", ply_ascii_header + "0 0 0\n1 0 1e39\n0 1 0\n3 0 1 2\n3 0 1 2\n", {"line 11", "vertex 1", "1.8e+18"}},
        BadFile{"nan_bin.ply", binary_ply({{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}}, {{0, 1, 2}}, 1), {"vertex 2", "non-finite"}},
        BadFile{"nan.stl", binary_stl(2, {{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}, {{{0, 0, 0}, {1, 0, 0}, {0, INFINITY, 0}}}}),
                {"facet 1", "non-finite"}},
        BadFile{"huge.obj", "v 0 0 0\nv 1 0 0\nv 0 2e18 0\nf 1 2 3\n", {"line 3", "vertex 2", "1.8e+18"}},
        BadFile{"huge_bin.ply", binary_ply({{0, 0, 0}, {-1e19f, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}, 1), {"vertex 1", "1.8e+18"}},
        BadFile{"huge.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 -3e20 0\nendloop\nendfacet\nendsolid\n",
                {"line 6", "facet 0", "1.8e+18"}},
        // Not the format the extension says.
        BadFile{"header.off", "PFF\n3 1 0\n", {"line 1", "OFF header"}},
        BadFile{"header.ply", "plyx\n", {"line 1", "'ply'"}},
        // Headers OpenMesh reads word by word otherwise than line by line
        // (a fuzzer's find: its reader looped forever on the first).
        BadFile{"words.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\fjunk\nend_header\n",
                {"line 4", "expected 'property TYPE NAME'"}},
        BadFile{"format_later.ply", "ply\ncomment first\nformat ascii 1.0\n", {"line 2", "expected 'format"}},
        BadFile{"count32.ply", "ply\nformat ascii 1.0\nelement vertex 4294967296\n", {"line 3", "more than OpenMesh reads"}},
        BadFile{"obj_info.ply", "ply\nformat ascii 1.0\nobj_info element face 1\n", {"line 3", "'element'"}},
        BadFile{"end_blank.ply", ply_binary_header("3", "1").insert(ply_binary_header("3", "1").size() - 1, " ") +
                                     std::string(64, '\0'),
                {"blanks around 'end_header'"}}),
    [](const ::testing::TestParamInfo<BadFile>& info) {
        std::string name = info.param.name;
        for (char& c : name)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        return name;
    });

TEST_F(MeshIO, OpenMeshSaysNothingOnStderr) {
    // A uchar normal makes OpenMesh's binary reader print "unsupported
    // conversion type to float" straight to std::cerr (and misread the file).
    const std::string body(3 * 13 + 13, '\0');
    const std::string file = write_file(
        "chatter.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nproperty uchar nx\nelement face 1\nproperty list uchar int vertex_indices\n"
                       "end_header\n" + body);
    ::testing::internal::CaptureStderr();
    read_error(file);
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
    std::cerr << "";  // std::cerr works again afterwards
    EXPECT_TRUE(std::cerr.good());
}

TEST_F(MeshIO, MissingFileIsAnError) {
    const std::string e = read_error(path("nothing_here.ply"));
    EXPECT_NE(e.find("nothing_here.ply"), std::string::npos) << e;
    EXPECT_NE(e.find("no such file"), std::string::npos) << e;
}

}  // namespace
