// The BVHs: every builder, kernel and width against brute force, the edge
// cases of the box test, and the structural invariants of the trees.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>
#include <tbb/task_scheduler_observer.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <cmath>
#include <functional>
#include <map>
#include <span>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "accels/bvh/bvh.h"
#include "accels/bvh/wide_bvh.h"
#include "accels/core/in_flight.h"
#include "accels/leaves/leaf_triangles.h"
#include "accels/spec.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/random.h"
#include "tests/unit/agreement.h"

using namespace raybench;
using namespace raybench::testing;

namespace {

const std::vector<std::string> splits = {"median", "sah-binned", "sah-sweep"};
const std::vector<std::string> kernels = {"mt", "wt", "mt64"};

/// Rays from a box twice the size of the mesh's (so many start inside it),
/// isotropic directions; a third with a finite [tmin, tmax] window.
std::vector<Ray> random_rays(const Mesh& mesh, std::size_t count, std::uint64_t seed) {
    Random rng(seed);
    const AABB b = mesh.bounds();
    // At least half the diagonal on every axis, so a flat mesh is not only
    // shot at from inside its own plane.
    const Vec3f c = b.center(), e = max(b.extent(), Vec3f(1, 1, 1) * (0.5f * b.diagonal()));
    std::vector<Ray> rays;
    for (std::size_t i = 0; i < count; ++i) {
        Ray r;
        for (int a = 0; a < 3; ++a) {
            r.org[a] = float(c[a] + e[a] * rng.uniform(-1, 1));
            r.dir[a] = float(rng.normal());
        }
        if (i % 3 == 0) {
            r.tmin = float(rng.uniform(0, 0.5) * b.diagonal());
            r.tmax = r.tmin + float(rng.uniform(0, 1) * b.diagonal());
        }
        rays.push_back(r);
    }
    return rays;
}

/// The tree a `bvh:` spec's builder makes of a mesh (before any traversal layout).
BuiltTree built_tree(const Mesh& mesh, const std::string& spec) {
    const Spec parsed = parse_spec(spec);
    return build_bvh(bvh_split(parsed), prim_refs(mesh), bvh_build_params(parsed));
}

/// A flat square grid of 2 n^2 triangles in the plane z = height.
Mesh flat_grid(int n, float height) {
    std::vector<Vec3f> v;
    std::vector<TriangleIndices> t;
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) v.push_back({float(x) / float(n), float(y) / float(n), height});
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const std::uint32_t i = std::uint32_t(y * (n + 1) + x), up = i + std::uint32_t(n + 1);
            t.push_back({i, i + 1, up + 1});
            t.push_back({i, up + 1, up});
        }
    return Mesh(std::move(v), std::move(t));
}

const Mesh& test_mesh(const std::string& name) {
    static std::map<std::string, Mesh> cache;
    auto it = cache.find(name);
    if (it != cache.end()) return it->second;
    Mesh m = name == "sphere" ? generate("sphere", 2000, 5, {{"bumps", "0.05"}})
           : name == "soup"   ? generate("soup", 2000, 6, {})
           : name == "terrain" ? generate("terrain", 2000, 7, {})
                               : flat_grid(30, 0.25f);
    return cache.emplace(name, std::move(m)).first->second;
}

// ---------------------------------------------------------------------------
// Agreement with brute force on random rays.

/// Brute force's answers, computed once per mesh, kernel and set of rays
/// (keyed by the rays' bytes: two tests may trace different rays).
const Answers& cached_brute_answers(const std::string& mesh_name, const std::string& kernel,
                                    std::span<const Ray> rays) {
    static std::map<std::string, Answers> cache;
    const std::string_view bytes(reinterpret_cast<const char*>(rays.data()), rays.size_bytes());
    const std::string key = mesh_name + "/" + kernel + "/" + std::to_string(std::hash<std::string_view>{}(bytes));
    auto it = cache.find(key);
    if (it == cache.end())
        it = cache.emplace(key, brute_answers(test_mesh(mesh_name), rays, kernel)).first;
    return it->second;
}

using AgreementCase = std::tuple<std::string, std::string, std::string, std::string>;  // mesh, split, kernel, width

class BvhAgreement : public ::testing::TestWithParam<AgreementCase> {};

TEST_P(BvhAgreement, MatchesBruteForce) {
    const auto& [mesh_name, split, kernel, width] = GetParam();
    const Mesh& mesh = test_mesh(mesh_name);
    const std::vector<Ray> rays = random_rays(mesh, 1000, 17);
    const std::string options = "split=" + split + ",kernel=" + kernel + ",width=" + width;

    // The same kernel through brute force: only traversal can differ, and it
    // must not (the build forbids FMA contraction, so every kernel computes
    // the same bits wherever it is inlined).
    const Answers& expected = cached_brute_answers(mesh_name, kernel, rays);
    const Answers& exact = cached_brute_answers(mesh_name, "mt64", rays);  // traced once for both traversals
    for (const char* robust : {"1", "0"}) {
        const auto bvh = make_accelerator("bvh:" + options + ",robust=" + robust, mesh);
        const Answers got = answers(*bvh, rays);
        expect_identical(expected, got, rays, bvh->spec());
        // Against the double-precision reference: only edge-grazing rays differ.
        const auto diffs = closest_disagreements(got.closest, exact.closest);
        EXPECT_LE(diffs.size(), rays.size() / 100) << bvh->spec();
        expect_only_edge_disagreements(mesh, rays, diffs, 1e-4 * mesh.bounds().diagonal());
        EXPECT_LE(any_disagreements(got.any, exact.any).size(), rays.size() / 100) << bvh->spec();
    }
}

std::string agreement_name(const ::testing::TestParamInfo<AgreementCase>& info) {
    std::string name = std::get<0>(info.param) + "_" + std::get<1>(info.param) + "_" + std::get<2>(info.param) +
                       "_w" + std::get<3>(info.param);
    std::replace(name.begin(), name.end(), '-', '_');
    return name;
}

INSTANTIATE_TEST_SUITE_P(Bvh, BvhAgreement,
                         ::testing::Combine(::testing::Values("sphere", "soup", "terrain", "flat"),
                                            ::testing::ValuesIn(splits), ::testing::ValuesIn(kernels),
                                            ::testing::Values("2")),
                         agreement_name);
// The wide BVHs are collapsed from these same binary trees.
INSTANTIATE_TEST_SUITE_P(WideBvh, BvhAgreement,
                         ::testing::Combine(::testing::Values("sphere", "flat"),
                                            ::testing::Values("median", "sah-binned"), ::testing::ValuesIn(kernels),
                                            ::testing::Values("4", "8")),
                         agreement_name);

// ---------------------------------------------------------------------------
// Rays in flight (core/in_flight.h): only the order of the steps changes.

/// Queries begin in order, each takes exactly its own steps and is answered
/// once, by the slot it began in, and `slots` of them are in flight at once.
TEST(InFlight, EveryQueryTakesItsOwnStepsAndIsAnsweredOnce) {
    Random rng(5);
    const std::size_t n = 300;
    for (int slots : {1, 2, 3, 16, max_in_flight}) {
        std::vector<int> steps(n);  // 0: answered when it begins
        for (int& s : steps) s = rng.uniform() < 0.2 ? 0 : 1 + int(rng.uniform(0, 40));
        std::vector<int> began(n), taken(n), answered(n);
        std::size_t in_slot[max_in_flight], next = 0;
        int live = 0, most_live = 0;
        in_flight(
            n, slots,
            [&](int slot, std::size_t i) {
                EXPECT_EQ(i, next++);
                ++began[i];
                if (steps[i] == 0) return false;
                in_slot[slot] = i;
                most_live = std::max(most_live, ++live);
                return true;
            },
            [&](int slot) { return ++taken[in_slot[slot]] < steps[in_slot[slot]]; },
            [&](int slot, std::size_t i) {
                EXPECT_EQ(in_slot[slot], i);
                EXPECT_EQ(taken[i], steps[i]) << "query " << i << " answered before its last step";
                ++answered[i], --live;
            });
        EXPECT_EQ(next, n);
        EXPECT_EQ(most_live, slots);
        for (std::size_t i = 0; i < n; ++i) {
            EXPECT_EQ(began[i], 1) << i;
            EXPECT_EQ(taken[i], steps[i]) << i;
            EXPECT_EQ(answered[i], steps[i] == 0 ? 0 : 1) << i;
        }
    }
}

class BvhInFlight : public ::testing::TestWithParam<std::string> {};  // width

TEST_P(BvhInFlight, EveryCountOfRaysInFlightGivesTheAnswersOfOneAtATime) {
    const Mesh& mesh = test_mesh("sphere");
    std::vector<Ray> rays = random_rays(mesh, 2000, 23);
    for (std::size_t i = 0; i < rays.size(); i += 97) rays[i].org.x = NAN;  // untraceable among them
    for (const char* kernel : {"mt", "wt"})
        for (const char* robust : {"1", "0"}) {
            const std::string spec = "bvh:split=sah-binned,width=" + GetParam() + ",kernel=" + kernel + ",robust=" + robust;
            const Answers alone = answers(*make_accelerator(spec + ",inflight=1", mesh), rays);
            for (int k : {2, 3, 16, max_in_flight}) {
                const auto bvh = make_accelerator(spec + ",inflight=" + std::to_string(k), mesh);
                expect_identical(alone, answers(*bvh, rays), rays, bvh->spec());
            }
        }
}

INSTANTIATE_TEST_SUITE_P(Bvh, BvhInFlight, ::testing::Values("2", "4", "8"));

// ---------------------------------------------------------------------------
// Edge cases, for every split.

class BvhEdgeCases : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {  // split, width
protected:
    std::string spec(const std::string& extra = "") const {
        return "bvh:split=" + std::get<0>(GetParam()) + ",width=" + std::get<1>(GetParam()) + extra;
    }

    /// Same kernel through brute force and the BVH: identical answers.
    void expect_like_brute(const Mesh& mesh, std::span<const Ray> rays, const std::string& extra = "") const {
        const auto brute = make_accelerator("brute:kernel=wt", mesh);
        const auto bvh = make_accelerator(spec(",kernel=wt" + extra), mesh);
        expect_identical(answers(*brute, rays), answers(*bvh, rays), rays, bvh->spec());
    }
};

TEST_P(BvhEdgeCases, EmptyMesh) {
    const Mesh empty;
    const auto bvh = make_accelerator(spec(), empty);
    const std::vector<Ray> rays = {{{0, 0, 1}, {0, 0, -1}}};
    const Answers a = answers(*bvh, rays);
    EXPECT_FALSE(a.closest[0].found());
    EXPECT_EQ(a.any[0], 0);
    EXPECT_EQ(bvh->stats().nodes, 0u);
    EXPECT_EQ(bvh->stats().sah_cost, 0.0);
}

TEST_P(BvhEdgeCases, OneTriangle) {
    const Mesh one({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
    const auto bvh = make_accelerator(spec(), one);
    const std::vector<Ray> rays = {{{0.25f, 0.25f, 2}, {0, 0, -1}}, {{0.75f, 0.75f, 2}, {0, 0, -1}}};
    const Answers a = answers(*bvh, rays);
    ASSERT_TRUE(a.closest[0].found());
    EXPECT_EQ(a.closest[0].prim, 0);
    EXPECT_FLOAT_EQ(a.closest[0].t, 2.0f);
    EXPECT_FALSE(a.closest[1].found());
    EXPECT_EQ(a.any[0], 1);
    EXPECT_EQ(a.any[1], 0);
    // One leaf: the SAH cost is its triangle count, exactly.
    EXPECT_EQ(bvh->stats().nodes, 1u);
    EXPECT_EQ(bvh->stats().leaves, 1u);
    EXPECT_EQ(bvh->stats().sah_cost, 1.0);
}

TEST_P(BvhEdgeCases, AllTrianglesInOnePlane) {
    // The boxes have zero thickness in z; rays lie in the plane (along it,
    // starting inside and outside it) or cross it steeply and at grazing angles.
    const Mesh mesh = test_mesh("flat");
    Random rng(3);
    std::vector<Ray> rays;
    for (int i = 0; i < 200; ++i) {
        const Vec3f org{float(rng.uniform(-0.5, 1.5)), float(rng.uniform(-0.5, 1.5)), 0.25f};
        const Vec3f in_plane{float(rng.normal()), float(rng.normal()), 0.0f};
        rays.push_back({org, in_plane});
        rays.push_back({org, {in_plane.x, in_plane.y, -0.0f}});
        rays.push_back({{org.x, org.y, 1.25f}, {in_plane.x, in_plane.y, -1.0f}});
        rays.push_back({{org.x, org.y, 0.25f + 1e-3f}, {in_plane.x, in_plane.y, -1e-4f}});
    }
    expect_like_brute(mesh, rays);
    expect_like_brute(mesh, rays, ",robust=0");
    const auto bvh = make_accelerator(spec(), mesh);
    std::vector<Hit> hits(rays.size());
    bvh->intersect(rays, hits);
    EXPECT_TRUE(std::any_of(hits.begin(), hits.end(), [](const Hit& h) { return h.found(); }));
}

TEST_P(BvhEdgeCases, TmaxBeforeTheFirstHitMisses) {
    const Mesh& mesh = test_mesh("sphere");
    const auto brute = make_accelerator("brute:kernel=wt", mesh);
    const auto bvh = make_accelerator(spec(",kernel=wt"), mesh);
    std::vector<Ray> rays = random_rays(mesh, 1000, 23);
    std::vector<Hit> first(rays.size());
    brute->intersect(rays, first);
    std::vector<Ray> shortened, exact;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        if (!first[i].found()) continue;
        Ray r = rays[i];
        r.tmax = std::nextafter(first[i].t, -INFINITY);
        if (r.tmax < r.tmin) continue;
        shortened.push_back(r);
        r.tmax = first[i].t;  // inclusive: the hit itself is still found
        exact.push_back(r);
    }
    ASSERT_GT(shortened.size(), 50u);
    const Answers a = answers(*bvh, shortened);
    const Answers b = answers(*bvh, exact);
    const Answers ref = answers(*brute, shortened);
    for (std::size_t i = 0; i < shortened.size(); ++i) {
        EXPECT_TRUE(!a.closest[i].found() || a.closest[i].t < exact[i].tmax) << i;
        EXPECT_TRUE(b.closest[i].found()) << i;
        EXPECT_EQ(b.closest[i].t, exact[i].tmax) << i;
        EXPECT_EQ(a.closest[i].prim, ref.closest[i].prim) << i;
        EXPECT_EQ(a.any[i], ref.any[i]) << i;
    }
}

TEST_P(BvhEdgeCases, AxisAlignedRaysWithSignedZeros) {
    const Mesh& mesh = test_mesh("terrain");
    const AABB b = mesh.bounds();
    Random rng(5);
    std::vector<Ray> rays;
    for (int i = 0; i < 120; ++i) {
        const Vec3f org{float(rng.uniform(b.lo.x, b.hi.x)), float(rng.uniform(b.lo.y, b.hi.y)),
                        float(rng.uniform(b.lo.z, b.hi.z))};
        for (int axis = 0; axis < 3; ++axis)
            for (float sign : {1.0f, -1.0f}) {
                Vec3f dir{rng.uniform() < 0.5 ? 0.0f : -0.0f, rng.uniform() < 0.5 ? 0.0f : -0.0f,
                          rng.uniform() < 0.5 ? 0.0f : -0.0f};
                dir[axis] = sign;
                rays.push_back({org, dir});
            }
    }
    expect_like_brute(mesh, rays);
    expect_like_brute(mesh, rays, ",robust=0");
}

TEST_P(BvhEdgeCases, OriginsOnNodeSlabPlanes) {
    // Origins exactly on a face plane of a node's box, the direction parallel
    // to that plane (the 0 * inf case of the slab test) or crossing it.
    const Mesh& mesh = test_mesh("soup");
    const BuiltTree tree = built_tree(mesh, "bvh:split=" + std::get<0>(GetParam()));
    Random rng(9);
    std::vector<Ray> rays;
    for (std::size_t n = 0; n < tree.nodes.size(); n += 23) {
        const AABB& box = tree.nodes[n].bounds;
        const int axis = int(n % 3);
        for (float plane : {box.lo[axis], box.hi[axis]}) {
            Vec3f org = box.center();
            org[axis] = plane;
            Vec3f dir{float(rng.normal()), float(rng.normal()), float(rng.normal())};
            dir[axis] = 0.0f;
            rays.push_back({org, dir});
            dir[axis] = -0.0f;
            rays.push_back({org, dir});
            dir[axis] = float(rng.normal());
            rays.push_back({org, dir});
        }
    }
    expect_like_brute(mesh, rays);
    expect_like_brute(mesh, rays, ",robust=0");
}

INSTANTIATE_TEST_SUITE_P(Bvh, BvhEdgeCases, ::testing::Combine(::testing::ValuesIn(splits), ::testing::Values("2", "4", "8")),
                         [](const auto& info) {
    std::string name = std::get<0>(info.param) + "_w" + std::get<1>(info.param);
    std::replace(name.begin(), name.end(), '-', '_');
    return name;
});

// ---------------------------------------------------------------------------
// Structural invariants of the trees.

class BvhStructure : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

bool contains(const AABB& outer, const AABB& inner) {
    for (int a = 0; a < 3; ++a)
        if (inner.lo[a] < outer.lo[a] || inner.hi[a] > outer.hi[a]) return false;
    return true;
}

TEST_P(BvhStructure, TreeInvariants) {
    const auto& [mesh_name, split] = GetParam();
    // A few degenerate triangles too: they must be left out and counted. Over
    // twice bvh_build::task_size, so subtrees built as tasks are laid out too.
    const Mesh mesh = generate(mesh_name, 10000, 11, {{"degenerate", "0.05"}});
    ASSERT_GT(mesh.degenerate_count(), 0u);
    const int max_leaf = 3;
    const std::string spec = "bvh:split=" + split + ",leaf=" + std::to_string(max_leaf);
    const BuiltTree built = built_tree(mesh, spec);
    const std::span<const BvhNode> nodes = built.nodes;
    const std::span<const std::uint32_t> prims = built.order;
    ASSERT_FALSE(nodes.empty());
    const Bvh<Watertight> tree(mesh, parse_spec(spec));

    // Sibling pairs depth first: a pre-order walk from the root meets the
    // pairs as (2, 3), (4, 5)... (slot 1 unused, so each pair fills one
    // 64-byte line) and the leaves' triangle runs as consecutive pieces of [0, N).
    std::size_t next_pair = 2, next_prim = 0, leaves = 0, inner = 0, deepest = 0;
    std::function<void(std::uint32_t, std::size_t)> walk = [&](std::uint32_t i, std::size_t depth) {
        ASSERT_LT(i, nodes.size());
        deepest = std::max(deepest, depth);
        const BvhNode& n = nodes[i];
        if (n.is_leaf()) {
            ++leaves;
            EXPECT_EQ(n.index, next_prim);
            EXPECT_LE(n.count, std::uint32_t(max_leaf));
            next_prim += n.count;
            for (std::uint32_t k = 0; k < n.count; ++k)
                EXPECT_TRUE(contains(n.bounds, mesh.triangle(prims[n.index + k]).bounds())) << "leaf " << i;
            return;
        }
        ++inner;
        ASSERT_EQ(n.index, next_pair);
        next_pair += 2;
        EXPECT_TRUE(contains(n.bounds, nodes[n.index].bounds)) << "node " << i;
        EXPECT_TRUE(contains(n.bounds, nodes[n.index + 1].bounds)) << "node " << i;
        walk(n.index, depth + 1);
        walk(n.index + 1, depth + 1);
    };
    walk(0, 0);
    EXPECT_EQ(next_pair, nodes.size());
    EXPECT_TRUE(nodes[1].bounds.is_empty());
    EXPECT_EQ(next_prim, prims.size());

    // The traversal's layout: node k is the builder's pair (2k + 2, 2k + 3),
    // each child's box, index and count in its lane of one 64-byte line; a
    // leaf's triangles are copied into packs of four, padded with lanes that
    // name no triangle.
    const auto pairs = tree.nodes();
    std::size_t packs = 0;
    ASSERT_EQ(pairs.size(), (nodes.size() - 2) / 2);
    EXPECT_EQ(sizeof(pairs[0]), 64u);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(pairs.data()) % 64, 0u);
    for (std::size_t k = 0; k < pairs.size(); ++k)
        for (int lane = 0; lane < 2; ++lane) {
            const BvhNode& child = nodes[2 * k + 2 + std::size_t(lane)];
            for (int a = 0; a < 3; ++a) {
                EXPECT_EQ(pairs[k].boxes.bound[0][a][lane], child.bounds.lo[a]) << k;
                EXPECT_EQ(pairs[k].boxes.bound[1][a][lane], child.bounds.hi[a]) << k;
            }
            EXPECT_EQ(pairs[k].count[lane], child.count) << k;
            if (!child.is_leaf()) {
                EXPECT_EQ(pairs[k].child[lane], (child.index - 2) / 2) << k;
                continue;
            }
            const PackedTriangles leaf = tree.triangles().leaf(pairs[k].child[lane], child.count);
            for (std::uint32_t i = 0; i < child.count; ++i) {
                ASSERT_EQ(leaf.prim(i), prims[child.index + i]) << k;
                const Triangle expected = mesh.triangle(leaf.prim(i)), got = leaf.triangle(i);
                EXPECT_TRUE(expected.p0 == got.p0 && expected.p1 == got.p1 && expected.p2 == got.p2) << k;
            }
            const std::uint32_t lanes = packs_for(child.count) * TrianglePack::size;
            for (std::uint32_t i = child.count; i < lanes; ++i) EXPECT_EQ(leaf.prim(i), TrianglePack::no_prim) << k;
            packs += packs_for(child.count);
        }

    // Every hittable triangle exactly once.
    std::vector<std::uint32_t> sorted(prims.begin(), prims.end());
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, mesh.hittable_triangles());

    const BuildStats s = tree.stats();
    EXPECT_EQ(s.nodes, inner + leaves);
    EXPECT_EQ(s.leaves, leaves);
    EXPECT_EQ(s.max_depth, deepest);
    EXPECT_EQ(s.triangle_references, mesh.size() - mesh.degenerate_count());
    EXPECT_EQ(s.degenerate_triangles, mesh.degenerate_count());
    EXPECT_EQ(s.structure_bytes, (nodes.size() - 2) * 32);  // 32 bytes a child; the root's box is not kept
    EXPECT_EQ(s.geometry_bytes, packs * sizeof(TrianglePack));
    // A binary tree over L leaves has L - 1 inner nodes.
    EXPECT_EQ(s.nodes, 2 * s.leaves - 1);
}

INSTANTIATE_TEST_SUITE_P(Bvh, BvhStructure,
                         ::testing::Combine(::testing::Values("sphere", "soup"), ::testing::ValuesIn(splits)),
                         [](const auto& info) {
                             std::string name = std::get<0>(info.param) + "_" + std::get<1>(info.param);
                             std::replace(name.begin(), name.end(), '-', '_');
                             return name;
                         });

TEST_P(BvhStructure, WideCollapseKeepsEveryLeafAndFillsTheNodes) {
    const auto& [mesh_name, split] = GetParam();
    const Mesh mesh = generate(mesh_name, 2000, 11, {});
    const std::string spec = "bvh:split=" + split + ",leaf=3";
    const BuiltTree binary = built_tree(mesh, spec);
    std::vector<std::vector<std::uint32_t>> binary_leaves;  // each leaf's triangles
    for (const BvhNode& n : binary.nodes)
        if (n.is_leaf()) binary_leaves.emplace_back(&binary.order[n.index], &binary.order[n.index] + n.count);
    std::sort(binary_leaves.begin(), binary_leaves.end());

    const auto check = [&]<int W>() {
        const WideBvh<Watertight, W> wide(mesh, parse_spec(spec + ",width=" + std::to_string(W)));
        const auto nodes = wide.nodes();
        ASSERT_EQ(reinterpret_cast<std::uintptr_t>(nodes.data()) % 64, 0u);
        std::vector<std::vector<std::uint32_t>> wide_leaves;
        std::size_t covered = 0;
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            int used = 0, inner = 0;
            for (int lane = 0; lane < W; ++lane) {
                const bool unused = !(nodes[i].boxes.bound[0][0][lane] <= nodes[i].boxes.bound[1][0][lane]);
                if (unused) continue;
                ++used;
                const std::uint32_t child = nodes[i].child[lane], count = nodes[i].count[lane];
                if (count == 0) {
                    ++inner;
                    ASSERT_GT(child, i) << "depth first";
                    ASSERT_LT(child, nodes.size());
                    continue;
                }
                const PackedTriangles leaf = wide.triangles().leaf(child, count);
                wide_leaves.emplace_back();
                covered += count;
                for (std::uint32_t k = 0; k < count; ++k) {
                    wide_leaves.back().push_back(leaf.prim(k));
                    const AABB tri = mesh.triangle(leaf.prim(k)).bounds();
                    for (int a = 0; a < 3; ++a) {
                        EXPECT_LE(nodes[i].boxes.bound[0][a][lane], tri.lo[a]);
                        EXPECT_GE(nodes[i].boxes.bound[1][a][lane], tri.hi[a]);
                    }
                }
            }
            // Opening stops short of W only when no inner child is left to open.
            EXPECT_TRUE(used == W || inner == 0) << "wide node " << i << ": " << used << " lanes, " << inner << " inner";
        }
        // The same leaves as the binary tree, each once.
        std::sort(wide_leaves.begin(), wide_leaves.end());
        EXPECT_EQ(wide_leaves, binary_leaves);
        EXPECT_EQ(covered, mesh.size());
        EXPECT_EQ(wide.stats().leaves, binary_leaves.size());
    };
    check.template operator()<2>();
    check.template operator()<4>();
    check.template operator()<8>();
}

/// Clusters of tiny triangles far apart: the median splits clusters where
/// the SAH separates them.
Mesh clustered(int clusters, int per_cluster, std::uint64_t seed) {
    Random rng(seed);
    std::vector<Vec3f> v;
    std::vector<TriangleIndices> t;
    for (int c = 0; c < clusters; ++c) {
        const Vec3f centre{float(rng.uniform(-100, 100)), float(rng.uniform(-100, 100)), float(rng.uniform(-100, 100))};
        for (int i = 0; i < per_cluster; ++i) {
            const std::uint32_t base = std::uint32_t(v.size());
            for (int k = 0; k < 3; ++k)
                v.push_back(centre + Vec3f{float(rng.uniform(-1, 1)), float(rng.uniform(-1, 1)),
                                           float(rng.uniform(-1, 1))});
            t.push_back({base, base + 1, base + 2});
        }
    }
    return Mesh(std::move(v), std::move(t));
}

// ---------------------------------------------------------------------------
// Parallel builds: the same tree whatever the threads.

/// Counts the worker threads (not the caller) that enter an arena.
class WorkerCount : public tbb::task_scheduler_observer {
public:
    explicit WorkerCount(tbb::task_arena& arena) : tbb::task_scheduler_observer(arena) { observe(true); }
    ~WorkerCount() override { observe(false); }
    void on_scheduler_entry(bool worker) override { workers += worker; }
    std::atomic<int> workers = 0;
};

TEST(BvhParallelBuild, EveryBuilderMakesTheSameTreeBitForBitOnOneTwoAndFourThreads) {
    // Over 7 times bvh_build::task_size: the top three levels split by tasks.
    const Mesh mesh = generate("sphere", 30000, 12, {{"bumps", "0.05"}});
    int workers = 0;
    for (const std::string& split : splits) {
        const std::string spec = "bvh:split=" + split;
        std::vector<BuiltTree> trees;
        for (int threads : {1, 2, 4}) {
            tbb::task_arena arena(threads);
            WorkerCount count(arena);
            arena.execute([&] { trees.push_back(built_tree(mesh, spec)); });
            if (threads == 1) {
                EXPECT_EQ(count.workers, 0) << "an arena of one thread is the caller alone";
            }
            workers += count.workers;
        }
        for (std::size_t i = 1; i < trees.size(); ++i) {
            ASSERT_EQ(trees[i].nodes.size(), trees[0].nodes.size()) << spec;
            EXPECT_EQ(std::memcmp(trees[i].nodes.data(), trees[0].nodes.data(), trees[0].nodes.size() * sizeof(BvhNode)), 0)
                << spec << ": nodes differ on " << (i == 1 ? 2 : 4) << " threads";
            EXPECT_EQ(trees[i].order, trees[0].order) << spec;
        }
    }
    // Otherwise the trees above could all have been built by one thread.
    if (std::thread::hardware_concurrency() > 1) {
        EXPECT_GT(workers, 0) << "no worker thread took part";
    }
}

TEST(BvhParallelBuild, TheRunsThreadsChangeNoAnswerAndNoStatistic) {
    const Mesh mesh = generate("soup", 20000, 13, {});
    const std::vector<Ray> rays = random_rays(mesh, 2000, 14);
    for (const std::string spec : {"bvh:split=sah-binned", "bvh:split=sah-sweep,width=4"}) {
        const auto one = make_accelerator(spec, mesh, BuildOptions{1});
        const auto two = make_accelerator(spec, mesh, BuildOptions{2});
        expect_identical(answers(*one, rays), answers(*two, rays), rays, spec);
        const BuildStats &a = one->stats(), &b = two->stats();
        EXPECT_EQ(a.nodes, b.nodes) << spec;
        EXPECT_EQ(a.leaves, b.leaves) << spec;
        EXPECT_EQ(a.max_depth, b.max_depth) << spec;
        EXPECT_EQ(a.sah_cost, b.sah_cost) << spec;
        TraversalCounts ca, cb;
        ASSERT_TRUE(one->count(rays, Query::closest, ca));
        ASSERT_TRUE(two->count(rays, Query::closest, cb));
        EXPECT_EQ(ca.nodes_visited, cb.nodes_visited) << spec;
        EXPECT_EQ(ca.triangles_tested, cb.triangles_tested) << spec;
    }
}

TEST(BvhSah, SahBuildersBeatTheMedianOnClusteredAndSoupMeshes) {
    for (const Mesh& mesh : {clustered(37, 50, 4), generate("soup", 3000, 2, {})}) {
        // The cost the builders minimise: a leaf priced per pack of four
        // (stats() prices it per triangle).
        const auto cost = [&](const std::string& split) {
            const BuiltTree tree = built_tree(mesh, "bvh:split=" + split);
            const double root_area = tree.nodes[0].bounds.half_area();
            double sum = 0;
            for (const BvhNode& n : tree.nodes)
                sum += n.bounds.half_area() / root_area * (n.is_leaf() ? std::ceil(n.count / 4.0) : 1.0);
            return sum;
        };
        const double median = cost("median"), binned = cost("sah-binned"), sweep = cost("sah-sweep");
        EXPECT_GT(median, 0);
        EXPECT_LE(binned, median);
        EXPECT_LE(sweep, median);
    }
}

/// The smallest number of triangles below an inner node of the tree.
std::uint32_t smallest_inner_node(const BuiltTree& tree) {
    std::uint32_t smallest = ~0u;
    const auto below = [&](auto& self, std::uint32_t i) -> std::uint32_t {
        const BvhNode& n = tree.nodes[i];
        if (n.is_leaf()) return n.count;
        const std::uint32_t count = self(self, n.index) + self(self, n.index + 1);
        smallest = std::min(smallest, count);
        return count;
    };
    below(below, 0);
    return smallest;
}

TEST(BvhSah, LeavesTestedAPackAtATimeArePricedPerPack) {
    // Every kernel tests a leaf four triangles at once, so the SAH prices a
    // leaf of up to four as one test: such a node costs less as a leaf than
    // any split (which costs a traversal step more) and is never split.
    const Mesh mesh = generate("sphere", 3000, 3, {{"bumps", "0.05"}});
    for (const std::string split : {"sah-binned", "sah-sweep"})
        for (const KernelInfo& k : kernel_table)
            EXPECT_GT(smallest_inner_node(built_tree(mesh, "bvh:split=" + split + ",kernel=" + k.name)), 4u)
                << split << " " << k.name;
}

TEST(BvhSah, CostOfTwoLeavesInClosedForm) {
    // Two unit triangles far apart on x, leaf=1: root box [0, 11] x [0, 1] x 0,
    // each leaf box [0, 1] x [0, 1] x 0. Half areas: root 11, leaves 1 each, so
    // the normalised cost is 1 (root) + 2 * (1/11) * 1.
    const Mesh mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {10, 0, 0}, {11, 0, 0}, {10, 1, 0}}, {{0, 1, 2}, {3, 4, 5}});
    for (const std::string& split : splits) {
        const auto bvh = make_accelerator("bvh:split=" + split + ",leaf=1", mesh);
        EXPECT_DOUBLE_EQ(bvh->stats().sah_cost, 1.0 + 2.0 / 11.0) << split;
        EXPECT_EQ(bvh->stats().max_depth, 1u);
    }
}

// ---------------------------------------------------------------------------
// The triangle pack's lanes against the scalar kernel they reproduce.

/// Bit for bit, so +0 and -0 (or two NaNs) are told apart as the brute-force
/// comparison of the agreement tests would.
bool same_bits(float a, float b) { return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b); }

/// Tests `ray` against the lanes of `run` (in [tmin, tmax]) and each lane's
/// triangle through the scalar Kernel: the same hits and the same t, u, v bit
/// for bit, padding lanes included. Returns the number of lanes hit.
template <class Kernel, int Packs>
std::size_t expect_run_matches_scalar(const typename Kernel::RayData& r, const PackRun<Packs>& run, float tmin,
                                      float tmax, const std::string& where) {
    const LaneHits<PackRun<Packs>::lanes> lanes = intersect(r, run, tmin, tmax);
    std::size_t hits = 0;
    for (int lane = 0; lane < PackRun<Packs>::lanes; ++lane) {
        TriangleHit h{};
        const bool scalar = Kernel::intersect(r, run.triangle(lane), tmin, tmax, h);
        EXPECT_EQ(bool(lanes.mask >> lane & 1), scalar) << where << " lane " << lane;
        if (!scalar) continue;
        ++hits;
        EXPECT_TRUE(same_bits(lanes.t[lane], h.t) && same_bits(lanes.u[lane], h.u) && same_bits(lanes.v[lane], h.v))
            << where << " lane " << lane << ": t " << lanes.t[lane] << " vs " << h.t;
    }
    return hits;
}

/// expect_run_matches_scalar on each of `packs` alone and on each two in a
/// row (the leaf loops test two at once); returns the lanes hit alone.
template <class Kernel>
std::size_t expect_lanes_match_scalar(const Ray& ray, std::span<const TrianglePack> packs, float tmin, float tmax,
                                      const std::string& where) {
    const auto r = Kernel::prepare(ray);
    std::size_t hits = 0;
    for (std::size_t k = 0; k < packs.size(); ++k)
        hits += expect_run_matches_scalar<Kernel>(r, PackRun<1>{&packs[k]}, tmin, tmax,
                                                  where + " pack " + std::to_string(k));
    for (std::size_t k = 0; k + 1 < packs.size(); ++k)
        expect_run_matches_scalar<Kernel>(r, PackRun<2>{&packs[k]}, tmin, tmax,
                                          where + " packs " + std::to_string(k) + "-" + std::to_string(k + 1));
    return hits;
}

/// `tris` packed four to a pack as a leaf packs them, the last pack padded.
std::vector<TrianglePack> packed(std::span<const Triangle> tris) {
    std::vector<TrianglePack> packs(packs_for(std::uint32_t(tris.size())), TrianglePack::padding());
    for (std::size_t i = 0; i < tris.size(); ++i)
        packs[i / TrianglePack::size].set(int(i % TrianglePack::size), tris[i], std::uint32_t(i));
    return packs;
}

/// The kernels with a pack test (leaves/leaf_triangles.h).
template <class Kernel>
class TrianglePackLanes : public ::testing::Test {};
using PackedKernels = ::testing::Types<MollerTrumboreFloat, Watertight, MollerTrumboreDouble, WatertightDouble>;
TYPED_TEST_SUITE(TrianglePackLanes, PackedKernels);

TYPED_TEST(TrianglePackLanes, MatchTheScalarKernelBitForBit) {
    static_assert(has_pack_test<TypeParam>);
    // Rays aimed at a triangle's vertices, edge points and interior (where
    // rounding decides), at near-parallel and exactly parallel angles, with
    // tmin/tmax windows ending at the hit; triangles of all scales, slivers,
    // a repeated vertex and exactly collinear ones.
    Random rng(41);
    const auto point = [&](double scale) {
        return Vec3f{float(rng.uniform(-1, 1) * scale), float(rng.uniform(-1, 1) * scale),
                     float(rng.uniform(-1, 1) * scale)};
    };
    std::size_t hits = 0, tested = 0;
    for (int round = 0; round < 3000; ++round) {
        Triangle tris[2 * TrianglePack::size];  // two packs: alone and as a pair
        for (Triangle& t : tris) {
            const double scale = std::pow(10.0, rng.uniform(-3, 3));
            t = {point(scale), point(scale), point(scale)};
            const int kind = int(rng.uniform(0, 8));
            if (kind == 0) t.p2 = t.p0;                              // repeated vertex
            if (kind == 1) t.p2 = t.p0 + (t.p1 - t.p0) * 2.0f;        // collinear (exactly, for most)
            if (kind == 2) t.p2 = t.p1 + Vec3f{1e-6f, 0, 0} * float(scale);  // sliver
        }
        const Triangle& target = tris[int(rng.uniform(0, std::size(tris)))];
        const double w1 = rng.uniform(), w2 = rng.uniform() * (1 - w1);
        const int aim = int(rng.uniform(0, 4));
        const Vec3f at = aim == 0   ? target.p1                                         // a vertex
                         : aim == 1 ? target.p0 + (target.p2 - target.p0) * float(w1)  // an edge
                                    : target.p0 + (target.p1 - target.p0) * float(w1) + (target.p2 - target.p0) * float(w2);
        Ray ray;
        ray.org = at + point(4.0);
        ray.dir = at - ray.org;
        if (aim == 3) ray.dir = target.p1 - target.p0;  // parallel to the triangle's plane
        const std::vector<TrianglePack> pack = packed(tris);
        for (int window = 0; window < 2; ++window) {
            const float tmin = window ? float(rng.uniform(0, 1)) : 0.0f, tmax = window ? 1.0f : INFINITY;
            hits += expect_lanes_match_scalar<TypeParam>(ray, pack, tmin, tmax, "round " + std::to_string(round));
            tested += std::size(tris);
        }
        if (::testing::Test::HasFailure()) return;
    }
    // One lane in eight is aimed at: a good share of the tests must be hits.
    EXPECT_GT(hits, tested / 40);
}

/// The watertight kernel's edge functions of `t` for `ray`, in float and
/// recomputed exactly: where the float ones are 0, the kernel decides in double.
auto edge_functions_of(const Ray& ray, const Triangle& t) {
    const auto r = Watertight::prepare(ray);
    const auto sheared = [&](const Vec3f& p) {
        const Vec3f d = Watertight::relative(r, p);
        return Watertight::shear(d.x, d.y, d.z, r.sx, r.sy);
    };
    const auto a = sheared(t.p0), b = sheared(t.p1), c = sheared(t.p2);
    return std::pair(Watertight::edge_functions(a, b, c), Watertight::exact_edge_functions(a, b, c));
}

TYPED_TEST(TrianglePackLanes, MatchOnRaysThroughSharedEdgesAndVertices) {
    // A 4 x 4 grid of unit squares in z = 0, two triangles each (eight packs),
    // and rays through its vertices and edge midpoints, straight down and
    // slanted on dyadic steps: the sheared coordinates come out exact, so the
    // watertight kernel's edge functions are exactly 0 there and it decides
    // them again in double. Every lane agrees with the scalar kernel, and the
    // watertight pack lets no such ray through the grid.
    constexpr int n = 4;
    std::vector<Triangle> tris;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const Vec3f p{float(i), float(j), 0}, x{1, 0, 0}, y{0, 1, 0};
            tris.push_back({p, p + x, p + x + y});
            tris.push_back({p, p + x + y, p + y});
        }
    const std::vector<TrianglePack> packs = packed(tris);
    std::size_t rays = 0, exact_zeros = 0;
    for (int i = 0; i <= 2 * n; ++i)
        for (int j = 0; j <= 2 * n; ++j) {
            const Vec3f at{0.5f * float(i), 0.5f * float(j), 0};  // vertices, edge midpoints, square centres
            for (const Vec3f dir : {Vec3f{0, 0, -1}, Vec3f{0.5f, 0.25f, -1}, Vec3f{-0.25f, 0.5f, 1}, Vec3f{1, 0.5f, 0.25f}}) {
                const Ray ray{at - dir, dir};
                const std::string where = "ray at (" + std::to_string(at.x) + ", " + std::to_string(at.y) + ")";
                const std::size_t hits = expect_lanes_match_scalar<TypeParam>(ray, packs, 0, INFINITY, where);
                ++rays;
                if constexpr (std::is_same_v<TypeParam, Watertight>) {
                    EXPECT_GT(hits, 0u) << where << " fell through";
                    for (const Triangle& t : tris) {
                        const auto e = edge_functions_of(ray, t).first;
                        exact_zeros += e.u == 0 || e.v == 0 || e.w == 0;
                    }
                }
            }
        }
    if constexpr (std::is_same_v<TypeParam, Watertight>) {
        EXPECT_GT(exact_zeros, rays);  // the double path ran
    }
}

TYPED_TEST(TrianglePackLanes, MatchOnRaysThroughAFansCentre) {
    // Six triangles around a shared vertex (two packs, the second one padded),
    // at float coordinates, and rays from all sides aimed at the centre, at
    // points on the shared edges and at the rim: rounding decides, and some
    // edge functions round to exactly 0 where double precision says they are
    // not. Every lane agrees with the scalar kernel, and the watertight pack
    // hits every ray aimed inside the fan (it is closed around its centre;
    // a ray aimed at the rim may pass just outside it).
    Random rng(47);
    std::size_t rounded_to_zero = 0;
    for (int round = 0; round < 400; ++round) {
        const Vec3f centre{float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2))};
        Vec3f rim[6];
        for (int k = 0; k < 6; ++k) {
            const double angle = (k + rng.uniform(-0.3, 0.3)) * 2 * M_PI / 6;
            rim[k] = centre + Vec3f{float(std::cos(angle)), float(std::sin(angle)), float(rng.uniform(-0.05, 0.05))};
        }
        std::vector<Triangle> tris;
        for (int k = 0; k < 6; ++k) tris.push_back({centre, rim[k], rim[(k + 1) % 6]});
        const std::vector<TrianglePack> packs = packed(tris);
        for (int aim = 0; aim < 3; ++aim) {
            const Vec3f& spoke = rim[int(rng.uniform(0, 6))];
            const Vec3f at = aim == 0 ? centre : aim == 1 ? centre + (spoke - centre) * float(rng.uniform()) : spoke;
            const Vec3f org = at + Vec3f{float(rng.uniform(-0.7, 0.7)), float(rng.uniform(-0.7, 0.7)),
                                         float(rng.uniform(0.5, 1)) * (rng.uniform() < 0.5 ? -1.0f : 1.0f)};
            const Ray ray{org, at - org};
            const std::string where = "round " + std::to_string(round) + " aim " + std::to_string(aim);
            const std::size_t hits = expect_lanes_match_scalar<TypeParam>(ray, packs, 0, INFINITY, where);
            if constexpr (std::is_same_v<TypeParam, Watertight>) {
                if (aim < 2) {
                    EXPECT_GT(hits, 0u) << where << " fell through";
                }
                for (const Triangle& t : tris) {
                    const auto [e, exact] = edge_functions_of(ray, t);
                    rounded_to_zero += (e.u == 0 && exact.u != 0) || (e.v == 0 && exact.v != 0) ||
                                       (e.w == 0 && exact.w != 0);
                }
            }
        }
        if (::testing::Test::HasFailure()) return;
    }
    if constexpr (std::is_same_v<TypeParam, Watertight>) {
        EXPECT_GT(rounded_to_zero, 0u);  // double decided some
    }
}

TYPED_TEST(TrianglePackLanes, PaddingLanesAreNeverHit) {
    // A pack of padding only, against rays from everywhere, through the
    // origin and along the axes: no lane is hit, as the scalar kernel says.
    const std::vector<TrianglePack> padding = {TrianglePack::padding()};
    Random rng(53);
    for (int i = 0; i < 200; ++i) {
        const Vec3f org = i % 2 ? Vec3f{0, 0, 0} : Vec3f{float(rng.normal()), float(rng.normal()), float(rng.normal())};
        Vec3f dir{float(rng.normal()), float(rng.normal()), float(rng.normal())};
        if (i % 3 == 0) dir = {float(rng.normal()), 0, 0};
        EXPECT_EQ(expect_lanes_match_scalar<TypeParam>({org, dir}, padding, -INFINITY, INFINITY, "ray " + std::to_string(i)),
                  0u);
    }
}

TEST(TrianglePack, LeavesOfSeveralPacksMatchBruteForce) {
    // The median splits only above `leaf`, so leaves hold 7 to 13 triangles:
    // two to four packs each, the last one padded.
    const Mesh& mesh = test_mesh("sphere");
    const std::vector<Ray> rays = random_rays(mesh, 1000, 43);
    const Answers& expected = cached_brute_answers("sphere", "mt", rays);
    for (const char* width : {"2", "8"}) {
        const auto bvh = make_accelerator(std::string("bvh:split=median,leaf=13,width=") + width, mesh);
        expect_identical(expected, answers(*bvh, rays), rays, bvh->spec());
    }
}

TEST(TrianglePack, PaddingLanesAreNeverHit) {
    // A leaf of one triangle has three padding lanes: rays through the origin
    // hit the real one, and with no real triangle there, nothing (a padding
    // hit would show as occlusion). For every kernel, packed or not.
    const Mesh one({{-1, -1, 0}, {1, -1, 0}, {0, 1, 0}}, {{0, 1, 2}});
    const Mesh away({{5, 5, 5}, {6, 5, 5}, {5, 6, 5}}, {{0, 1, 2}});
    for (const std::string& kernel : kernels) {
        const auto bvh = make_accelerator("bvh:kernel=" + kernel, one);
        const std::vector<Ray> rays = {{{0, 0, 1}, {0, 0, -1}}, {{0, 0, 0}, {0, 0, 1}}, {{0, 0, -2}, {0, 0, 1}}};
        const Answers a = answers(*bvh, rays);
        for (std::size_t i = 0; i < rays.size(); ++i) {
            ASSERT_TRUE(a.closest[i].found()) << kernel << " " << i;
            EXPECT_EQ(a.closest[i].prim, 0) << kernel << " " << i;
            EXPECT_EQ(a.closest[i].t, i == 1 ? 0.0f : std::abs(rays[i].org.z)) << kernel << " " << i;
        }
        const auto far = make_accelerator("bvh:kernel=" + kernel, away);
        const std::vector<Ray> through_origin = {{{-1, 0, 0}, {1, 0, 0}}, {{0, -1, 0}, {0, 1, 0}}};
        const Answers b = answers(*far, through_origin);
        for (std::size_t i = 0; i < through_origin.size(); ++i) {
            EXPECT_FALSE(b.closest[i].found()) << kernel << " " << i;
            EXPECT_EQ(b.any[i], 0) << kernel << " " << i;
        }
    }
}

// ---------------------------------------------------------------------------
// Counting build and spec errors.

TEST(BvhCounts, CountsMatchAOneLeafTreeAndStayBelowBruteForce) {
    const Mesh three({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 1, 2}, {0, 1, 2}});
    const auto leaf = make_accelerator("bvh:leaf=4", three);
    const std::vector<Ray> down = {{{0.2f, 0.2f, 1}, {0, 0, -1}}, {{0.2f, 0.2f, 1}, {0, 0, -1}}};
    TraversalCounts c;
    ASSERT_TRUE(leaf->count(down, Query::closest, c));
    EXPECT_EQ(c.rays, 2u);
    EXPECT_EQ(c.nodes_visited, 2u);
    EXPECT_EQ(c.triangles_tested, 6u);

    const Mesh& mesh = test_mesh("sphere");
    const std::vector<Ray> rays = random_rays(mesh, 500, 31);
    const auto bvh = make_accelerator("bvh", mesh);
    TraversalCounts closest, any;
    bvh->count(rays, Query::closest, closest);
    bvh->count(rays, Query::any, any);
    EXPECT_GT(closest.nodes_per_ray(), 1.0);
    EXPECT_LT(closest.triangles_per_ray(), double(mesh.size()) / 20);
    EXPECT_LE(any.triangles_tested, closest.triangles_tested);
}

TEST(BvhSpec, BadValuesNameTheKey) {
    const Mesh& mesh = test_mesh("flat");
    for (const char* bad : {"bvh:split=middle", "bvh:bins=1", "bvh:bins=x", "bvh:leaf=0", "bvh:robust=2",
                            "bvh:width=3", "bvh:kernel=mt32"}) {
        try {
            make_accelerator(bad, mesh);
            ADD_FAILURE() << bad << " was accepted";
        } catch (const SpecError& e) {
            const std::string key(std::string(bad).substr(4, std::string(bad).find('=') - 4));
            EXPECT_NE(std::string(e.what()).find("'" + key + "'"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
