// The RAYS CSV: bit-exact round trips (special values included), parsing
// checked against strtof, and an error naming file, line and column for every
// kind of bad file.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "datasets_gen/rays/ray_io.h"

using namespace raybench;
namespace fs = std::filesystem;

namespace {

class RayIO : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("raybench_ray_io_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string path(const std::string& name) const { return (dir_ / name).string(); }
    std::string write_file(const std::string& name, const std::string& text) const {
        std::ofstream(path(name), std::ios::binary) << text;
        return path(name);
    }
    static std::string read_error(const std::string& file) {
        try {
            read_rays(file);
        } catch (const RayFileError& e) {
            return e.what();
        }
        return "";
    }

    fs::path dir_;
};

std::array<float, 8> fields_of(const Ray& r) {
    return {r.org.x, r.org.y, r.org.z, r.dir.x, r.dir.y, r.dir.z, r.tmin, r.tmax};
}

/// Same float, bit for bit, except that any NaN matches any NaN of the same
/// sign (the payload is not part of the format).
void expect_same(float a, float b, const std::string& where) {
    if (std::isnan(a)) {
        EXPECT_TRUE(std::isnan(b)) << where;
        EXPECT_EQ(std::signbit(a), std::signbit(b)) << where;
    } else {
        EXPECT_EQ(std::bit_cast<std::uint32_t>(a), std::bit_cast<std::uint32_t>(b)) << where << ": " << a << " vs " << b;
    }
}

TEST_F(RayIO, RoundTripIsBitExactIncludingSpecialValues) {
    const float inf = INFINITY;
    std::vector<Ray> rays = {
        {{-0.0f, 0.0f, 1e-45f}, {inf, -inf, NAN}, -0.0f, inf},
        {{3.4028235e38f, -3.4028235e38f, 1.17549435e-38f}, {0.1f, 1.0f / 3.0f, -NAN}, 1e-30f, 16777217.0f},
        {{1, 2, 3}, {0, 0, -1}, 2.5f, 2.5f},
    };
    std::mt19937 rng(11);
    std::uniform_int_distribution<std::uint32_t> bits;
    while (rays.size() < 200) {
        std::array<float, 8> v;
        for (float& x : v) x = std::bit_cast<float>(bits(rng));  // any pattern, NaNs and infinities included
        rays.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6], v[7]});
    }
    const std::string file = path("rays.csv");
    write_rays(rays, file);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);  // no temporary left
    const std::vector<Ray> back = read_rays(file);
    ASSERT_EQ(back.size(), rays.size());
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const auto a = fields_of(rays[i]), b = fields_of(back[i]);
        for (std::size_t c = 0; c < a.size(); ++c)
            expect_same(b[c], a[c], "ray " + std::to_string(i) + " field " + std::to_string(c));
    }
}

TEST_F(RayIO, ParsesLikeStrtofAndDefaultsTheBounds) {
    // Six columns: tmin and tmax default to 0 and +inf. Every spelling is
    // checked against the C library's strtof, an independent parser.
    const std::vector<std::string> values = {"inf", "-inf", "nan", "-0", "+1.5", "1e-45", "0.1",
                                             "3.4028235e38", "-2.5E-3", "16777217", "infinity", "7"};
    std::string text = "ox,oy,oz,dx,dy,dz\r\n";
    for (std::size_t i = 0; i < values.size(); i += 6) {
        for (std::size_t c = 0; c < 6; ++c) text += (c ? ", " : "") + values[i + c];
        text += "\r\n";
    }
    const std::vector<Ray> rays = read_rays(write_file("six.csv", text + "\n"));
    ASSERT_EQ(rays.size(), values.size() / 6);
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const auto f = fields_of(rays[i]);
        for (std::size_t c = 0; c < 6; ++c)
            expect_same(f[c], std::strtof(values[6 * i + c].c_str(), nullptr), values[6 * i + c]);
        expect_same(f[6], 0.0f, "default tmin");
        expect_same(f[7], INFINITY, "default tmax");
    }
}

TEST_F(RayIO, WritingIntoAMissingFolderFailsAndLeavesNothing) {
    EXPECT_THROW(write_rays({Ray{}}, path("no/such/folder/rays.csv")), std::runtime_error);
    EXPECT_TRUE(fs::is_empty(dir_));
}

struct BadFile {
    const char* name;
    std::string content;
    std::vector<std::string> message;  // substrings the error must contain (besides the file name)
};

class BadRayFile : public RayIO, public ::testing::WithParamInterface<BadFile> {};

TEST_P(BadRayFile, IsAnErrorNamingFileLineAndColumn) {
    const BadFile& bad = GetParam();
    const std::string e = read_error(write_file(bad.name, bad.content));
    ASSERT_FALSE(e.empty()) << bad.name << " was read without error";
    EXPECT_NE(e.find(bad.name), std::string::npos) << e;
    for (const std::string& part : bad.message) EXPECT_NE(e.find(part), std::string::npos) << e;
    EXPECT_LT(e.size(), path(bad.name).size() + 240) << "a one-line message, whatever the file holds";
}

const std::string header = "ox,oy,oz,dx,dy,dz\n";

INSTANTIATE_TEST_SUITE_P(
    Malformed, BadRayFile,
    ::testing::Values(
        BadFile{"empty.csv", "", {"empty"}},
        BadFile{"blank.csv", "\n \n", {"empty"}},
        BadFile{"header.csv", "x,y,z,dx,dy,dz\n0,0,0,1,0,0\n", {"line 1", "header", "x,y,z"}},
        BadFile{"seven.csv", "ox,oy,oz,dx,dy,dz,tmin\n", {"line 1", "header"}},
        BadFile{"order.csv", "ox,oy,oz,dx,dy,dz,tmax,tmin\n", {"line 1", "header"}},
        BadFile{"noheader.csv", "0,0,0,1,0,0\n", {"line 1", "header"}},
        BadFile{"short.csv", header + "0,0,0,1,0,0\n0,0,0,1,0\n", {"line 3", "5 fields", "6"}},
        BadFile{"long.csv", header + "0,0,0,1,0,0,0,1\n", {"line 2", "8 fields"}},
        BadFile{"word.csv", header + "0,0,0,1,0,0\n0,0,0,1,0,0\n0,0,0,1,0,0\n0,0,0,1,abc,0\n", {"line 5", "column dy", "'abc'"}},
        BadFile{"tail.csv", "ox,oy,oz,dx,dy,dz,tmin,tmax\n0,0,0,1,0,0,0,1x\n", {"line 2", "column tmax", "'1x'"}},
        BadFile{"hole.csv", header + "0,,0,1,0,0\n", {"line 2", "column oy", "''"}},
        BadFile{"range.csv", header + "1e39,0,0,1,0,0\n", {"line 2", "column ox", "'1e39'", "range"}},
        // What a message echoes of the file is short and printable.
        BadFile{"token.csv", header + "0,0,0,1,0," + std::string(100000, '7') + "x\n",
                {"line 2", "column dz", "'7777", "...' (100001 bytes)"}},
        // Refused as it is read, long before the line's end: a one-line file is not read whole.
        BadFile{"long_line.csv", header + std::string(std::size_t(5) << 20, '1'),
                {"line 2", "longer than 4194304 bytes", "'1111", "not a rays CSV file"}},
        BadFile{"binary.csv", std::string("\x89PNG\r\n\x1a\n\0\0", 10), {"line 1", "'\\x89PNG'"}}),
    [](const ::testing::TestParamInfo<BadFile>& info) {
        std::string name = info.param.name;
        for (char& c : name)
            if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
        return name;
    });

TEST_F(RayIO, MissingFileIsAnError) {
    const std::string e = read_error(path("absent.csv"));
    EXPECT_NE(e.find("absent.csv"), std::string::npos) << e;
    EXPECT_NE(e.find("no such file"), std::string::npos) << e;
}

}  // namespace
