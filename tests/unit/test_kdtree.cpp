// kd-trees: every split and kernel against brute force, the median and
// median-of-medians trees against each other, the binned SAH against the exact
// sweep, the parallel builds against the serial one, the BFPRT selection
// against sorting, and the traversal's edge cases (zero direction components,
// origins on split planes, flat scenes, short rays).
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "accels/core/in_flight.h"
#include "accels/kdtree/kdtree.h"
#include "accels/kdtree/median_of_medians.h"
#include "accels/traced.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/random.h"
#include "tests/unit/agreement.h"

using namespace raybench;
using namespace raybench::testing;

namespace {

const char* const splits[] = {"spatial", "median", "mom", "sah", "sah-binned"};
const char* const kernels[] = {"mt", "wt", "mt64"};

std::string kd_spec(const std::string& split, const std::string& kernel = "mt64") {
    return "kdtree:split=" + split + ",kernel=" + kernel;
}

/// Rays from anywhere in (and around) the mesh's box: half of them aimed at a
/// random point of a random triangle, so most hit, and half in random
/// directions. Many start inside the box.
std::vector<Ray> test_rays(const Mesh& mesh, std::size_t count, std::uint64_t seed) {
    Random rng(seed);
    const AABB b = mesh.bounds();
    const Vec3f e = b.extent();
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < count; ++i) {
        const Vec3f o{float(rng.uniform(b.lo.x - 0.2 * e.x, b.hi.x + 0.2 * e.x)),
                      float(rng.uniform(b.lo.y - 0.2 * e.y, b.hi.y + 0.2 * e.y)),
                      float(rng.uniform(b.lo.z - 0.2 * e.z, b.hi.z + 0.2 * e.z))};
        Vec3f d;
        if (i % 2 == 0 && !mesh.empty()) {
            const Triangle t = mesh.triangle(rng.next_u64() % mesh.size());
            double u = rng.uniform(), v = rng.uniform();
            if (u + v > 1) u = 1 - u, v = 1 - v;
            d = t.p0 + (t.p1 - t.p0) * float(u) + (t.p2 - t.p0) * float(v) - o;
        } else {
            d = Vec3f{float(rng.normal()), float(rng.normal()), float(rng.normal())};
        }
        rays.push_back({o, d});
    }
    return rays;
}

/// Whether brute force's hit is one no spatial subdivision can reproduce: the
/// ray runs parallel to an axis plane that the hit triangle does not reach
/// (possible in rounding when the gap is below the kernel's precision, as on
/// a sphere's equator at z ~ 1e-17), so every cell the ray crosses excludes it.
bool kernel_hit_off_the_triangle(const Mesh& mesh, const Ray& ray, const Hit& hit) {
    if (!hit.found()) return false;
    const AABB b = mesh.triangle(std::size_t(hit.prim)).bounds();
    for (int a = 0; a < 3; ++a)
        if (ray.dir[a] == 0 && (ray.org[a] < b.lo[a] || ray.org[a] > b.hi[a])) return true;
    return false;
}

/// `tree` (the kd-tree `what` with one kernel) answers as `brute` (brute force
/// with the same kernel) did on `rays`: the same triangle at the same t, so
/// any difference is the traversal's.
void expect_same_as_brute(const Mesh& mesh, std::span<const Ray> rays, const Answers& tree, const Answers& brute,
                          const std::string& what) {
    int reported = 0;
    std::size_t off_the_triangle = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const Hit &expected = brute.closest[i], &got = tree.closest[i];
        if (kernel_hit_off_the_triangle(mesh, rays[i], expected)) {
            ++off_the_triangle;
            continue;
        }
        const bool same = got.prim == expected.prim && (!got.found() || got.t == expected.t) &&
                          tree.any[i] == brute.any[i];
        if (!same && reported++ < 5)
            ADD_FAILURE() << what << " ray " << i << ": brute prim " << expected.prim << " t " << expected.t
                          << " any " << int(brute.any[i]) << ", kd-tree prim " << got.prim << " t " << got.t
                          << " any " << int(tree.any[i]);
    }
    EXPECT_LE(off_the_triangle, rays.size() / 50) << what;
}

/// Every split with every kernel against brute force with that kernel, which
/// is traced once per kernel (it costs more than all the trees).
void expect_every_split_same_as_brute(const Mesh& mesh, std::span<const Ray> rays) {
    for (const char* kernel : kernels) {
        const Answers brute = brute_answers(mesh, rays, kernel);
        for (const char* split : splits)
            expect_same_as_brute(mesh, rays, answers(*make_accelerator(kd_spec(split, kernel), mesh), rays), brute,
                                 kd_spec(split, kernel));
    }
}

struct NamedMesh {
    std::string name;
    Mesh mesh;
};

const std::vector<NamedMesh>& test_meshes() {
    static const std::vector<NamedMesh> meshes = {
        {"sphere", generate("sphere", 1000, 3, {{"bumps", "0.1"}})},
        {"soup", generate("soup", 800, 4, {{"size", "0.2"}})},
        {"terrain", generate("terrain", 1000, 5, {{"degenerate", "0.05"}})},
    };
    return meshes;
}

TEST(KdTree, EverySplitAndKernelAgreesWithBruteForce) {
    for (const NamedMesh& m : test_meshes()) {
        SCOPED_TRACE(m.name);
        const std::vector<Ray> rays = test_rays(m.mesh, 600, 11);
        const Answers reference = brute_answers(m.mesh, rays, "mt64");
        for (const std::string kernel : kernels) {
            const Answers brute = kernel == "mt64" ? reference : brute_answers(m.mesh, rays, kernel);
            for (const char* split : splits) {
                SCOPED_TRACE(kd_spec(split, kernel));
                const Answers tree = answers(*make_accelerator(kd_spec(split, kernel), m.mesh), rays);
                expect_same_as_brute(m.mesh, rays, tree, brute, kd_spec(split, kernel));
                // Against the double reference only near-edge rays may differ.
                expect_only_edge_disagreements(m.mesh, rays, closest_disagreements(tree.closest, reference.closest),
                                               1e-4);
                EXPECT_LE(any_disagreements(tree.any, reference.any).size(), rays.size() / 100);
            }
        }
    }
}

/// Rays in flight (core/in_flight.h) change only the order of the steps.
TEST(KdTree, EveryCountOfRaysInFlightGivesTheAnswersOfOneAtATime) {
    for (const NamedMesh& m : test_meshes()) {
        std::vector<Ray> rays = test_rays(m.mesh, 1500, 29);
        for (std::size_t i = 0; i < rays.size(); i += 97) rays[i].org.x = NAN;  // untraceable among them
        for (const char* split : {"spatial", "sah", "sah-binned"})
            for (const char* kernel : {"mt", "wt"}) {
                const Answers alone = answers(*make_accelerator(kd_spec(split, kernel) + ",inflight=1", m.mesh), rays);
                for (int k : {2, 3, 16, max_in_flight}) {
                    const auto kd = make_accelerator(kd_spec(split, kernel) + ",inflight=" + std::to_string(k), m.mesh);
                    expect_identical(alone, answers(*kd, rays), rays, m.name + " " + kd->spec());
                }
            }
    }
}

TEST(KdTree, TreesAreRealAndStatsConsistent) {
    for (const NamedMesh& m : test_meshes()) {
        for (const char* split : splits) {
            SCOPED_TRACE(m.name + " " + split);
            const auto accel = make_accelerator(kd_spec(split), m.mesh);
            const BuildStats& s = accel->stats();
            EXPECT_GT(s.leaves, 10u);
            EXPECT_EQ(s.nodes, 2 * s.leaves - 1);  // a full binary tree
            EXPECT_GE(s.triangle_references, m.mesh.size() - m.mesh.degenerate_count());
            EXPECT_EQ(s.degenerate_triangles, m.mesh.degenerate_count());
            EXPECT_GT(s.sah_cost, 0);
            // Every hittable triangle is in some leaf.
            const KdTreeData tree = build_kdtree(m.mesh, kdtree_build_params(parse_spec(kd_spec(split))));
            std::vector<std::uint32_t> in_leaves(tree.prims.begin(), tree.prims.end());
            std::sort(in_leaves.begin(), in_leaves.end());
            in_leaves.erase(std::unique(in_leaves.begin(), in_leaves.end()), in_leaves.end());
            EXPECT_EQ(in_leaves, m.mesh.hittable_triangles());
            // Fewer triangle tests per ray than brute force, by far.
            const std::vector<Ray> rays = test_rays(m.mesh, 200, 12);
            TraversalCounts counts;
            ASSERT_TRUE(accel->count(rays, Query::closest, counts));
            EXPECT_LT(counts.triangles_per_ray(), 0.25 * double(m.mesh.size()));
            EXPECT_GT(counts.nodes_per_ray(), 1.0);
        }
    }
}

TEST(KdTree, EmptyLeavesAreMarkedInTheParentNotStored) {
    for (const NamedMesh& m : test_meshes()) {
        for (const char* split : splits) {
            SCOPED_TRACE(m.name + " " + split);
            const KdTreeData tree = build_kdtree(m.mesh, kdtree_build_params(parse_spec(kd_spec(split))));
            std::size_t stored_leaves = 0, references = 0;
            for (const KdNode node : tree.nodes) {
                if (!node.is_leaf()) continue;
                ++stored_leaves;
                references += node.count();
                EXPECT_GT(node.count(), 0u);
            }
            // Every node the stats count but the array lacks is an empty leaf.
            EXPECT_EQ(tree.stats.nodes - tree.nodes.size(), tree.stats.leaves - stored_leaves);
            EXPECT_EQ(references, tree.prims.size());
            if (std::string(split).starts_with("sah")) {
                EXPECT_GT(tree.stats.leaves, stored_leaves);  // the empty bonus cuts off empty cells
            }
        }
    }
}

TEST(KdTree, SahTreeIsCheaperThanSpatialMiddle) {
    // Not a theorem, but the whole point of the heuristic on a clustered scene.
    const Mesh& soup = test_meshes()[1].mesh;
    const double sah = make_accelerator(kd_spec("sah"), soup)->stats().sah_cost;
    const double spatial = make_accelerator(kd_spec("spatial"), soup)->stats().sah_cost;
    EXPECT_LT(sah, spatial);
}

TEST(KdTree, MedianAndMedianOfMediansBuildIdenticalTrees) {
    for (const NamedMesh& m : test_meshes()) {
        for (const char* leaf : {"1", "3", "8"}) {
            SCOPED_TRACE(m.name + " leaf=" + leaf);
            const KdBuildParams median = kdtree_build_params(parse_spec(std::string("kdtree:split=median,leaf=") + leaf));
            const KdBuildParams mom = kdtree_build_params(parse_spec(std::string("kdtree:split=mom,leaf=") + leaf));
            const KdTreeData a = build_kdtree(m.mesh, median), b = build_kdtree(m.mesh, mom);
            EXPECT_GT(a.nodes.size(), 10u);
            EXPECT_TRUE(a.nodes == b.nodes);
            EXPECT_TRUE(a.prims == b.prims);
        }
    }
}

/// Mesh with the flat square defined below (planar events on z).
Mesh flat_grid();

/// The SAH cost of splitting `cell` at `pos` on `axis`, counted by brute force
/// over the triangles' bounds (at the root a triangle's part in the cell is
/// the whole triangle), in double precision: Wald & Havran's equation 5 with
/// the triangles lying in the plane on the cheaper side, each side's
/// triangles priced in blocks of p.block (rounded up).
double brute_force_split_cost(std::span<const AABB> boxes, const AABB& cell, int axis, float pos,
                              const KdBuildParams& p) {
    std::size_t left = 0, right = 0, in_plane = 0;
    for (const AABB& b : boxes) {
        if (b.lo[axis] == pos && b.hi[axis] == pos) {
            ++in_plane;
            continue;
        }
        left += b.lo[axis] < pos;
        right += b.hi[axis] > pos;
    }
    const auto half_area = [](Vec3d e) { return e.x * e.y + e.y * e.z + e.z * e.x; };
    Vec3d below = Vec3d(cell.extent()), above = below;
    below[axis] = double(pos) - double(cell.lo[axis]);
    above[axis] = double(cell.hi[axis]) - double(pos);
    const double area = half_area(Vec3d(cell.extent()));
    const auto blocks = [&](std::size_t n) { return std::ceil(double(n) / double(p.block)); };
    const auto cost = [&](std::size_t nl, std::size_t nr) {
        const double c = p.traversal_cost + p.intersection_cost * (half_area(below) / area * blocks(nl) +
                                                                   half_area(above) / area * blocks(nr));
        return nl == 0 || nr == 0 ? p.empty_factor * c : c;
    };
    return std::min(cost(left + in_plane, right), cost(left, right + in_plane));
}

/// Meshes for the SAH tests: the agreement meshes, a flat one (a zero-width
/// root cell) and axis-aligned faces (planar parts inside the cell).
std::vector<NamedMesh> sah_test_meshes() {
    std::vector<NamedMesh> meshes = test_meshes();
    meshes.push_back({"flat", flat_grid()});
    meshes.push_back({"city", generate("city", 1000, 6, {})});
    return meshes;
}

/// Builds `spec` on `mesh` and checks that its root split costs no more, by
/// brute force, than the cheapest plane of `candidates(bounds, axis, boxes,
/// params)` strictly inside the root cell, and that it is one of them.
template <class Candidates>
void expect_the_root_split_is_the_cheapest(const Mesh& mesh, const std::string& spec, Candidates candidates) {
    const KdBuildParams params = kdtree_build_params(parse_spec(spec));
    const KdTreeData tree = build_kdtree(mesh, params);
    const KdNode root = tree.nodes[0];
    ASSERT_FALSE(root.is_leaf());
    std::vector<AABB> boxes;
    for (std::uint32_t t : mesh.hittable_triangles()) boxes.push_back(mesh.triangle(t).bounds());
    double cheapest = INFINITY;
    bool chosen_is_a_candidate = false;
    for (int axis = 0; axis < 3; ++axis)
        for (float pos : candidates(tree.bounds, axis, boxes, params))
            if (pos > tree.bounds.lo[axis] && pos < tree.bounds.hi[axis]) {
                cheapest = std::min(cheapest, brute_force_split_cost(boxes, tree.bounds, axis, pos, params));
                chosen_is_a_candidate |= axis == root.axis() && pos == root.split();
            }
    EXPECT_TRUE(chosen_is_a_candidate) << "axis " << root.axis() << " at " << root.split();
    const double chosen = brute_force_split_cost(boxes, tree.bounds, root.axis(), root.split(), params);
    EXPECT_LE(chosen, cheapest * (1 + 1e-6)) << "axis " << root.axis() << " at " << root.split();
    // So the root was split.
    EXPECT_LT(cheapest, params.intersection_cost * std::ceil(double(boxes.size()) / double(params.block)));
}

TEST(KdTree, SahRootSplitIsTheCheapestCandidatePlane) {
    // The exact sweep's candidates: every triangle's bounds.
    const auto bounds = [](const AABB&, int axis, const std::vector<AABB>& boxes, const KdBuildParams&) {
        std::vector<float> planes;
        for (const AABB& b : boxes) planes.insert(planes.end(), {b.lo[axis], b.hi[axis]});
        return planes;
    };
    for (const NamedMesh& m : sah_test_meshes()) {
        for (const char* costs : {"", ",ct=1,ci=1", ",empty=1", ",kernel=mt64"}) {
            SCOPED_TRACE(m.name + costs);
            expect_the_root_split_is_the_cheapest(m.mesh, std::string("kdtree:split=sah") + costs, bounds);
            const KdBuildParams params = kdtree_build_params(parse_spec(std::string("kdtree:split=sah") + costs));
            EXPECT_EQ(params.block, 4u);  // every kernel tests four at once
        }
    }
}

// --- the binned SAH against the exact sweep ----------------------------------

TEST(KdTree, BinnedRootSplitIsTheCheapestBinBoundary) {
    // The boundaries of `bins` equal slices of the root cell, rounded to float.
    const auto boundaries = [](const AABB& cell, int axis, const std::vector<AABB>&, const KdBuildParams& params) {
        std::vector<float> planes;
        const double lo = cell.lo[axis], step = (cell.hi[axis] - lo) / params.bins;
        for (std::uint32_t i = 1; i < params.bins; ++i) planes.push_back(float(lo + step * i));
        return planes;
    };
    for (const NamedMesh& m : sah_test_meshes()) {
        for (const char* costs : {"", ",bins=7", ",ct=1,ci=1", ",empty=1", ",kernel=wt"}) {
            SCOPED_TRACE(m.name + costs);
            expect_the_root_split_is_the_cheapest(m.mesh, std::string("kdtree:split=sah-binned,sweep=0") + costs,
                                                  boundaries);
        }
    }
}

TEST(KdTree, BinnedWithTheSweepEverywhereBuildsTheExactTree) {
    // Every cell trying the exact sweep's planes with the same costs and
    // partition: node for node the exact builder's tree.
    for (const NamedMesh& m : sah_test_meshes()) {
        for (const char* costs : {"", ",empty=1", ",kernel=wt", ",depth=6"}) {
            SCOPED_TRACE(m.name + costs);
            const KdTreeData exact = build_kdtree(m.mesh, kdtree_build_params(parse_spec(std::string("kdtree:split=sah") + costs)));
            const KdTreeData binned = build_kdtree(
                m.mesh, kdtree_build_params(parse_spec(std::string("kdtree:split=sah-binned,sweep=4096") + costs)));
            EXPECT_GT(exact.nodes.size(), 10u);
            EXPECT_TRUE(exact.nodes == binned.nodes);
            EXPECT_TRUE(exact.prims == binned.prims);
        }
    }
}

TEST(KdTree, BinnedTreeCostsLittleMoreThanTheExactOne) {
    // Bin boundaries cut through rows of a regular mesh that the sweep's
    // planes pass between (the terrain's 1.46x); sweeping the small cells
    // mends most of that.
    std::vector<NamedMesh> meshes = sah_test_meshes();
    meshes.push_back({"bumpy sphere", generate("sphere", 5000, 7, {{"bumps", "0.05"}})});
    meshes.push_back({"small soup", generate("soup", 5000, 8, {{"size", "0.05"}})});
    const auto cost = [](const Mesh& mesh, const std::string& spec) {
        return build_kdtree(mesh, kdtree_build_params(parse_spec(spec))).stats.sah_cost;
    };
    for (const NamedMesh& m : meshes) {
        SCOPED_TRACE(m.name);
        const double exact = cost(m.mesh, "kdtree:split=sah");
        EXPECT_LE(cost(m.mesh, "kdtree:split=sah-binned,sweep=0"), 1.5 * exact);
        EXPECT_LE(cost(m.mesh, "kdtree:split=sah-binned,sweep=64"), 1.1 * exact);
    }
}

// --- parallel builds ---------------------------------------------------------

TEST(KdTree, EverySplitBuildsTheSerialTreeOnOneTwoAndFourThreads) {
    // The task size lowered so that the top four or more levels of these
    // meshes are split by tasks, and subtrees of every size (empty ones
    // included) are laid out into one array; the serial build (no tasks at
    // all) is the reference.
    const std::vector<NamedMesh> meshes = {
        {"bumpy sphere", generate("sphere", 1200, 21, {{"bumps", "0.05"}})},
        {"soup", generate("soup", 1600, 22, {{"size", "0.1"}})},
    };
    for (const NamedMesh& m : meshes) {
        for (const char* spec : {"kdtree:split=spatial", "kdtree:split=median", "kdtree:split=mom",
                                 "kdtree:split=sah", "kdtree:split=sah-binned", "kdtree:split=sah-binned,sweep=64"}) {
            SCOPED_TRACE(m.name + " " + spec);
            KdBuildParams params = kdtree_build_params(parse_spec(spec));
            params.task_size = std::numeric_limits<std::size_t>::max();
            const KdTreeData serial = build_kdtree(m.mesh, params);
            EXPECT_GT(serial.nodes.size(), 200u);
            params.task_size = 32;
            for (int threads : {1, 2, 4}) {
                tbb::task_arena arena(threads);
                KdTreeData tree;
                arena.execute([&] { tree = build_kdtree(m.mesh, params); });
                EXPECT_TRUE(tree.nodes == serial.nodes) << threads << " threads";
                EXPECT_TRUE(tree.prims == serial.prims) << threads << " threads";
                EXPECT_EQ(tree.stats.sah_cost, serial.stats.sah_cost) << threads << " threads";
            }
        }
    }
}

// --- median of medians -------------------------------------------------------

void check_selection(std::vector<int> values, const char* what) {
    SCOPED_TRACE(what);
    std::vector<int> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    for (std::size_t k : {std::size_t(0), values.size() / 3, values.size() / 2, values.size() - 1}) {
        if (k >= values.size()) continue;
        std::vector<int> v = values;
        median_of_medians_select(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
        ASSERT_EQ(v[k], sorted[k]) << "n " << values.size() << " k " << k;
        for (std::size_t i = 0; i < k; ++i) ASSERT_LE(v[i], v[k]);
        for (std::size_t i = k + 1; i < v.size(); ++i) ASSERT_GE(v[i], v[k]);
        std::vector<int> multiset = v;
        std::sort(multiset.begin(), multiset.end());
        ASSERT_EQ(multiset, sorted);  // a permutation of the input
    }
}

TEST(MedianOfMedians, SelectsLikeSorting) {
    Random rng(7);
    for (std::size_t n : {1u, 2u, 5u, 6u, 11u, 26u, 125u, 1000u, 10007u}) {
        std::vector<int> random(n), few_values(n), ascending(n), equal(n, 42);
        for (std::size_t i = 0; i < n; ++i) {
            random[i] = int(rng.next_u64() % 1000000);
            few_values[i] = int(rng.next_u64() % 3);
        }
        std::iota(ascending.begin(), ascending.end(), -int(n) / 2);
        std::vector<int> descending(ascending.rbegin(), ascending.rend());
        check_selection(random, "random");
        check_selection(few_values, "three distinct values");
        check_selection(ascending, "sorted");
        check_selection(descending, "reverse sorted");
        check_selection(equal, "all equal");
    }
}

TEST(MedianOfMedians, MatchesNthElementWithAComparator) {
    Random rng(8);
    std::vector<std::pair<float, int>> items(3001);
    for (std::size_t i = 0; i < items.size(); ++i) items[i] = {float(rng.next_u64() % 50), int(i)};
    const auto by_key_then_index = [](const auto& a, const auto& b) {
        return a.first > b.first || (a.first == b.first && a.second < b.second);  // descending keys
    };
    for (std::size_t k : {0u, 1u, 1500u, 2999u, 3000u}) {
        auto a = items, b = items;
        median_of_medians_select(a.begin(), a.begin() + std::ptrdiff_t(k), a.end(), by_key_then_index);
        std::nth_element(b.begin(), b.begin() + std::ptrdiff_t(k), b.end(), by_key_then_index);
        EXPECT_EQ(a[k], b[k]) << "k " << k;
    }
    std::vector<int> empty;
    median_of_medians_select(empty.begin(), empty.end(), empty.end());  // nth == last: nothing to do
}

// --- edge cases --------------------------------------------------------------

TEST(KdTree, EmptyMeshHitsNothing) {
    const Mesh empty;
    for (const char* split : splits) {
        const auto accel = make_accelerator(kd_spec(split), empty);
        const Ray r{{0, 0, 1}, {0, 0, -1}};
        Hit h;
        std::uint8_t o = 1;
        accel->intersect(std::span(&r, 1), std::span(&h, 1));
        accel->occluded(std::span(&r, 1), std::span(&o, 1));
        EXPECT_FALSE(h.found());
        EXPECT_EQ(o, 0);
        EXPECT_EQ(accel->stats().nodes, 1u);
    }
}

TEST(KdTree, OneTriangleClosedForm) {
    const Mesh one({{0, 0, 0}, {4, 0, 0}, {0, 4, 0}}, {{0, 1, 2}});
    for (const char* split : splits) {
        for (const char* kernel : kernels) {
            const auto accel = make_accelerator(kd_spec(split, kernel), one);
            // From z = 3 straight down at (1, 1): t = 3/2 with |d| = 2; u = v = 1/4.
            const Ray rays[] = {{{1, 1, 3}, {0, 0, -2}}, {{5, 5, 3}, {0, 0, -2}}};
            Hit h[2];
            accel->intersect(rays, h);
            EXPECT_EQ(h[0].prim, 0);
            EXPECT_FLOAT_EQ(h[0].t, 1.5f);
            EXPECT_NEAR(h[0].u, 0.25f, 1e-6f);
            EXPECT_NEAR(h[0].v, 0.25f, 1e-6f);
            EXPECT_FALSE(h[1].found());
        }
    }
}

/// A flat square of 2 * 20 * 20 triangles in the plane z = 0: the root cell
/// has zero thickness.
Mesh flat_grid() {
    std::vector<Vec3f> v;
    std::vector<TriangleIndices> t;
    const int n = 20;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) v.push_back({float(i) / n, float(j) / n, 0});
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 1, d = c + 1;
            t.push_back({a, b, d});
            t.push_back({a, d, c});
        }
    return Mesh(std::move(v), std::move(t));
}

TEST(KdTree, FlatSceneAlongAndThroughItsPlane) {
    const Mesh flat = flat_grid();
    Random rng(9);
    std::vector<Ray> rays;
    for (int i = 0; i < 300; ++i) {
        const float x = float(rng.uniform(-0.2, 1.2)), y = float(rng.uniform(-0.2, 1.2));
        const float dx = float(rng.normal()), dy = float(rng.normal());
        rays.push_back({{x, y, 0}, {dx, dy, 0}});                       // inside the plane
        rays.push_back({{x, y, 1}, {0, 0, -1}});                        // straight down
        rays.push_back({{x, y, 0}, {0, 0, i % 2 ? 1.0f : -1.0f}});      // starting on it
        rays.push_back({{x, y, 0.5f}, {dx, dy, -float(rng.uniform())}}); // obliquely down
    }
    expect_every_split_same_as_brute(flat, rays);

    // Straight down onto the square at (x, y): hit at t = 1, exactly.
    const auto accel = make_accelerator(kd_spec("sah"), flat);
    for (std::size_t i = 1; i < rays.size(); i += 4) {
        const Vec3f o = rays[i].org;
        Hit h;
        accel->intersect(std::span(&rays[i], 1), std::span(&h, 1));
        const bool over = o.x >= 0 && o.x <= 1 && o.y >= 0 && o.y <= 1;
        if (over) {
            EXPECT_EQ(h.t, 1.0f) << o.x << " " << o.y;
        } else if (o.x < -1e-3f || o.x > 1.001f || o.y < -1e-3f || o.y > 1.001f) {
            EXPECT_FALSE(h.found()) << o.x << " " << o.y;
        }
    }
}

TEST(KdTree, TmaxBeforeTheFirstHitMisses) {
    const Mesh& sphere = test_meshes()[0].mesh;
    std::vector<Ray> rays = test_rays(sphere, 400, 13);
    const std::vector<Hit> full = brute_answers(sphere, rays, "mt64").closest;
    std::vector<Ray> short_rays, long_rays;
    std::vector<std::int32_t> hit_prims;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        if (!full[i].found() || full[i].t <= 0) continue;
        Ray r = rays[i];
        r.tmax = full[i].t * 0.999f;
        short_rays.push_back(r);
        hit_prims.push_back(full[i].prim);
        r.tmax = full[i].t * 1.001f;
        long_rays.push_back(r);
    }
    ASSERT_GT(short_rays.size(), 100u);
    for (const char* split : splits) {
        const auto tree = make_accelerator(kd_spec(split), sphere);
        const Answers s = answers(*tree, short_rays), e = answers(*tree, long_rays);
        for (std::size_t i = 0; i < short_rays.size(); ++i) {
            EXPECT_FALSE(s.closest[i].found()) << split << " ray " << i;
            EXPECT_EQ(s.any[i], 0) << split << " ray " << i;
            EXPECT_EQ(e.closest[i].prim, hit_prims[i]) << split << " ray " << i;
            EXPECT_EQ(e.any[i], 1) << split << " ray " << i;
        }
    }
}

TEST(KdTree, AxisAlignedRaysWithSignedZeros) {
    const Mesh& sphere = test_meshes()[0].mesh;
    Random rng(10);
    std::vector<Ray> rays;
    for (int i = 0; i < 200; ++i) {
        const Vec3f o{float(rng.uniform(-1.3, 1.3)), float(rng.uniform(-1.3, 1.3)), float(rng.uniform(-1.3, 1.3))};
        for (int axis = 0; axis < 3; ++axis)
            for (float sign : {1.0f, -1.0f}) {
                Vec3f d{(i & 1) ? -0.0f : 0.0f, (i & 2) ? -0.0f : 0.0f, (i & 4) ? -0.0f : 0.0f};
                d[axis] = sign;
                rays.push_back({o, d});
            }
    }
    expect_every_split_same_as_brute(sphere, rays);
}

TEST(KdTree, OriginsOnSplitPlanes) {
    for (const NamedMesh& m : test_meshes()) {
        for (const char* split : splits) {
            SCOPED_TRACE(m.name + " " + split);
            const KdTreeData tree = build_kdtree(m.mesh, kdtree_build_params(parse_spec(kd_spec(split))));
            std::vector<Ray> rays;
            Random rng(14);
            const std::vector<Ray> base = test_rays(m.mesh, 100, 15);
            // Planes spread over the whole tree, about 150 of them.
            const std::size_t stride = std::max<std::size_t>(1, tree.nodes.size() / 300);
            for (std::size_t i = 0; i < tree.nodes.size() && rays.size() < 600; i += stride) {
                const KdNode node = tree.nodes[i];
                if (node.is_leaf()) continue;
                const int a = node.axis();
                for (int j = 0; j < 4; ++j) {
                    Ray r = base[rng.next_u64() % base.size()];
                    r.org[a] = node.split();
                    // In the plane (+-0), and leaving it either way.
                    r.dir[a] = j == 0 ? 0.0f : j == 1 ? -0.0f : j == 2 ? 0.5f : -0.5f;
                    rays.push_back(r);
                }
            }
            ASSERT_GT(rays.size(), 100u);
            for (const char* kernel : kernels)
                expect_same_as_brute(m.mesh, rays, answers(*make_accelerator(kd_spec(split, kernel), m.mesh), rays),
                                     brute_answers(m.mesh, rays, kernel), kd_spec(split, kernel));
        }
    }
}

TEST(KdTree, BadParametersAreNamed) {
    for (const char* bad : {"kdtree:split=middle", "kdtree:empty=1.5", "kdtree:leaf=0", "kdtree:depth=99",
                            "kdtree:ci=abc", "kdtree:cost=3"}) {
        try {
            parse_spec(bad);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const SpecError& e) {
            const std::string key = std::string(bad).substr(7, std::string(bad).find('=') - 7);
            EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
        }
    }
}

}  // namespace
