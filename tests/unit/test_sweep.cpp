// Sweep files: expansion, names, shards, every class of bad file, and the
// interleaved order of the repetitions.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "harness/bench/interleave.h"
#include "harness/bench/run.h"
#include "harness/bench/sweep.h"

using namespace raybench;

namespace {

class SweepFile : public ::testing::Test {
protected:
    std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                ("raybench-sweep-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                 "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    void SetUp() override { std::filesystem::create_directories(dir); }
    void TearDown() override { std::filesystem::remove_all(dir); }

    std::string write(const std::string& text) {
        const std::string path = (dir / "sweep.toml").string();
        std::ofstream(path) << text;
        return path;
    }
    /// The SweepError message for `text`, or "" if it loads.
    std::string error_of(const std::string& text) {
        try {
            load_sweep(write(text));
        } catch (const SweepError& e) {
            return e.what();
        }
        return "";
    }
};

const std::string good_run = R"([run]
accels = ["brute", "bvh:split=median", "kdtree:split=sah"]
queries = ["closest", "any"]
threads = [1, 2]
repetitions = 2
)";

const std::string two_scenes = R"(
[[scene]]
name = "sphere"
generator = "sphere"
tris = [100, 1000, 10_000]
set = { bumps = 0.05 }
rays = "random"
ray_count = 500
seed = 3

[[scene]]
name = "flat"
generator = "terrain"
tris = 2000
rays = "camera"
)";

TEST_F(SweepFile, ExpandsEveryCombinationWithStableNames) {
    const Sweep sweep = load_sweep(write(good_run + two_scenes));
    ASSERT_EQ(sweep.scenes.size(), 2u);
    EXPECT_EQ(sweep.scenes[0].tris, (std::vector<std::size_t>{100, 1000, 10000}));
    EXPECT_EQ(sweep.scenes[1].ray_count, 100000u);  // default
    EXPECT_EQ(sweep.sha256.size(), 64u);
    const auto cases = expand(sweep);
    // (3 + 1 sizes) x 3 accels x 2 queries x 2 thread counts
    ASSERT_EQ(cases.size(), 4u * 3 * 2 * 2);
    EXPECT_EQ(cases.front().name(), "sphere/100/random/brute/closest/1");
    EXPECT_EQ(cases.back().name(), "flat/2000/camera/kdtree:split=sah/any/2");
    std::set<std::string> names;
    for (const BenchCase& c : cases) names.insert(c.name());
    EXPECT_EQ(names.size(), cases.size());
}

TEST_F(SweepFile, SimplificationRatiosMultiplyTheScenesEntries) {
    const Sweep sweep = load_sweep(write(good_run + R"(
[[scene]]
name = "coarse"
generator = "sphere"
tris = 1000
simplify = [1, 0.5, 0.125]
)"));
    const auto cases = expand(sweep);
    ASSERT_EQ(cases.size(), 3u * 3 * 2 * 2);
    EXPECT_EQ(cases.front().name(), "coarse/1000/random/brute/closest/1");
    EXPECT_EQ(cases.back().name(), "coarse@0.125/1000/random/kdtree:split=sah/any/2");
    EXPECT_NE(error_of(good_run + "[[scene]]\nname = \"c\"\ngenerator = \"sphere\"\nsimplify = [0]\n"), "");
    EXPECT_NE(error_of(good_run + "[[scene]]\nname = \"c@1\"\ngenerator = \"sphere\"\n"), "");
}

// The engines are what this sweep's needs select between, and what the
// shipped sweeps measure against: compiled only where they are.
#if RAYBENCH_WITH_EMBREE && RAYBENCH_WITH_CGAL
TEST_F(SweepFile, DeclaredNeedsSelectWhatCanMeetThem) {
    const std::string run = R"([run]
accels = ["bvh:split=sah-binned", "bvh:split=sah-binned,kernel=wt", "kdtree:split=sah,kernel=wt64",
          "embree:quality=medium,robust=1", "cgal"]
queries = ["closest", "any"]
)";
    const Sweep sweep = load_sweep(write(run + R"(
[[scene]]
name = "exact"
generator = "sphere"
needs = { query = "any", max_error = 0, rays = 1e8 }

[[scene]]
name = "loose"
generator = "sphere"
needs = { max_error = 1e-3 }
)"));
    const SceneNeeds& exact = sweep.scenes[0].needs;
    ASSERT_TRUE(exact.query && exact.max_error && exact.rays);
    EXPECT_EQ(*exact.query, Query::any);
    EXPECT_EQ(*exact.max_error, 0.0);
    EXPECT_EQ(*exact.rays, 1e8);
    std::set<std::string> kept;
    for (const BenchCase& c : select_cases(sweep, "", Shard{}, true)) kept.insert(c.name());
    // Exact any-hit: the watertight kernels and CGAL's exact predicates only.
    EXPECT_EQ(kept.count("exact/10000/random/bvh:split=sah-binned,kernel=wt/any/1"), 1u);
    EXPECT_EQ(kept.count("exact/10000/random/kdtree:split=sah,kernel=wt64/any/1"), 1u);
    EXPECT_EQ(kept.count("exact/10000/random/cgal/any/1"), 1u);
    EXPECT_EQ(kept.count("exact/10000/random/bvh:split=sah-binned/any/1"), 0u);
    EXPECT_EQ(kept.count("exact/10000/random/embree:quality=medium,robust=1/any/1"), 0u);
    EXPECT_EQ(kept.count("exact/10000/random/cgal/closest/1"), 0u);
    // A tolerance admits everything, both queries.
    EXPECT_EQ(select_cases(sweep, "^loose/", Shard{}, true).size(), 5u * 2);
    EXPECT_EQ(kept.size(), 3u + 10u);
    EXPECT_EQ(select_cases(sweep, "", Shard{}, false).size(), 2u * 5 * 2);

    const std::string scene = "[[scene]]\nname = \"s\"\ngenerator = \"sphere\"\n";
    EXPECT_NE(error_of(run + scene + "needs = { query = \"nearest\" }\n").find("unknown query 'nearest'"),
              std::string::npos);
    EXPECT_NE(error_of(run + scene + "needs = { max_error = 2 }\n").find("fraction in [0, 1]"), std::string::npos);
    EXPECT_NE(error_of(run + scene + "needs = { speed = 1 }\n").find("unknown key 'speed' in 'needs'"),
              std::string::npos);
    EXPECT_NE(error_of(run + scene + "needs = 3\n").find("'needs' must be a table"), std::string::npos);
}
#endif

TEST_F(SweepFile, AScenesOwnAccelsReplaceTheRunsList) {
    const Sweep sweep = load_sweep(write(good_run + R"(
[[scene]]
name = "only-brute"
generator = "sphere"
accels = ["brute:kernel=wt"]
)"));
    const auto cases = expand(sweep);
    ASSERT_EQ(cases.size(), 1u * 2 * 2);
    for (const BenchCase& c : cases) EXPECT_EQ(c.accel, "brute:kernel=wt");
    const std::string e = error_of(good_run + "[[scene]]\nname = \"s\"\ngenerator = \"sphere\"\naccels = [\"x\"]\n");
    EXPECT_NE(e.find("sweep.toml:9: accels: unknown accelerator 'x'"), std::string::npos) << e;
}

TEST_F(SweepFile, ShardsAreDisjointAndCoverTheSweep) {
    const Sweep sweep = load_sweep(write(good_run + two_scenes));
    const auto all = expand(sweep);
    for (int n : {1, 2, 3, 7, 100}) {
        std::multiset<std::string> seen;
        for (int i = 1; i <= n; ++i)
            for (const BenchCase& c : select_cases(sweep, "", Shard{i, n})) seen.insert(c.name());
        EXPECT_EQ(seen.size(), all.size()) << n << " shards";
        for (const BenchCase& c : all) EXPECT_EQ(seen.count(c.name()), 1u) << c.name();
    }
}

TEST_F(SweepFile, FilterSelectsByRegex) {
    const Sweep sweep = load_sweep(write(good_run + two_scenes));
    for (const BenchCase& c : select_cases(sweep, "^flat/.*/any/", Shard{}))
        EXPECT_EQ(c.name().rfind("flat/", 0), 0u) << c.name();
    EXPECT_EQ(select_cases(sweep, "^flat/.*/any/", Shard{}).size(), 3u * 2);
    EXPECT_THROW(select_cases(sweep, "([", Shard{}), std::invalid_argument);
}

TEST(Shard, ParsesOnlyValidFractions) {
    EXPECT_EQ(Shard::parse("2/5").index, 2);
    EXPECT_EQ(Shard::parse("2/5").count, 5);
    for (const char* bad : {"0/2", "3/2", "1/0", "1", "a/b", "1/2x", "-1/2"})
        EXPECT_THROW(Shard::parse(bad), std::invalid_argument) << bad;
}

/// Each bad file must fail with the file, the line and what is wrong.
TEST_F(SweepFile, BadFilesNameTheFileLineAndKey) {
    struct Case {
        std::string text, expected_fragment;
        int line;
    };
    const std::string scene = "[[scene]]\nname = \"s\"\ngenerator = \"sphere\"\n";
    const std::vector<Case> cases = {
        {"[run]\naccels = [\"brute\"]\nacels = 1\n" + scene, "unknown key 'acels' in [run]", 3},
        {"[run]\naccels = [\"bvh:split=foo\"]\n" + scene, "accelerator 'bvh': bad value 'foo' for 'split'", 2},
        {"[run]\naccels = [\"nosuch\"]\n" + scene, "unknown accelerator 'nosuch'", 2},
        {"[run]\naccels = [\"brute\"]\nthreads = \"two\"\n" + scene, "'threads' must be", 3},
        {"[run]\naccels = [\"brute\"]\nqueries = [\"nearest\"]\n" + scene, "unknown query 'nearest'", 3},
        {"[run]\naccels = [\"brute\"]\nrepetitions = 0\n" + scene, "'repetitions' must be at least 1", 3},
        {"[run]\naccels = [\"brute\"]\n[[scene]]\nname = \"s\"\ngenerator = \"cube\"\n", "unknown generator 'cube'", 5},
        {"[run]\naccels = [\"brute\"]\n" + scene + "set = { bumpz = 1 }\n", "unknown parameter 'bumpz'", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "set = { bumps = 7 }\n", "generator 'sphere': bad value '7' for 'bumps', expected a number in [0, 0.5]", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "set = { bumps = \"big\" }\n", "must be a number", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "tris = -5\n", "'tris' must be in [1, 100000000]", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "tris = [10, 100000001]\n", "'tris' must be in [1, 100000000]", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "ray_count = 500000000\n", "'ray_count' must be in [1, 100000000]", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "tris = [100, \"many\"]\n", "every item of 'tris'", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "rays = \"lasers\"\n", "unknown ray kind 'lasers'", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "colour = 1\n", "unknown key 'colour' in [[scene]]", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "rays = \"inside\"\nray_set = { aim = \"edges\" }\n",
         "ray kind 'inside': bad value 'edges' for 'aim', expected one of random, features", 7},
        {"[run]\naccels = [\"brute\"]\n" + scene + "ray_set = { aim = \"features\" }\n",
         "ray kind 'random': unknown parameter 'aim', expected none", 6},
        {"[run]\naccels = [\"brute\"]\n" + scene + "mesh = \"x.ply\"\n", "exactly one of 'generator' and 'mesh'", 3},
        {"[run]\naccels = [\"brute\"]\n" + scene + scene, "scene name 's' used twice", 6},
        {"[run]\naccels = [\"brute\"]\n", "at least one [[scene]]", 0},
        {scene, "missing [run]", 0},
        {"[run]\naccels = [\"brute\"\n", "", 2},  // malformed TOML: toml++'s own message
        {"[runn]\n", "unknown key 'runn' in the sweep file", 1},
    };
    for (const Case& c : cases) {
        const std::string e = error_of(c.text);
        ASSERT_NE(e, "") << c.text;
        EXPECT_NE(e.find("sweep.toml"), std::string::npos) << e;
        EXPECT_NE(e.find(c.expected_fragment), std::string::npos) << e;
        if (c.line > 0) {
            EXPECT_NE(e.find("sweep.toml:" + std::to_string(c.line) + ":"), std::string::npos) << e;
        }
    }
}

TEST_F(SweepFile, MissingFileIsAnError) {
    EXPECT_THROW(load_sweep((dir / "nope.toml").string()), SweepError);
}

#if RAYBENCH_WITH_EMBREE && RAYBENCH_WITH_CGAL
TEST(ShippedSweeps, AllLoad) {
    for (const char* name : {"quick", "nightly", "full", "tradeoff"}) {
        const std::string path = std::string(RAYBENCH_SOURCE_DIR) + "/scripts/sweeps/" + name + ".toml";
        EXPECT_NO_THROW(load_sweep(path)) << path;
        EXPECT_FALSE(expand(load_sweep(path)).empty()) << path;
    }
}
#endif

}  // namespace

TEST(InterleavedOrder, EachCaseRepeatedWithinItsSceneInASeededOrder) {
    // Cases 0-2 share a scene, 3 is alone, 4-5 share another.
    const std::vector<std::size_t> group = {0, 0, 0, 3, 4, 4};
    const int repetitions = 4;
    std::set<std::vector<std::size_t>> orders;
    bool interleaved = false;
    for (std::uint64_t seed = 0; seed < 20; ++seed) {
        const std::vector<std::size_t> order = interleaved_order(group, repetitions, seed);
        EXPECT_EQ(order, interleaved_order(group, repetitions, seed)) << "seed " << seed;
        ASSERT_EQ(order.size(), group.size() * repetitions);
        // Scenes one after another, in the sweep's order, each case of a
        // scene `repetitions` times inside that scene's block.
        for (std::size_t slot = 0; slot < order.size(); ++slot) {
            const std::size_t scene_block = slot < 12 ? 0 : slot < 16 ? 3 : 4;
            EXPECT_EQ(group[order[slot]], scene_block) << "seed " << seed << " slot " << slot;
        }
        for (std::size_t i = 0; i < group.size(); ++i)
            EXPECT_EQ(std::count(order.begin(), order.end(), i), repetitions) << "case " << i;
        // Interleaved: some case's repetitions are not all next to each other.
        for (std::size_t slot = 1; slot + 1 < 12; ++slot)
            interleaved |= order[slot] != order[slot - 1] && std::count(order.begin() + long(slot), order.begin() + 12,
                                                                        order[slot - 1]) > 0;
        orders.insert(order);
    }
    EXPECT_TRUE(interleaved);
    EXPECT_GT(orders.size(), 15u) << "the seed barely changes the order";
}
