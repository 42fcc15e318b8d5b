// The dataset catalogue: each generator's count, determinism, topology and
// the geometric property its name promises, recomputed here in double from
// the float mesh; and simplification, checked for count, closedness and
// closeness to the original surface.
#include <gtest/gtest.h>

#include "tests/unit/test_support.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <tuple>
#include <utility>

#include "datasets_gen/generators/generator.h"
#include "datasets_gen/simplify.h"

namespace raybench {
namespace {

using Params = std::map<std::string, std::string>;
using testing::error_of;
using testing::same_mesh;

const std::vector<std::string> catalogue = {"torus", "teapot-stadium", "clusters", "slivers", "city",
                                            "menger", "fan",            "plane",    "coplanar"};

Vec3d at(const Mesh& mesh, std::uint32_t v) { return Vec3d(mesh.vertices()[v]); }
Vec3d normal_of(const Mesh& mesh, std::size_t i) {
    const TriangleIndices& t = mesh.indices()[i];
    return cross(at(mesh, t[1]) - at(mesh, t[0]), at(mesh, t[2]) - at(mesh, t[0]));
}


using Edge = std::pair<std::uint32_t, std::uint32_t>;

std::map<Edge, int> directed_edges(const Mesh& mesh, const std::vector<std::size_t>& triangles) {
    std::map<Edge, int> directed;
    for (std::size_t i : triangles) {
        const TriangleIndices& t = mesh.indices()[i];
        for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
    }
    return directed;
}

// Every directed edge used once and its reverse present: each undirected edge
// borders exactly two faces, wound oppositely.
bool is_closed_oriented(const std::map<Edge, int>& directed) {
    for (const auto& [edge, uses] : directed)
        if (uses != 1 || !directed.count({edge.second, edge.first})) return false;
    return true;
}

std::vector<std::size_t> all_triangles(const Mesh& mesh) {
    std::vector<std::size_t> ids(mesh.size());
    std::iota(ids.begin(), ids.end(), 0);
    return ids;
}

// Connected parts, as lists of triangles, by union-find over shared vertices.
std::vector<std::vector<std::size_t>> parts(const Mesh& mesh) {
    std::vector<std::uint32_t> parent(mesh.vertices().size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto find = [&](std::uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (const TriangleIndices& t : mesh.indices())
        for (int e = 1; e < 3; ++e) parent[find(t[e])] = find(t[0]);
    std::map<std::uint32_t, std::vector<std::size_t>> by_root;
    for (std::size_t i = 0; i < mesh.size(); ++i) by_root[find(mesh.indices()[i][0])].push_back(i);
    std::vector<std::vector<std::size_t>> out;
    for (auto& [root, ids] : by_root) out.push_back(std::move(ids));
    return out;
}

// V - E + F over the vertices the triangles use.
long euler_characteristic(const Mesh& mesh) {
    std::set<std::uint32_t> vertices;
    std::set<Edge> edges;
    for (const TriangleIndices& t : mesh.indices())
        for (int e = 0; e < 3; ++e) {
            vertices.insert(t[e]);
            edges.insert(std::minmax(t[e], t[(e + 1) % 3]));
        }
    return long(vertices.size()) - long(edges.size()) + long(mesh.size());
}

TEST(Catalogue, EveryGeneratorIsListedWithWhetherItIsClosed) {
    const std::set<std::string> closed = {"torus", "teapot-stadium", "menger"};
    for (const std::string& name : catalogue) {
        const auto& registry = generator_registry();
        const auto info = std::find_if(registry.begin(), registry.end(), [&](const auto& g) { return g.name == name; });
        ASSERT_NE(info, registry.end()) << name;
        EXPECT_EQ(info->closed, closed.count(name) == 1) << name;
    }
}

TEST(Catalogue, ReachesTheCountWithinTenPercent) {
    for (const std::string& name : catalogue)
        for (std::size_t tris : {1000, 10000, 100000}) {
            const Mesh mesh = generate(name, tris, 1, {});
            EXPECT_NEAR(double(mesh.size()), double(tris), 0.1 * double(tris)) << name << " --tris " << tris;
            EXPECT_EQ(mesh.degenerate_count(), 0u) << name << " --tris " << tris;
        }
    for (const std::string name : {"fan", "plane"}) {
        const Mesh mesh = generate(name, 1'000'000, 1, {});
        EXPECT_NEAR(double(mesh.size()), 1e6, 1e5) << name;
        EXPECT_EQ(mesh.degenerate_count(), 0u) << name;
    }
}

TEST(Catalogue, SameSeedSameMeshOtherSeedOtherMesh) {
    for (const std::string& name : catalogue) {
        const Mesh a = generate(name, 3000, 5, {}), b = generate(name, 3000, 5, {}), c = generate(name, 3000, 6, {});
        EXPECT_TRUE(same_mesh(a, b)) << name;
        EXPECT_FALSE(same_mesh(a, c)) << name;
    }
}

TEST(Catalogue, ClosedGeneratorsAreClosedOrientedManifolds) {
    for (const GeneratorInfo& g : generator_registry()) {
        if (!g.closed) continue;
        for (std::size_t tris : {1000, 20000}) {
            const Mesh mesh = generate(g.name, tris, 3, {});
            EXPECT_TRUE(is_closed_oriented(directed_edges(mesh, all_triangles(mesh)))) << g.name << " " << tris;
        }
    }
}

TEST(Torus, LiesOnItsTubeWithGenusOneAndTheRightVolume) {
    const double major = 2.0, minor = 0.5;
    const Mesh mesh = generate("torus", 20000, 2, {{"major", "2"}, {"minor", "0.5"}});
    for (const Vec3f& v : mesh.vertices()) {
        const Vec3d p(v);
        ASSERT_NEAR(std::hypot(std::hypot(p.x, p.y) - major, p.z), minor, 1e-6);
    }
    EXPECT_EQ(euler_characteristic(mesh), 0);  // 2 - 2g with g = 1
    // Divergence theorem; an inscribed polyhedron has a little less than
    // Pappus' 2 pi^2 R r^2, and the outward winding makes it positive.
    double six_volume = 0;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Triangle t = mesh.triangle(i);
        six_volume += dot(Vec3d(t.p0), cross(Vec3d(t.p1), Vec3d(t.p2)));
    }
    const double pappus = 2 * std::numbers::pi * std::numbers::pi * major * minor * minor;
    EXPECT_LT(six_volume / 6, pappus);
    EXPECT_GT(six_volume / 6, 0.99 * pappus);
}

TEST(TeapotStadium, ATinyDenseModelInAHugeCoarseRoom) {
    const Mesh mesh = generate("teapot-stadium", 20000, 4, {});
    const auto pieces = parts(mesh);
    ASSERT_EQ(pieces.size(), 2u);
    const auto bounds_of = [&](const std::vector<std::size_t>& ids) {
        AABBT<double> b;
        for (std::size_t i : ids)
            for (std::uint32_t v : mesh.indices()[i]) b.extend(at(mesh, v));
        return b;
    };
    const auto& model = pieces[0].size() > pieces[1].size() ? pieces[0] : pieces[1];
    const auto& room = pieces[0].size() > pieces[1].size() ? pieces[1] : pieces[0];
    EXPECT_LT(max_component(bounds_of(model).extent()), max_component(bounds_of(room).extent()) / 100);
    EXPECT_GT(model.size(), 9 * room.size());
    EXPECT_LE(room.size(), 500u);
    for (const auto* piece : {&model, &room}) EXPECT_TRUE(is_closed_oriented(directed_edges(mesh, *piece)));
}

TEST(Clusters, OneClusterHasTheGivenSpreadAndManyAreFarFromUniform) {
    const double spread = 0.02;
    const Mesh one = generate("clusters", 20000, 6, {{"clusters", "1"}, {"spread", "0.02"}});
    Vec3d mean{}, squares{};
    for (std::size_t i = 0; i < one.size(); ++i) {
        const Vec3d c(one.triangle(i).centroid());
        mean += c * (1.0 / double(one.size()));
        squares += c * c * (1.0 / double(one.size()));
    }
    // Centroid = centre + spread * N(0, 1) + the vertices' spread, which adds
    // variance (0.1 spread)^2 / 36 per axis: negligible at 5%.
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(std::sqrt(squares[a] - mean[a] * mean[a]), spread, 0.05 * spread);

    // Eight clusters in a 16^3 histogram of centroids: a uniform scene would
    // put about twice the mean in its fullest cell.
    const Mesh many = generate("clusters", 20000, 6, {});
    std::map<std::tuple<int, int, int>, int> cells;
    for (std::size_t i = 0; i < many.size(); ++i) {
        const Vec3d c(many.triangle(i).centroid());
        const auto cell = [](double x) { return int(std::floor((x + 1) * 8)); };
        ++cells[{cell(c.x), cell(c.y), cell(c.z)}];
    }
    int fullest = 0;
    for (const auto& [cell, n] : cells) fullest = std::max(fullest, n);
    EXPECT_GT(fullest, 100 * double(many.size()) / (16 * 16 * 16));
}

TEST(Slivers, SpanTheSceneAtTheGivenAspect) {
    const double aspect = 500;
    const Mesh mesh = generate("slivers", 5000, 7, {{"aspect", "500"}});
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Triangle t = mesh.triangle(i);
        const Vec3d extent = Vec3d(t.bounds().hi) - Vec3d(t.bounds().lo);
        ASSERT_EQ(max_component(extent), 2.0) << "triangle " << i << " does not span the cube";
        // Longest edge over the height onto it (2 area / edge).
        const Vec3d e[3] = {Vec3d(t.p1) - Vec3d(t.p0), Vec3d(t.p2) - Vec3d(t.p1), Vec3d(t.p0) - Vec3d(t.p2)};
        const double longest = std::max({length(e[0]), length(e[1]), length(e[2])});
        const double height = length(cross(e[0], e[2])) / longest;
        ASSERT_NEAR(longest / height, aspect, 1e-3 * aspect) << "triangle " << i;
    }
}

TEST(City, AxisAlignedClosedBoxesOnAFlatGround) {
    const Mesh mesh = generate("city", 20000, 8, {{"height", "0.5"}});
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Vec3d n = normal_of(mesh, i);
        ASSERT_EQ((n.x != 0) + (n.y != 0) + (n.z != 0), 1) << "triangle " << i << " is not axis-aligned";
    }
    int open = 0;
    for (const auto& piece : parts(mesh)) {
        if (is_closed_oriented(directed_edges(mesh, piece))) {
            EXPECT_EQ(piece.size(), 12u);
            continue;
        }
        ++open;  // the ground: flat at z = 0, facing up
        for (std::size_t i : piece) {
            for (std::uint32_t v : mesh.indices()[i]) ASSERT_EQ(mesh.vertices()[v].z, 0.0f);
            ASSERT_GT(normal_of(mesh, i).z, 0);
        }
    }
    EXPECT_EQ(open, 1);
    EXPECT_GT(mesh.bounds().hi.z, 0.25f);
    EXPECT_LE(mesh.bounds().hi.z, 0.5f);
}

// The level-L sponge as a set of cells, built by its definition: keep the 20
// of 27 sub-cubes that are not a face centre or the centre, recursively.
std::set<std::tuple<int, int, int>> sponge_cells(int level) {
    std::set<std::tuple<int, int, int>> cells = {{0, 0, 0}};
    for (int l = 0; l < level; ++l) {
        std::set<std::tuple<int, int, int>> next;
        for (const auto& [x, y, z] : cells)
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    for (int k = 0; k < 3; ++k)
                        if ((i == 1) + (j == 1) + (k == 1) < 2) next.insert({3 * x + i, 3 * y + j, 3 * z + k});
        cells = std::move(next);
    }
    return cells;
}

// The Euler characteristic of the solid, as a cubical complex: corners minus
// edges plus faces minus cubes of the closed cells (each element once, keyed
// by twice its centre on the half-integer lattice).
long solid_euler_characteristic(const std::set<std::tuple<int, int, int>>& cells) {
    std::set<std::tuple<int, int, int>> elements[4];  // by dimension
    for (const auto& [x, y, z] : cells)
        for (int i = 0; i <= 2; ++i)
            for (int j = 0; j <= 2; ++j)
                for (int k = 0; k <= 2; ++k)
                    elements[(i == 1) + (j == 1) + (k == 1)].insert({2 * x + i, 2 * y + j, 2 * z + k});
    return long(elements[0].size()) - long(elements[1].size()) + long(elements[2].size()) - long(elements[3].size());
}

TEST(Menger, ItsSurfaceHasTheSpongesEulerCharacteristic) {
    // A count equal to level L's plain surface (2 triangles per exposed cell
    // face) gives level L. The boundary of a solid has twice its Euler
    // characteristic: 2 for the cube, -8 for level 1 (genus 5).
    EXPECT_EQ(solid_euler_characteristic(sponge_cells(1)), -4);
    for (const auto& [tris, level] : std::vector<std::pair<std::size_t, int>>{{12, 0}, {144, 1}, {2112, 2}, {36096, 3}}) {
        const Mesh mesh = generate("menger", tris, 1, {});
        SCOPED_TRACE(level);
        EXPECT_EQ(mesh.size(), tris);
        EXPECT_TRUE(is_closed_oriented(directed_edges(mesh, all_triangles(mesh))));
        EXPECT_EQ(euler_characteristic(mesh), 2 * solid_euler_characteristic(sponge_cells(level)));
        for (std::size_t i = 0; i < mesh.size(); ++i) {
            const Vec3d n = normal_of(mesh, i);
            ASSERT_EQ((n.x != 0) + (n.y != 0) + (n.z != 0), 1) << "triangle " << i;
        }
    }
    // Subdividing the faces keeps the topology.
    const Mesh fine = generate("menger", 10000, 1, {});
    EXPECT_TRUE(is_closed_oriented(directed_edges(fine, all_triangles(fine))));
}

TEST(Fan, OneVertexSharedByAllTrianglesTilingTheDisc) {
    const Mesh mesh = generate("fan", 3000, 9, {});
    const std::uint32_t apex = mesh.indices()[0][0];
    double area = 0;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const TriangleIndices& t = mesh.indices()[i];
        ASSERT_TRUE(t[0] == apex || t[1] == apex || t[2] == apex) << "triangle " << i;
        const Vec3d n = normal_of(mesh, i);
        ASSERT_GT(n.z, 0) << "triangle " << i;
        area += n.z / 2;
    }
    // Counter-clockwise triangles that overlap nowhere and leave no gap make
    // up the inscribed polygon: just under the unit disc's pi.
    EXPECT_LT(area, std::numbers::pi);
    EXPECT_GT(area, 0.999 * std::numbers::pi);
    const Mesh cone = generate("fan", 100, 9, {{"height", "2"}});
    EXPECT_EQ(cone.bounds().hi.z, 2.0f);
}

TEST(Plane, AFlatSharedEdgeTilingOfTheSquare) {
    const Mesh mesh = generate("plane", 5000, 10, {});
    for (const Vec3f& v : mesh.vertices()) ASSERT_EQ(v.z, 0.0f);
    double area = 0;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Vec3d n = normal_of(mesh, i);
        ASSERT_GT(n.z, 0) << "triangle " << i << " flipped";
        area += n.z / 2;
    }
    EXPECT_NEAR(area, 4.0, 1e-9);  // no gap, no overlap: exactly the square
    // Every edge is on one triangle (the border) or on two, wound oppositely.
    const auto directed = directed_edges(mesh, all_triangles(mesh));
    std::size_t border = 0;
    for (const auto& [edge, uses] : directed) {
        ASSERT_EQ(uses, 1);
        if (!directed.count({edge.second, edge.first})) {
            ++border;
            const Vec3d a = at(mesh, edge.first), b = at(mesh, edge.second);
            ASSERT_TRUE((std::abs(a.x) == 1 && a.x == b.x) || (std::abs(a.y) == 1 && a.y == b.y));
        }
    }
    EXPECT_LT(border, directed.size() / 10);
}

TEST(Coplanar, DuplicatedAndShiftedWithinOnePlane) {
    const Mesh mesh = generate("coplanar", 4000, 11, {{"copies", "4"}});
    for (const Vec3f& v : mesh.vertices()) ASSERT_EQ(v.z, 0.0f);
    // Each group of four holds one exact duplicate pair; the shifted copies
    // overlap their base (each is shifted by less than its inradius).
    std::map<std::array<float, 6>, int> by_corners;
    for (std::size_t i = 0; i < mesh.size(); ++i) {
        const Triangle t = mesh.triangle(i);
        ++by_corners[{t.p0.x, t.p0.y, t.p1.x, t.p1.y, t.p2.x, t.p2.y}];
    }
    std::size_t duplicated = 0;
    for (const auto& [corners, n] : by_corners) duplicated += n >= 2 ? std::size_t(n) : 0;
    EXPECT_GE(duplicated, mesh.size() / 2);
    for (std::size_t g = 0; g + 3 < mesh.size(); g += 4) {
        const Vec3d base = Vec3d(mesh.triangle(g).centroid()), shifted = Vec3d(mesh.triangle(g + 3).centroid());
        const Triangle t = mesh.triangle(g);
        const double inradius = length(cross(Vec3d(t.p1) - Vec3d(t.p0), Vec3d(t.p2) - Vec3d(t.p0))) /
                                (length(Vec3d(t.p1) - Vec3d(t.p0)) + length(Vec3d(t.p2) - Vec3d(t.p1)) +
                                 length(Vec3d(t.p0) - Vec3d(t.p2)));
        ASSERT_LT(length(shifted - base), inradius) << "group " << g / 4;
    }
}

TEST(Catalogue, BadParametersNameTheProblem) {
    const std::string ring = error_of<GeneratorError>([] { generate("torus", 100, 1, {{"minor", "2"}}); });
    EXPECT_NE(ring.find("minor=2"), std::string::npos) << ring;
    EXPECT_NE(ring.find("major=1"), std::string::npos) << ring;
    struct BadParameter {
        std::string generator, key, value;
    };
    for (const BadParameter& bad : std::vector<BadParameter>{
             {"clusters", "clusters", "0"}, {"clusters", "spread", "-1"}, {"slivers", "aspect", "0.5"},
             {"coplanar", "copies", "100"}, {"plane", "jitter", "0.5"}, {"teapot-stadium", "room", "x"}}) {
        const std::string message =
            error_of<GeneratorError>([&] { generate(bad.generator, 100, 1, {{bad.key, bad.value}}); });
        EXPECT_NE(message.find(bad.generator), std::string::npos) << message;
        EXPECT_NE(message.find("bad value '" + bad.value + "' for '" + bad.key + "'"), std::string::npos) << message;
    }
    const std::string unknown = error_of<GeneratorError>([] { generate("menger", 100, 1, {{"level", "2"}}); });
    EXPECT_NE(unknown.find("level"), std::string::npos) << unknown;
    EXPECT_NE(unknown.find("scale"), std::string::npos) << unknown;
}

TEST(Simplify, KeepsClosedMeshesClosedAtTheRatio) {
    for (const auto& [name, set] : std::vector<std::pair<std::string, Params>>{
             {"sphere", {{"bumps", "0.1"}}}, {"torus", {}}, {"menger", {}}}) {
        const Mesh mesh = generate(name, 2000, 1, set);
        for (double ratio : {0.5, 0.1}) {
            const Mesh coarse = simplify(mesh, ratio);
            SCOPED_TRACE(name + " ratio " + std::to_string(ratio));
            EXPECT_NEAR(double(coarse.size()), ratio * double(mesh.size()), 0.05 * ratio * double(mesh.size()));
            EXPECT_TRUE(is_closed_oriented(directed_edges(coarse, all_triangles(coarse))));
            EXPECT_EQ(euler_characteristic(coarse), euler_characteristic(mesh));
        }
    }
}

TEST(Simplify, StaysNearTheSurface) {
    const Mesh sphere = generate("sphere", 5000, 1, {{"radius", "3"}});
    const Mesh coarse = simplify(sphere, 0.2);
    for (const Vec3f& v : coarse.vertices()) ASSERT_NEAR(length(Vec3d(v)), 3.0, 0.03 * 3.0);
}

TEST(Simplify, RatioOneIsTheIdentity) {
    const Mesh mesh = generate("coplanar", 300, 1, {});  // not even manifold: untouched
    EXPECT_TRUE(same_mesh(simplify(mesh, 1.0), mesh));
}

TEST(Simplify, RejectsBadRatiosAndNamesRefusedFaces) {
    const Mesh sphere = generate("sphere", 500, 1, {});
    for (double ratio : {0.0, -0.5, 1.5, double(NAN)}) {
        const std::string message = error_of<SimplifyError>([&] { simplify(sphere, ratio); });
        EXPECT_NE(message.find("ratio"), std::string::npos) << message;
    }
    // A fin: three triangles on the edge 0-1; the half-edge mesh refuses the third.
    const Mesh fin({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}}, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
    const std::string refused = error_of<SimplifyError>([&] { simplify(fin, 0.5); });
    EXPECT_NE(refused.find("triangle 2"), std::string::npos) << refused;
    const Mesh flat({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}, {0, 1, 1}});
    EXPECT_NE(error_of<SimplifyError>([&] { simplify(flat, 0.5); }).find("no triangles of non-zero area"),
              std::string::npos);
}

TEST(Simplify, LeavesOutZeroAreaTrianglesAndDecimatesTheRest) {
    // The generators' own degenerate= meshes: a closed sphere plus zero-area
    // triangles with repeated or collinear corners, which the half-edge mesh
    // refuses; the ratio applies to the triangles of non-zero area.
    const Mesh mesh = generate("sphere", 4000, 1, {{"degenerate", "0.1"}});
    ASSERT_GT(mesh.degenerate_count(), 300u);
    const Mesh coarse = simplify(mesh, 0.25);
    const double target = 0.25 * double(mesh.size() - mesh.degenerate_count());
    EXPECT_NEAR(double(coarse.size()), target, 0.05 * target);
    EXPECT_EQ(coarse.degenerate_count(), 0u);
    EXPECT_TRUE(is_closed_oriented(directed_edges(coarse, all_triangles(coarse))));
}

}  // namespace
}  // namespace raybench
