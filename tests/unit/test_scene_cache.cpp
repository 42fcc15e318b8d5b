// The scene cache: a description made once is read back without making it
// again, any change to the description makes it again, a damaged entry is a
// miss (and is replaced), a failed make leaves nothing behind, and what comes
// back is bit for bit what went in.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <unistd.h>

#include "datasets_gen/generators/generator.h"
#include "datasets_gen/scene_cache.h"

namespace raybench {
namespace {

namespace fs = std::filesystem;

/// A fresh, empty cache folder per test, removed afterwards.
class SceneCacheTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("raybench-cache-test-" + std::to_string(::getpid()) + "-" + info->name());
        fs::remove_all(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::vector<fs::path> files() const {
        std::vector<fs::path> out;
        for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path());
        return out;
    }
    /// The one entry file of the cache.
    fs::path only_entry() const {
        const auto f = files();
        EXPECT_EQ(f.size(), 1u);
        return f.empty() ? fs::path() : f.front();
    }

    fs::path dir_;
};

Mesh test_mesh(std::uint64_t seed) {
    // With degenerate triangles, which must keep their indices and be found
    // again by the loaded mesh.
    return generate("sphere", 300, seed, {{"bumps", "0.2"}, {"degenerate", "0.1"}, {"offset", "0.1"}});
}

bool same_mesh(const Mesh& a, const Mesh& b) { return a.vertices() == b.vertices() && a.indices() == b.indices(); }

/// A counted make function, as the bench's `prepare` passes.
struct CountedMesh {
    std::uint64_t seed;
    int calls = 0;
    Mesh operator()() {
        ++calls;
        return test_mesh(seed);
    }
};

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST_F(SceneCacheTest, SameDescriptionIsReadBackWithoutMakingIt) {
    CountedMesh make{1};
    const std::string d = "generator=sphere|tris=300|seed=1";
    SceneCache cache(dir_);
    const Mesh first = cache.mesh(d, std::ref(make));
    const Mesh second = cache.mesh(d, std::ref(make));
    EXPECT_EQ(make.calls, 1);
    EXPECT_EQ(cache.misses_count(), 1u);
    EXPECT_EQ(cache.hits_count(), 1u);
    EXPECT_TRUE(same_mesh(first, second));
    // Another cache on the same folder (a later run) finds it too.
    SceneCache later(dir_);
    EXPECT_TRUE(same_mesh(later.mesh(d, std::ref(make)), first));
    EXPECT_EQ(make.calls, 1);
    EXPECT_EQ(later.hits_count(), 1u);
}

TEST_F(SceneCacheTest, AnyChangeToTheDescriptionMakesItAgain) {
    SceneCache cache(dir_);
    int calls = 0;
    const auto make = [&] {
        ++calls;
        return std::vector<Ray>{{{1, 2, 3}, {0, 0, 1}}};
    };
    const std::string base = "generator=sphere|tris=300|seed=1|rays=random|count=10";
    cache.rays(base, make);
    for (const char* d : {"generator=sphere|tris=301|seed=1|rays=random|count=10",
                          "generator=sphere|tris=300|seed=2|rays=random|count=10",
                          "generator=sphere|tris=300|seed=1|rays=camera|count=10",
                          "generator=sphere|tris=300|seed=1|rays=random|count=11",
                          "generator=sphere|tris=300|seed=1|rays=random|count=10|bumps=0.1"})
        cache.rays(d, make);
    EXPECT_EQ(calls, 6);
    cache.rays(base, make);
    EXPECT_EQ(calls, 6);
    EXPECT_EQ(files().size(), 6u);
}

TEST_F(SceneCacheTest, AnEntryStoredUnderAnotherDescriptionIsAMiss) {
    // What a hash collision looks like: the file at b's name holds a's entry.
    SceneCache cache(dir_);
    const std::vector<std::uint8_t> a{1, 2, 3}, b{4, 5};
    cache.flags("a", [&] { return a; });
    const fs::path a_file = only_entry();
    cache.flags("b", [&] { return b; });
    fs::path b_file;
    for (const fs::path& f : files())
        if (f != a_file) b_file = f;
    fs::copy_file(a_file, b_file, fs::copy_options::overwrite_existing);
    int calls = 0;
    EXPECT_EQ(cache.flags("b", [&] { ++calls; return b; }), b);
    EXPECT_EQ(calls, 1);
}

/// Damages the entry with `damage`, then checks that the cache makes the data
/// again, returns it, and replaces the entry so the next lookup is a hit.
template <class Damage>
void expect_damage_is_a_miss(const fs::path& dir, Damage damage, const char* what) {
    SCOPED_TRACE(what);
    fs::remove_all(dir);
    CountedMesh make{3};
    const std::string d = "generator=sphere|seed=3";
    {
        SceneCache cache(dir);
        cache.mesh(d, std::ref(make));
    }
    fs::path entry;
    for (const auto& e : fs::directory_iterator(dir)) entry = e.path();
    damage(entry);
    SceneCache cache(dir);
    EXPECT_TRUE(same_mesh(cache.mesh(d, std::ref(make)), test_mesh(3)));
    EXPECT_EQ(make.calls, 2);
    EXPECT_TRUE(same_mesh(SceneCache(dir).mesh(d, std::ref(make)), test_mesh(3)));
    EXPECT_EQ(make.calls, 2) << "the damaged entry was not replaced";
}

void flip_byte(const fs::path& file, std::uintmax_t at) {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(std::streamoff(at));
    const char c = char(f.get());
    f.seekp(std::streamoff(at));
    f.put(char(c ^ 0x10));
}

TEST_F(SceneCacheTest, ACorruptedOrTruncatedEntryIsAMissAndIsReplaced) {
    expect_damage_is_a_miss(dir_, [](const fs::path& f) { fs::resize_file(f, fs::file_size(f) / 2); }, "truncated");
    expect_damage_is_a_miss(dir_, [](const fs::path& f) { fs::resize_file(f, fs::file_size(f) - 1); }, "last byte cut");
    expect_damage_is_a_miss(dir_, [](const fs::path& f) { fs::resize_file(f, 0); }, "empty");
    expect_damage_is_a_miss(dir_, [](const fs::path& f) { flip_byte(f, 0); }, "magic");
    // A byte of the payload: a vertex coordinate or an index in the middle.
    expect_damage_is_a_miss(dir_, [](const fs::path& f) { flip_byte(f, fs::file_size(f) / 2); }, "payload");
    expect_damage_is_a_miss(dir_, [](const fs::path& f) { flip_byte(f, fs::file_size(f) - 20); }, "an index");
    expect_damage_is_a_miss(
        dir_, [](const fs::path& f) { std::ofstream(f, std::ios::app | std::ios::binary) << "trailing"; },
        "trailing bytes");
    expect_damage_is_a_miss(dir_, [](const fs::path& f) { std::ofstream(f, std::ios::binary) << "not a cache entry"; },
                            "garbage");
}

TEST_F(SceneCacheTest, AFailedMakeLeavesNoEntryAndNoTemporaryFile) {
    SceneCache cache(dir_);
    EXPECT_THROW(cache.mesh("fails", []() -> Mesh { throw std::runtime_error("generator failed"); }),
                 std::runtime_error);
    EXPECT_TRUE(files().empty());
    int calls = 0;
    cache.hits("works", [&] {
        ++calls;
        return std::vector<Hit>{{1.5f, 7, 0.25f, 0.5f}};
    });
    cache.mesh("fails", [&] { ++calls; return test_mesh(1); });  // the failure was not cached either
    EXPECT_EQ(calls, 2);
    for (const fs::path& f : files()) EXPECT_EQ(f.extension(), ".bin") << f << " is not an entry";
    EXPECT_EQ(files().size(), 2u);
}

TEST_F(SceneCacheTest, DataRoundTripsBitForBit) {
    const Mesh mesh = test_mesh(5);
    ASSERT_GT(mesh.degenerate_count(), 0u);
    const std::vector<Ray> rays{{{1, -0.0f, 3e-38f}, {0, -0.0f, 1}, 0.5f, INFINITY},
                                {{-1e30f, 2, 3}, {1e-7f, 2, 3}, -0.0f, 1.0f},
                                {{NAN, 0, 0}, {1, 1, 1}, 0, NAN}};
    const std::vector<Hit> hits{{1.25f, 3, 0.1f, 0.2f}, Hit{}, {0.0f, 0, 1.0f, 0.0f}};
    const std::vector<std::uint8_t> flags{0, 1, 1, 0, 255};
    {
        SceneCache cache(dir_);
        cache.mesh("m", [&] { return mesh; });
        cache.rays("r", [&] { return rays; });
        cache.hits("h", [&] { return hits; });
        cache.flags("f", [&] { return flags; });
        cache.rays("empty", [] { return std::vector<Ray>{}; });
    }
    SceneCache cache(dir_);
    const auto never = [](auto value) {
        return [value]() -> decltype(value) { throw std::logic_error("made again"); };
    };
    const Mesh m = cache.mesh("m", never(Mesh()));
    EXPECT_EQ(m.vertices(), mesh.vertices());
    EXPECT_EQ(m.indices(), mesh.indices());
    EXPECT_EQ(m.degenerate_count(), mesh.degenerate_count());
    for (std::size_t t = 0; t < mesh.size(); ++t) ASSERT_EQ(m.is_degenerate(t), mesh.is_degenerate(t)) << t;

    const std::vector<Ray> r = cache.rays("r", never(std::vector<Ray>{}));
    ASSERT_EQ(r.size(), rays.size());
    for (std::size_t i = 0; i < r.size(); ++i)
        for (int a = 0; a < 3; ++a) {
            EXPECT_TRUE(same_bits(r[i].org[a], rays[i].org[a]));
            EXPECT_TRUE(same_bits(r[i].dir[a], rays[i].dir[a]));
            EXPECT_TRUE(same_bits(r[i].tmin, rays[i].tmin));
            EXPECT_TRUE(same_bits(r[i].tmax, rays[i].tmax));
        }
    const std::vector<Hit> h = cache.hits("h", never(std::vector<Hit>{}));
    ASSERT_EQ(h.size(), hits.size());
    for (std::size_t i = 0; i < h.size(); ++i) {
        EXPECT_EQ(h[i].prim, hits[i].prim);
        EXPECT_TRUE(same_bits(h[i].t, hits[i].t) && same_bits(h[i].u, hits[i].u) && same_bits(h[i].v, hits[i].v));
    }
    EXPECT_EQ(cache.flags("f", never(std::vector<std::uint8_t>{})), flags);
    EXPECT_TRUE(cache.rays("empty", never(std::vector<Ray>{})).empty());
    EXPECT_EQ(cache.misses_count(), 0u);
    EXPECT_EQ(cache.hits_count(), 5u);
}

}  // namespace
}  // namespace raybench
