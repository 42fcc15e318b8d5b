// The uniform grid against independent references: the separating-axis test
// against polygon clipping in double, the cell contents against that same
// reference, and every traversal against brute force with the same kernel
// (which must agree exactly: a difference is then a traversal error, never a
// kernel one) and against the double-precision brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <tbb/task_arena.h>

#include "accels/accelerator.h"
#include "accels/grid/grid.h"
#include "accels/grid/triangle_box_overlap.h"
#include "accels/spec.h"
#include "accels/traced.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/random.h"
#include "tests/unit/agreement.h"

namespace raybench {
namespace {

// ---------------------------------------------------------------------------
// Reference for triangle/box overlap: clip the triangle against the six
// half-spaces of the box (Sutherland-Hodgman); they overlap iff something is
// left. Independent of the separating-axis theorem the code under test uses.

std::vector<Vec3d> clip_to_box(std::vector<Vec3d> poly, const AABBT<double>& box) {
    for (int a = 0; a < 3; ++a) {
        for (int side = 0; side < 2; ++side) {
            // Keep points with s * (p[a] - bound) <= 0.
            const double bound = side == 0 ? box.lo[a] : box.hi[a];
            const double s = side == 0 ? -1 : 1;
            std::vector<Vec3d> out;
            for (std::size_t i = 0; i < poly.size(); ++i) {
                const Vec3d& p = poly[i];
                const Vec3d& q = poly[(i + 1) % poly.size()];
                const double dp = s * (p[a] - bound), dq = s * (q[a] - bound);
                if (dp <= 0) out.push_back(p);
                if ((dp < 0 && dq > 0) || (dp > 0 && dq < 0)) out.push_back(p + (q - p) * (dp / (dp - dq)));
            }
            poly = std::move(out);
            if (poly.empty()) return poly;
        }
    }
    return poly;
}

bool clipped_overlap(const Vec3d& a, const Vec3d& b, const Vec3d& c, const AABBT<double>& box) {
    return !clip_to_box({a, b, c}, box).empty();
}

AABBT<double> grown(const AABBT<double>& box, double by) {
    return {box.lo - Vec3d{by, by, by}, box.hi + Vec3d{by, by, by}};
}

Vec3d random_point(Random& rng, double lo, double hi) {
    return {rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi)};
}

TEST(TriangleBoxOverlap, AgreesWithClippingOnRandomCases) {
    Random rng(7);
    const AABBT<double> box{{-1, -1, -1}, {1, 1, 1}};
    int overlapping = 0, separated = 0, separated_by_edge_axis_only = 0;
    for (int i = 0; i < 200000; ++i) {
        // Small and large triangles around the box, so that every kind of
        // separating axis is needed somewhere.
        const double size = rng.uniform() < 0.5 ? 0.6 : 3.0;
        const Vec3d center = random_point(rng, -2.2, 2.2);
        const Vec3d a = center + random_point(rng, -size, size), b = center + random_point(rng, -size, size),
                    c = center + random_point(rng, -size, size);
        const bool got = triangle_box_overlap(a, b, c, box);
        // Decide only where a relative margin of 1e-9 does not matter.
        if (clipped_overlap(a, b, c, grown(box, -1e-9))) {
            EXPECT_TRUE(got) << "case " << i;
            ++overlapping;
        } else if (!clipped_overlap(a, b, c, grown(box, 1e-9))) {
            EXPECT_FALSE(got) << "case " << i;
            ++separated;
            // The bounding boxes overlap and the plane cuts the box: only an
            // edge-cross axis separates them.
            AABBT<double> tb;
            tb.extend(a), tb.extend(b), tb.extend(c);
            const Vec3d n = cross(b - a, c - a);
            const double r = dot(abs(n), Vec3d{1, 1, 1});
            if (!(tb.lo.x > 1 || tb.lo.y > 1 || tb.lo.z > 1 || tb.hi.x < -1 || tb.hi.y < -1 || tb.hi.z < -1) &&
                std::abs(dot(n, a)) <= r)
                ++separated_by_edge_axis_only;
        }
    }
    EXPECT_GT(overlapping, 10000);
    EXPECT_GT(separated, 10000);
    EXPECT_GT(separated_by_edge_axis_only, 100);  // the nine cross-product axes were exercised
}

TEST(TriangleBoxOverlap, SampledTrianglePointsInsideMeanOverlap) {
    Random rng(8);
    const AABBT<double> box{{0, 0, 0}, {1, 2, 0.5}};
    for (int i = 0; i < 2000; ++i) {
        const Vec3d a = random_point(rng, -1.5, 2.5), b = random_point(rng, -1.5, 2.5),
                    c = random_point(rng, -1.5, 2.5);
        bool inside = false;
        for (int s = 0; s < 400 && !inside; ++s) {
            double u = rng.uniform(), v = rng.uniform();
            if (u + v > 1) u = 1 - u, v = 1 - v;
            const Vec3d p = a + (b - a) * u + (c - a) * v;
            inside = p.x >= 0 && p.x <= 1 && p.y >= 0 && p.y <= 2 && p.z >= 0 && p.z <= 0.5;
        }
        if (inside) {
            EXPECT_TRUE(triangle_box_overlap(a, b, c, box)) << "case " << i;
        }
    }
}

TEST(TriangleBoxOverlap, AnalyticTouchingAndSeparatedCases) {
    const AABBT<double> box{{0, 0, 0}, {1, 1, 1}};
    // A vertex exactly on a face, an edge exactly along a box edge, a triangle
    // exactly in a face plane: closed sets touch.
    EXPECT_TRUE(triangle_box_overlap({1, 0.5, 0.5}, {2, 0, 0}, {2, 1, 1}, box));
    EXPECT_TRUE(triangle_box_overlap({0, 0, 1}, {1, 0, 1}, {0, -1, 2}, box));
    EXPECT_TRUE(triangle_box_overlap({-1, -1, 1}, {3, -1, 1}, {-1, 3, 1}, box));
    // The same just outside.
    EXPECT_FALSE(triangle_box_overlap({1.001, 0.5, 0.5}, {2, 0, 0}, {2, 1, 1}, box));
    EXPECT_FALSE(triangle_box_overlap({-1, -1, 1.001}, {3, -1, 1.001}, {-1, 3, 1.001}, box));
    // A large triangle whose plane x + y = 2.1 passes beside the corner (1, 1, *):
    // the bounding boxes overlap; only the triangle normal separates.
    EXPECT_FALSE(triangle_box_overlap({2.1, 0, -5}, {0, 2.1, -5}, {1.05, 1.05, 5}, box));
    EXPECT_TRUE(triangle_box_overlap({1.9, 0, -5}, {0, 1.9, -5}, {0.95, 0.95, 5}, box));
    // A sliver along the box edge direction z, beside the edge x = y = 1 but
    // tilted so its plane cuts the box: separated by e_z x (edge).
    EXPECT_FALSE(triangle_box_overlap({1.2, 0.9, -1}, {0.9, 1.2, -1}, {1.05, 1.05, 3}, box));
    EXPECT_TRUE(triangle_box_overlap({1.0, 0.9, -1}, {0.9, 1.0, -1}, {0.95, 0.95, 3}, box));
}

// ---------------------------------------------------------------------------
// Layout.

TEST(GridLayout, FixedResolutionFollowsTheLongestAxis) {
    const AABB bounds{{0, 0, 0}, {10, 2.5, 0.1}};
    const GridLayout g = grid_layout(bounds, 100, GridParams{.res = 16});
    EXPECT_EQ(g.cells[0], 16u);
    EXPECT_EQ(g.cells[1], 4u);  // 16 * 2.5 / 10 = 4 exactly
    EXPECT_EQ(g.cells[2], 1u);  // 0.16 rounded up
    const GridLayout h = grid_layout(bounds, 100, GridParams{.res = 15});
    EXPECT_EQ(h.cells[1], 4u);  // 3.75 rounded up
}

TEST(GridLayout, AutoGivesAboutLambdaCellsPerTriangle) {
    for (double lambda : {1.0, 4.0, 10.0}) {
        const GridLayout g = grid_layout(AABB{{-1, -2, -3}, {1, 2, 3}}, 10000, GridParams{.res = 0, .lambda = lambda});
        const double cells = double(g.cell_count()), wanted = lambda * 10000;
        EXPECT_GE(cells, wanted) << lambda;  // every axis is rounded up
        EXPECT_LE(cells, wanted * 1.6) << lambda;
        EXPECT_NEAR(double(g.cell_size.x), double(g.cell_size.z), 0.1 * g.cell_size.x);  // near-cubic cells
    }
}

TEST(GridLayout, FlatBoundsGetOneCellAcrossAndSpreadTheRestOverTheArea) {
    const GridLayout flat = grid_layout(AABB{{0, 0, 5}, {4, 1, 5}}, 1000, GridParams{.res = 0, .lambda = 4});
    EXPECT_EQ(flat.cells[2], 1u);
    EXPECT_EQ(flat.cell_size.z, 0.0f);
    const double cells = double(flat.cell_count());
    EXPECT_GE(cells, 4000);
    EXPECT_LE(cells, 4000 * 1.2);
    // Almost flat: thinner than a cell, so also one cell across.
    const GridLayout thin = grid_layout(AABB{{0, 0, 0}, {4, 1, 1e-6f}}, 1000, GridParams{.res = 0, .lambda = 4});
    EXPECT_EQ(thin.cells[2], 1u);
    EXPECT_EQ(thin.cells[0] * thin.cells[1], flat.cells[0] * flat.cells[1]);
    const GridLayout fixed = grid_layout(AABB{{0, 0, 5}, {4, 1, 5}}, 1000, GridParams{.res = 8});
    EXPECT_EQ(fixed.cells, (std::array<std::uint32_t, 3>{8, 2, 1}));
}

TEST(GridLayout, TooManyCellsIsAClearSpecError) {
    const Mesh mesh = generate("sphere", 100, 1, {});
    try {
        make_accelerator("grid:res=4096", mesh);
        FAIL() << "no error";
    } catch (const SpecError& e) {
        EXPECT_NE(std::string(e.what()).find("'res'"), std::string::npos) << e.what();
    }
    try {
        grid_layout(mesh.bounds(), 1000000, GridParams{.res = 0, .lambda = 1000});
        FAIL() << "no error";
    } catch (const SpecError& e) {
        EXPECT_NE(std::string(e.what()).find("'lambda'"), std::string::npos) << e.what();
    }
}

TEST(GridSpec, BadValuesAreRejectedNamingTheKey) {
    for (const char* spec : {"grid:res=0", "grid:res=fine", "grid:lambda=0", "grid:lambda=x", "grid:insert=obb",
                             "grid:kernel=avx", "grid:resolution=4"}) {
        try {
            parse_spec(spec);
            ADD_FAILURE() << spec << " was accepted";
        } catch (const SpecError& e) {
            const std::string text = std::string(spec).substr(5);
            const std::string key = text.substr(0, text.find('='));
            EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
        }
    }
    EXPECT_EQ(parse_spec("grid").canonical(), "grid:res=auto,lambda=4,insert=sat,kernel=mt");
}

// ---------------------------------------------------------------------------
// Cell contents.

AABBT<double> cell_box(const GridLayout& g, std::uint32_t x, std::uint32_t y, std::uint32_t z) {
    const std::uint32_t k[3] = {x, y, z};
    AABBT<double> box;
    for (int a = 0; a < 3; ++a) {
        box.lo[a] = double(g.bounds.lo[a]) + k[a] * double(g.cell_size[a]);
        box.hi[a] = double(g.bounds.lo[a]) + (k[a] + 1) * double(g.cell_size[a]);
    }
    return box;
}

void expect_cells_hold_every_overlapping_triangle(const Mesh& mesh, const GridCells& cells, bool sat) {
    const GridLayout& g = cells.layout;
    std::size_t references = 0;
    std::vector<int> cells_of_triangle(mesh.size(), 0);
    for (std::uint32_t z = 0; z < g.cells[2]; ++z)
        for (std::uint32_t y = 0; y < g.cells[1]; ++y)
            for (std::uint32_t x = 0; x < g.cells[0]; ++x) {
                const std::uint32_t c = g.index(x, y, z);
                const TriangleRange range = cells.cell(c);
                EXPECT_TRUE(std::is_sorted(range.prims, range.prims + range.count));
                references += range.count;
                for (std::uint32_t i = 0; i < range.count; ++i) ++cells_of_triangle[range.prims[i]];
                const AABBT<double> box = cell_box(g, x, y, z);
                for (std::uint32_t t = 0; t < mesh.size(); ++t) {
                    const Triangle tri = mesh.triangle(t);
                    const bool listed = std::binary_search(range.prims, range.prims + range.count, t);
                    if (mesh.is_degenerate(t)) {
                        EXPECT_FALSE(listed);
                        continue;
                    }
                    const Vec3d a(tri.p0), b(tri.p1), cc(tri.p2);
                    // In the cell (closed) by the clipping reference: must be
                    // listed (a missing one is a leak). Clearly outside even
                    // the cell's bounding-box test: must not be.
                    if (clipped_overlap(a, b, cc, box)) {
                        EXPECT_TRUE(listed) << "triangle " << t << " cell " << c;
                    }
                    AABBT<double> tb;
                    tb.extend(a), tb.extend(b), tb.extend(cc);
                    const AABBT<double> far = grown(box, 1e-3 * max_component(Vec3d(g.cell_size)) + 1e-6);
                    const bool bbox_overlaps = !(tb.lo.x > far.hi.x || tb.lo.y > far.hi.y || tb.lo.z > far.hi.z ||
                                                 tb.hi.x < far.lo.x || tb.hi.y < far.lo.y || tb.hi.z < far.lo.z);
                    if (!bbox_overlaps || (sat && !clipped_overlap(a, b, cc, far))) {
                        EXPECT_FALSE(listed) << "triangle " << t << " cell " << c;
                    }
                }
            }
    EXPECT_EQ(references, cells.prims.size());
    for (std::uint32_t t = 0; t < mesh.size(); ++t)
        if (!mesh.is_degenerate(t)) {
            EXPECT_GE(cells_of_triangle[t], 1) << "triangle " << t << " is in no cell";
        }
}

TEST(GridCells, EveryOverlappingTriangleIsInItsCellsAndNoOther) {
    for (const char* name : {"sphere", "soup", "terrain"}) {
        const Mesh mesh = generate(name, 300, 5, {{"degenerate", "0.05"}});
        ASSERT_GT(mesh.degenerate_count(), 0u);
        for (GridInsert insert : {GridInsert::sat, GridInsert::bbox}) {
            SCOPED_TRACE(std::string(name) + (insert == GridInsert::sat ? " sat" : " bbox"));
            const GridCells cells = build_grid_cells(mesh, GridParams{.res = 7, .insert = insert});
            expect_cells_hold_every_overlapping_triangle(mesh, cells, insert == GridInsert::sat);
        }
    }
}

TEST(GridCells, AreTheSameOnOneTwoAndFourThreads) {
    // Many blocks of the parallel pass (1,024 triangles each), and a face
    // repeated across their boundaries, which is copied within a block.
    std::vector<TriangleIndices> repeated(3000, {0, 1, 2});
    for (std::size_t i = 0; i < repeated.size(); i += 700) repeated[i] = {0, 2, 3};
    const Mesh meshes[] = {generate("sphere", 6000, 3, {{"bumps", "0.1"}}),
                           Mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0.3f}, {1, 1, 1}}, repeated)};
    for (const Mesh& mesh : meshes) {
        for (GridInsert insert : {GridInsert::sat, GridInsert::bbox}) {
            std::vector<GridCells> built;
            for (int threads : {1, 2, 4}) {
                tbb::task_arena arena(threads);
                arena.execute([&] { built.push_back(build_grid_cells(mesh, GridParams{.insert = insert})); });
            }
            for (const GridCells& cells : built) {
                EXPECT_EQ(cells.offsets, built[0].offsets);
                EXPECT_EQ(cells.prims, built[0].prims);
                ASSERT_EQ(cells.tris.size(), built[0].tris.size());
                EXPECT_EQ(std::memcmp(cells.tris.data(), built[0].tris.data(), cells.tris.size() * sizeof(Triangle)), 0);
            }
        }
    }
    // And right: the repeated faces' copied cells are each face's own.
    const Mesh& coincident = meshes[1];
    expect_cells_hold_every_overlapping_triangle(coincident, build_grid_cells(coincident, GridParams{.res = 5}), true);
}

TEST(GridCells, LongThinTrianglesAcrossManyCellsAreInExactlyTheirCells) {
    // A sliver's bounding box holds far more cells than it meets: the cells
    // it is tested against are found by halving that box, and none may be lost.
    for (const char* name : {"slivers", "fan"}) {
        SCOPED_TRACE(name);
        const Mesh mesh = generate(name, 120, 9, {});
        const GridCells cells = build_grid_cells(mesh, GridParams{.res = 20, .insert = GridInsert::sat});
        expect_cells_hold_every_overlapping_triangle(mesh, cells, true);
    }
}

TEST(GridCells, TheLeastReferencesBoundNeverExceedsTheCountAndIsItForBbox) {
    for (const char* name : {"sphere", "soup", "slivers", "fan", "terrain"}) {
        const Mesh mesh = generate(name, 300, 4, {});
        for (int res : {3, 17, 40}) {
            for (const GridInsert insert : {GridInsert::sat, GridInsert::bbox}) {
                const GridCells cells = build_grid_cells(mesh, GridParams{.res = res, .insert = insert});
                const double least = least_grid_references(mesh, mesh.hittable_triangles(), cells.layout, insert);
                if (insert == GridInsert::bbox) {
                    EXPECT_EQ(least, double(cells.prims.size())) << name << " res=" << res;
                }
                EXPECT_LE(least, double(cells.prims.size())) << name << " res=" << res;
                EXPECT_GE(least, double(mesh.hittable_triangles().size())) << name;  // at least one cell each
            }
        }
    }
}

void expect_too_many_references(const Mesh& mesh, const GridParams& params) {
    try {
        build_grid_cells(mesh, params);
        FAIL() << "no error";
    } catch (const SpecError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("more than 134217728 triangle references"), std::string::npos) << what;
        EXPECT_NE(what.find("'res'"), std::string::npos) << what;
    }
}

TEST(GridCells, MoreReferencesThanTheLimitIsAClearSpecError) {
    // Coincident triangles in fine cells: references grow as triangles x
    // cells. Their area alone shows it, before any cell is visited.
    const Mesh coincident({{0, 0, 0}, {1, 0, 0}, {0, 1, 0.3f}}, std::vector<TriangleIndices>(200000, {0, 1, 2}));
    expect_too_many_references(coincident, GridParams{.res = 256});
    // Slivers along the diagonal have almost no area, but with insert=bbox
    // each goes into all 256^3 cells of its box: their boxes alone show it.
    const Mesh slivers({{0, 0, 0}, {1, 1, 1}, {1, 1, 0.999f}}, std::vector<TriangleIndices>(1000, {0, 1, 2}));
    expect_too_many_references(slivers, GridParams{.res = 256, .insert = GridInsert::bbox});
}

TEST(GridCells, AutoResolutionCoarsensForCoincidentTrianglesInsteadOfGrowingQuadratically) {
    // Cleary's rule gives 4 cells a triangle: each of these would meet half
    // of them, triangles^2 * 2 references.
    const std::size_t n = 20000;
    const Mesh coincident({{0, 0, 0}, {1, 0, 0}, {0, 1, 0.3f}}, std::vector<TriangleIndices>(n, {0, 1, 2}));
    for (const GridInsert insert : {GridInsert::sat, GridInsert::bbox}) {
        const GridCells cells = build_grid_cells(coincident, GridParams{.res = 0, .insert = insert});
        // The budget bounds the projected-area estimate, which leaves out the
        // cells the edges cross: within twice of it, not 2n^2.
        EXPECT_LE(double(cells.prims.size()), 2 * max_auto_references_per_triangle * double(n));
        EXPECT_GE(cells.prims.size(), n);
        Grid<MollerTrumboreFloat> grid(coincident, GridParams{.res = 0, .insert = insert});
        NoCounter none;
        const Hit hit = grid.closest(Ray{{0.2f, 0.2f, 1}, {0, 0, -1}}, none);
        EXPECT_EQ(hit.prim, 0);  // the first of the coincident triangles
    }
    // A mesh whose triangles spread out keeps Cleary's cells.
    const Mesh sphere = generate("sphere", 2000, 1, {});
    EXPECT_EQ(build_grid_cells(sphere, GridParams{}).layout.cell_count(),
              grid_layout(sphere.bounds(), sphere.size(), GridParams{}).cell_count());
}

TEST(GridCells, SatNeverHoldsMoreReferencesThanBbox) {
    const Mesh mesh = generate("sphere", 5000, 2, {});
    const GridCells sat = build_grid_cells(mesh, GridParams{.res = 32, .insert = GridInsert::sat});
    const GridCells bbox = build_grid_cells(mesh, GridParams{.res = 32, .insert = GridInsert::bbox});
    EXPECT_LT(sat.prims.size(), bbox.prims.size());
    for (std::uint32_t c = 0; c + 1 < sat.offsets.size(); ++c) {
        const TriangleRange s = sat.cell(c), b = bbox.cell(c);
        EXPECT_TRUE(std::includes(b.prims, b.prims + b.count, s.prims, s.prims + s.count)) << "cell " << c;
    }
}

TEST(GridStats, DescribeTheCells) {
    const Mesh mesh = generate("soup", 2000, 3, {{"degenerate", "0.1"}});
    const auto grid = make_accelerator("grid:res=10", mesh);
    const BuildStats& s = grid->stats();
    const auto& cells = dynamic_cast<const Traced<Grid<MollerTrumboreFloat>>&>(*grid).structure().cells();
    EXPECT_EQ(s.nodes, cells.layout.cell_count());
    std::size_t non_empty = 0;
    for (std::uint32_t c = 0; c < s.nodes; ++c) non_empty += cells.cell(c).count > 0;
    EXPECT_EQ(s.leaves, non_empty);
    EXPECT_EQ(s.triangle_references, cells.prims.size());
    EXPECT_GE(s.triangle_references, mesh.size() - mesh.degenerate_count());
    EXPECT_EQ(s.degenerate_triangles, mesh.degenerate_count());
    EXPECT_EQ(s.structure_bytes, (s.nodes + 1 + s.triangle_references) * sizeof(std::uint32_t));
    EXPECT_EQ(s.geometry_bytes, s.triangle_references * sizeof(Triangle));
    EXPECT_EQ(s.max_depth, 0u);
}

// ---------------------------------------------------------------------------
// Traversal against brute force.

/// Rays of every awkward kind over `bounds`: from outside towards the mesh,
/// from inside in random directions, axis-aligned with +0/-0 components,
/// short ones (tmax before most hits), and some with tmin > 0.
std::vector<Ray> test_rays(const AABB& bounds, std::size_t n, std::uint64_t seed) {
    Random rng(seed);
    const Vec3f lo = bounds.lo, hi = bounds.hi, c = bounds.center();
    const float r = std::max(bounds.diagonal(), 1e-3f);
    auto inside = [&] {
        return Vec3f{float(rng.uniform(lo.x, hi.x)), float(rng.uniform(lo.y, hi.y)), float(rng.uniform(lo.z, hi.z))};
    };
    auto direction = [&] { return Vec3f(normalize(Vec3d{rng.normal(), rng.normal(), rng.normal()})); };
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < n; ++i) {
        Ray ray;
        switch (i % 5) {
            case 0: ray.org = c + direction() * r; ray.dir = inside() - ray.org; break;
            case 1: ray.org = inside(); ray.dir = direction(); break;
            case 2: {
                ray.org = inside();
                const int axis = int(rng.next_u64() % 3);
                for (int a = 0; a < 3; ++a)
                    ray.dir[a] = (rng.next_u64() & 1 ? -1.0f : 1.0f) * (a == axis ? float(rng.uniform(0.5, 2)) : 0.0f);
                break;
            }
            case 3:
                ray.org = inside(); ray.dir = direction();
                ray.tmax = float(rng.uniform(0, 0.3)) * r;
                break;
            case 4:
                ray.org = c + direction() * r; ray.dir = inside() - ray.org;
                ray.tmin = float(rng.uniform(0, 1));
                break;
        }
        rays.push_back(ray);
    }
    return rays;
}

std::string hit_text(const Hit& h) {
    return h.found() ? "prim " + std::to_string(h.prim) + " t " + std::to_string(h.t) : "miss";
}

using testing::Answers;
using testing::answers;
using testing::brute_answers;

/// `spec` answers exactly as `brute` (brute force with the same kernel) did.
void expect_same_as_brute(const Mesh& mesh, const std::string& spec, const Answers& brute, std::span<const Ray> rays) {
    SCOPED_TRACE(spec);
    const Answers grid = answers(*make_accelerator(spec, mesh), rays);
    const std::vector<Hit>&got = grid.closest, &expected = brute.closest;
    const std::vector<std::uint8_t>&got_any = grid.any, &expected_any = brute.any;
    int failures = 0;
    for (std::size_t i = 0; i < rays.size() && failures < 5; ++i) {
        const bool same = got[i].prim == expected[i].prim && got[i].t == expected[i].t &&
                          got[i].u == expected[i].u && got[i].v == expected[i].v;
        if (!same || got_any[i] != expected_any[i]) {
            ++failures;
            ADD_FAILURE() << "ray " << i << ": brute " << hit_text(expected[i]) << " any " << int(expected_any[i])
                          << ", grid " << hit_text(got[i]) << " any " << int(got_any[i]);
        }
    }
}

void expect_same_as_brute(const Mesh& mesh, const std::string& spec, const std::string& kernel,
                          std::span<const Ray> rays) {
    expect_same_as_brute(mesh, spec, brute_answers(mesh, rays, kernel), rays);
}

struct Scene {
    std::string name;
    Mesh mesh;
};

std::vector<Scene> scenes() {
    return {
        {"sphere", generate("sphere", 2000, 1, {{"bumps", "0.05"}})},
        {"soup", generate("soup", 1500, 2, {})},
        {"terrain", generate("terrain", 2000, 3, {})},
        {"plane", generate("terrain", 800, 4, {{"height", "0"}})},
    };
}

TEST(GridTraversal, SameKernelAgreesExactlyWithBruteForce) {
    const std::vector<std::string> resolutions = {"res=1", "res=4", "res=16", "res=64", "res=auto,lambda=1",
                                                  "res=auto,lambda=8"};
    for (const Scene& scene : scenes()) {
        SCOPED_TRACE(scene.name);
        const std::vector<Ray> rays = test_rays(scene.mesh.bounds(), 600, 11);
        for (const std::string kernel : {"wt", "mt64", "mt"}) {
            const Answers brute = brute_answers(scene.mesh, rays, kernel);
            for (const std::string& res : resolutions)
                for (const char* insert : {"sat", "bbox"})
                    expect_same_as_brute(scene.mesh, "grid:" + res + ",insert=" + insert + ",kernel=" + kernel,
                                         brute, rays);
        }
    }
}

TEST(GridTraversal, FloatKernelsAgreeWithTheDoubleReference) {
    for (const Scene& scene : scenes()) {
        // Every ray from inside the plane's flat bounds starts on the surface,
        // where a float kernel may put the hit at t = -0.0000001 and miss:
        // a kernel matter, checked against the same kernel above.
        if (scene.name == "plane") continue;
        SCOPED_TRACE(scene.name);
        const std::vector<Ray> rays = test_rays(scene.mesh.bounds(), 3000, 12);
        const Answers reference = brute_answers(scene.mesh, rays, "mt64");
        for (const char* kernel : {"mt", "wt"}) {
            const auto grid = make_accelerator(std::string("grid:res=auto,kernel=") + kernel, scene.mesh);
            const auto diffs = testing::closest_disagreements(answers(*grid, rays).closest, reference.closest);
            testing::expect_only_edge_disagreements(scene.mesh, rays, diffs, 1e-4 * scene.mesh.bounds().diagonal());
        }
    }
}

TEST(GridTraversal, CountsFewerTrianglesThanBruteForce) {
    const Mesh mesh = generate("sphere", 4000, 1, {});
    const std::vector<Ray> rays = test_rays(mesh.bounds(), 500, 13);
    TraversalCounts grid_counts, brute_counts;
    ASSERT_TRUE(make_accelerator("grid:res=auto", mesh)->count(rays, Query::closest, grid_counts));
    ASSERT_TRUE(make_accelerator("brute", mesh)->count(rays, Query::closest, brute_counts));
    EXPECT_EQ(grid_counts.rays, rays.size());
    EXPECT_GT(grid_counts.nodes_per_ray(), 1.0);
    EXPECT_LT(grid_counts.triangles_per_ray(), 0.05 * brute_counts.triangles_per_ray());
}

// ---------------------------------------------------------------------------
// Edge cases.

TEST(GridEdgeCases, EmptyMeshAndOnlyDegenerateTrianglesMissEverything) {
    const Mesh empty;
    const Mesh degenerate({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}}, {{0, 1, 2}, {0, 0, 1}});
    for (const Mesh* mesh : {&empty, &degenerate}) {
        const auto grid = make_accelerator("grid:res=auto", *mesh);
        const std::vector<Ray> rays = {{{-1, 0.5f, 0.5f}, {1, 0, 0}}, {{0.5f, 0.5f, 0.5f}, {0, 0, -1}}};
        std::vector<Hit> hits(rays.size());
        std::vector<std::uint8_t> any(rays.size(), 1);
        grid->intersect(rays, hits);
        grid->occluded(rays, any);
        for (std::size_t i = 0; i < rays.size(); ++i) EXPECT_FALSE(hits[i].found() || any[i]);
        EXPECT_EQ(grid->stats().triangle_references, 0u);
        EXPECT_EQ(grid->stats().degenerate_triangles, mesh->degenerate_count());
    }
}

TEST(GridEdgeCases, OneTriangle) {
    const Mesh mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
    const std::vector<Ray> rays = test_rays(AABB{{-0.5f, -0.5f, -0.5f}, {1.5f, 1.5f, 0.5f}}, 2000, 14);
    for (const char* res : {"res=1", "res=16", "res=auto"})
        expect_same_as_brute(mesh, std::string("grid:") + res + ",kernel=wt", "wt", rays);
    // Closed form: straight down onto (0.25, 0.25).
    const auto grid = make_accelerator("grid:res=16,kernel=mt64", mesh);
    const Ray down{{0.25f, 0.25f, 2}, {0, 0, -1}};
    Hit hit;
    grid->intersect({&down, 1}, {&hit, 1});
    EXPECT_EQ(hit.prim, 0);
    EXPECT_EQ(hit.t, 2.0f);
    EXPECT_EQ(hit.u, 0.25f);
    EXPECT_EQ(hit.v, 0.25f);
}

TEST(GridEdgeCases, PlanarMeshWithRaysAlongAndInsideThePlane) {
    const Mesh mesh = generate("terrain", 800, 4, {{"height", "0"}});
    ASSERT_EQ(mesh.bounds().lo.z, mesh.bounds().hi.z);
    const float z = mesh.bounds().lo.z;
    Random rng(15);
    std::vector<Ray> rays;
    const AABB b = mesh.bounds();
    for (int i = 0; i < 1000; ++i) {
        const Vec3f p{float(rng.uniform(b.lo.x, b.hi.x)), float(rng.uniform(b.lo.y, b.hi.y)), z};
        const float angle = float(rng.uniform(0, 6.283185307179586));
        switch (i % 4) {
            case 0: rays.push_back({p, {std::cos(angle), std::sin(angle), 0}}); break;    // in the plane
            case 1: rays.push_back({p, {std::cos(angle), std::sin(angle), -0.0f}}); break;
            case 2: rays.push_back({p + Vec3f{0, 0, 1}, {std::cos(angle), std::sin(angle), -1}}); break;  // across
            case 3: rays.push_back({p + Vec3f{0, 0, -1}, {0, 0, 1}}); break;  // straight up through it
        }
    }
    for (const char* kernel : {"wt", "mt64", "mt"})
        for (const char* res : {"res=8", "res=auto"})
            expect_same_as_brute(mesh, std::string("grid:") + res + ",kernel=" + kernel, kernel, rays);
    // Straight up through the plane always hits it (the mesh covers its bounds).
    const auto grid = make_accelerator("grid:res=auto,kernel=wt", mesh);
    std::vector<Hit> hits(rays.size());
    grid->intersect(rays, hits);
    for (std::size_t i = 3; i < rays.size(); i += 4) {
        EXPECT_TRUE(hits[i].found()) << "ray " << i;
        EXPECT_NEAR(hits[i].t, 1.0f, 1e-6f) << "ray " << i;
    }
}

TEST(GridEdgeCases, TmaxBeforeTheFirstHitMisses) {
    const Mesh mesh = generate("sphere", 2000, 1, {});
    // Watertight: its t is computed in float, so tmax = t is exactly the
    // inclusive end (mt64 compares its double t with the float tmax).
    const auto grid = make_accelerator("grid:res=auto,kernel=wt", mesh);
    Random rng(16);
    for (int i = 0; i < 500; ++i) {
        const Vec3f dir(normalize(Vec3d{rng.normal(), rng.normal(), rng.normal()}));
        Ray ray{{0, 0, 0}, dir};  // from the centre: always hits the sphere near t = 1
        Hit full;
        grid->intersect({&ray, 1}, {&full, 1});
        ASSERT_TRUE(full.found());
        ray.tmax = full.t * 0.999f;
        Hit cut;
        std::uint8_t any = 1;
        grid->intersect({&ray, 1}, {&cut, 1});
        grid->occluded({&ray, 1}, {&any, 1});
        EXPECT_FALSE(cut.found());
        EXPECT_FALSE(any);
        ray.tmax = full.t;  // inclusive
        grid->intersect({&ray, 1}, {&cut, 1});
        EXPECT_EQ(cut.prim, full.prim);
    }
}

TEST(GridEdgeCases, OriginsExactlyOnCellBoundariesAndAxisAlignedRays) {
    const Mesh mesh = generate("soup", 1500, 6, {});
    for (const char* res : {"res=4", "res=16"}) {
        const auto grid = make_accelerator(std::string("grid:") + res + ",kernel=wt", mesh);
        const GridLayout& g = dynamic_cast<const Traced<Grid<Watertight>>&>(*grid).structure().cells().layout;
        Random rng(17);
        std::vector<Ray> rays;
        for (int i = 0; i < 1500; ++i) {
            Vec3f org;
            for (int a = 0; a < 3; ++a)  // on a cell boundary (the grid's faces included) along every axis
                org[a] = g.bounds.lo[a] + float(rng.next_u64() % (g.cells[a] + 1)) * g.cell_size[a];
            Vec3f dir;
            if (i % 2) {
                dir = Vec3f(normalize(Vec3d{rng.normal(), rng.normal(), rng.normal()}));
            } else {
                const int axis = int(rng.next_u64() % 3);
                for (int a = 0; a < 3; ++a) dir[a] = (rng.next_u64() & 1 ? -1.0f : 1.0f) * (a == axis ? 1.0f : 0.0f);
            }
            rays.push_back({org, dir});
        }
        expect_same_as_brute(mesh, std::string("grid:") + res + ",kernel=wt", "wt", rays);
        expect_same_as_brute(mesh, std::string("grid:") + res + ",kernel=mt64", "mt64", rays);
    }
}

TEST(GridEdgeCases, WallsWithinRoundingOfCellBoundariesAreNeverMissed) {
    // Walls x = const at every cell boundary the traversal computes in float
    // and at the floats a few ulps either side: each such wall touches two
    // cells within rounding, and a cell that leaves it out leaks rays.
    const AABB bounds{{0.1f, 0, 0}, {0.9f, 1, 1}};
    for (long res : {7L, 13L}) {
        const GridLayout g = grid_layout(bounds, 1, GridParams{.res = res});
        std::vector<Vec3f> v;
        std::vector<TriangleIndices> t;
        auto wall = [&](float x) {
            const auto i = std::uint32_t(v.size());
            v.insert(v.end(), {{x, 0, 0}, {x, 1, 0}, {x, 1, 1}, {x, 0, 1}});
            t.push_back({i, i + 1, i + 2});
            t.push_back({i, i + 2, i + 3});
        };
        wall(bounds.lo.x), wall(bounds.hi.x);
        for (std::uint32_t k = 1; k < g.cells[0]; ++k) {
            float x = bounds.lo.x + float(k) * g.cell_size.x;
            for (int ulps = 0; ulps < 3; ++ulps) x = std::nextafter(x, 0.0f);
            for (int ulps = -3; ulps <= 3; ++ulps, x = std::nextafter(x, 1.0f))
                if (ulps % 3 == 0 || res == 7) wall(x);
        }
        const Mesh mesh(v, t);
        Random rng{std::uint64_t(res)};
        std::vector<Ray> rays;
        for (int i = 0; i < 2000; ++i) {
            const Vec3f org{float(rng.uniform(0.1, 0.9)), float(rng.uniform()), float(rng.uniform())};
            const float dx = rng.next_u64() & 1 ? 1.0f : -1.0f;
            const Vec3f dir = i % 2 ? Vec3f{dx, 0, 0}
                                    : Vec3f{dx, float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.3, 0.3))};
            rays.push_back({org, dir});
        }
        const std::string spec = "grid:res=" + std::to_string(res);
        expect_same_as_brute(mesh, spec + ",kernel=wt", "wt", rays);
        expect_same_as_brute(mesh, spec + ",kernel=mt64", "mt64", rays);
    }
}

TEST(GridEdgeCases, HitInALaterCellOfALongSliverIsNotReportedEarly) {
    // Triangle 0: a long, almost horizontal sliver through the whole grid,
    // y = 5 + 0.001 x. Triangle 1: a small wall at x = 3.5. A ray along +x at
    // y = 5.005 meets the sliver's cells from x = 0 on but crosses it at x = 5,
    // beyond the wall: stopping at the first cell that reports a hit gives the
    // sliver instead of the wall.
    const std::vector<Vec3f> v = {{0, 5, -1},   {10, 5.01f, -1}, {0, 5, 21},  // sliver, across the grid
                                  {3.5f, 4, 4}, {3.5f, 7, 4},    {3.5f, 5, 7}};  // wall
    const Mesh mesh(v, {{0, 1, 2}, {3, 4, 5}});
    const Ray ray{{0, 5.005f, 5}, {1, 0, 0}};
    for (const char* spec : {"grid:res=10,kernel=mt64", "grid:res=64,kernel=wt", "grid:res=auto,kernel=mt"}) {
        const auto grid = make_accelerator(spec, mesh);
        Hit hit;
        grid->intersect({&ray, 1}, {&hit, 1});
        EXPECT_EQ(hit.prim, 1) << spec;
        EXPECT_FLOAT_EQ(hit.t, 3.5f) << spec;
    }
    // Without the wall the sliver is the answer, at the closed-form t.
    const Mesh sliver_only(v, {{0, 1, 2}});
    for (const char* spec : {"grid:res=10,kernel=mt64", "grid:res=64,kernel=wt"}) {
        Hit hit;
        make_accelerator(spec, sliver_only)->intersect({&ray, 1}, {&hit, 1});
        EXPECT_EQ(hit.prim, 0) << spec;
        EXPECT_NEAR(hit.t, 5.0f, 1e-3f) << spec;
    }
}

}  // namespace
}  // namespace raybench
