// The stability catalogue at its small size on every default configuration:
// nothing crashes, and the properties DESIGN.md promises hold where the
// conventions promise them (watertight kernels do not leak on closed or
// exactly-constructed meshes, robust traversals lose nothing brute force
// finds, degenerate triangles and untraceable rays are never hit, interval
// ends are included).
#include <gtest/gtest.h>

#include <cmath>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "accels/spec.h"
#include "harness/stability/run.h"
#include "harness/stability/table.h"

namespace raybench {
namespace {

const StabilityReport& small_report() {
    static const StabilityReport report = run_stability(default_stability_configurations(), CaseSize::small);
    return report;
}

bool in_house(const std::string& configuration) { return info_of(parse_spec(configuration)).traits.in_house; }

std::string kernel_of(const std::string& configuration) { return parse_spec(configuration).get("kernel"); }

const CaseReport& case_report(const std::string& id) {
    for (const CaseReport& c : small_report().cases)
        if (c.info->id == id) return c;
    throw std::runtime_error("no case " + id);
}

TEST(Stability, TheHitPointErrorIsInFloatUlpsOfTheLargestCoordinate) {
    const float next_to_one = std::nextafter(1.0f, 2.0f);  // 1 + 2^-23
    // One ulp of 1 along a unit direction; along a direction of length 2 the
    // point (0, 2, 0) is one ulp of 2 away.
    EXPECT_EQ(t_error_ulps(Ray{{0, 0, 0}, {1, 0, 0}}, next_to_one, 1), 1);
    EXPECT_EQ(t_error_ulps(Ray{{0, 0, 0}, {0, 2, 0}}, next_to_one, 1), 1);
    // The origin counts as much as the hit point: from x = -4 to x = 4,
    // 2^-20 is two ulps of 4.
    EXPECT_EQ(t_error_ulps(Ray{{-4, 0, 0}, {1, 0, 0}}, 8 + std::ldexp(1.0f, -20), 8), 2);
    // A ray starting on the triangle (reference t = 0) at x = 1000, whose
    // ulp is 2^-14: one ulp there, where ulps of t would count 1e28.
    EXPECT_EQ(t_error_ulps(Ray{{1000, 0, 0}, {0, 0, 1}}, std::ldexp(1.0f, -14), 0), 1);
    EXPECT_EQ(t_error_ulps(Ray{{1, 2, 3}, {0, 0, 1}}, 5, 5), 0);
}

TEST(Stability, EveryCaseRunsOnEveryConfiguration) {
    const StabilityReport& report = small_report();
    ASSERT_EQ(report.cases.size(), stability_cases().size());
    std::set<std::string> items;
    for (const CaseReport& c : report.cases) {
        items.insert(c.info->id.substr(0, c.info->id.find_first_of("abc")));
        EXPECT_GT(c.rays, 0u) << c.info->id;
        ASSERT_EQ(c.outcomes.size(), report.configurations.size());
        for (const CaseOutcome& o : c.outcomes) {
            EXPECT_EQ(o.error, "") << "case " << c.info->id << " on " << o.configuration;
            EXPECT_EQ(o.rays, c.rays) << "case " << c.info->id << " on " << o.configuration;
        }
    }
    EXPECT_EQ(items.size(), 14u) << "every item of the catalogue has a case";
}

TEST(Stability, TheTextTableGivesEachCaseItsRays) {
    const StabilityReport& report = small_report();
    std::ostringstream text;
    print_stability_table(report, text);
    // A case's row: its id, its name, its rays, then one cell per configuration.
    std::map<std::string, std::vector<std::string>> rows;
    std::istringstream lines(text.str());
    for (std::string line; std::getline(lines, line);) {
        std::istringstream words(line);
        std::vector<std::string> row{std::istream_iterator<std::string>(words), {}};
        if (!row.empty()) rows.emplace(row[0], row);
    }
    for (const CaseReport& c : report.cases) {
        const auto it = rows.find(c.info->id);
        ASSERT_NE(it, rows.end()) << c.info->id << "\n" << text.str();
        ASSERT_EQ(it->second.size(), 3 + report.configurations.size()) << c.info->id;
        EXPECT_EQ(it->second[1], c.info->name);
        EXPECT_EQ(it->second[2], std::to_string(c.rays)) << c.info->id;
    }
}

TEST(Stability, TheReferenceMeetsEveryConstructedAnswer) {
    // The catalogue's closed-form claims checked against an independent
    // computation: the double watertight kernel hits every ray that must hit.
    for (const CaseReport& c : small_report().cases) EXPECT_EQ(c.reference_misses, 0u) << "case " << c.info->id;
}

TEST(Stability, WatertightDoesNotLeakOnClosedAndExactCases) {
    for (const CaseReport& c : small_report().cases) {
        if (std::stoi(c.info->id) > 5) continue;  // items 1 to 5
        for (const CaseOutcome& o : c.outcomes) {
            if (!in_house(o.configuration) || kernel_of(o.configuration) != "wt") continue;
            EXPECT_EQ(o.misses, 0u) << "case " << c.info->id << " on " << o.configuration;
            EXPECT_EQ(o.hits, o.rays) << "case " << c.info->id << " on " << o.configuration;
        }
    }
}

TEST(Stability, RobustTraversalsLoseNoHitOfBruteForce) {
    // Asserted for the kernels whose hits lie on the triangle (watertight,
    // double): a traversal that visits every cell the ray crosses must then
    // find them. Moller-Trumbore in float can report a hit a rounding outside
    // its triangle, in a cell the triangle does not overlap, and plain float
    // slabs (bvh robust=0) may cull a box the ray grazes: both are reported.
    for (const CaseReport& c : small_report().cases)
        for (const CaseOutcome& o : c.outcomes) {
            if (!o.traversal_misses) continue;  // brute force itself, Embree, CGAL
            const Spec spec = parse_spec(o.configuration);
            if (spec.kernel() == KernelKind::mt || (spec.name() == "bvh" && spec.get("robust") == "0")) {
                if (*o.traversal_misses)
                    RecordProperty("traversal_misses_case_" + c.info->id + "_" + o.configuration,
                                   int(*o.traversal_misses));
                continue;
            }
            EXPECT_EQ(*o.traversal_misses, 0u) << "case " << c.info->id << " on " << o.configuration;
        }
}

TEST(Stability, RobustTraversalsGiveBruteForcesAnswerAtVerticesAndTies) {
    // At the full size (the small one is too coarse to meet them): rays
    // through vertices where split planes and cell faces meet (2a), shared
    // edges (2b, 4a), the integer grid (5), ray origins on slab planes (6), and
    // duplicate triangles where the lower-index tie rule decides (11c).
    // Through a robust traversal the same kernel must give brute force's
    // primitive and t on every ray: a cell the ray touches is never skipped,
    // even where its entry is computed an ulp beyond the hit. Not asserted on
    // coplanar overlaps (11b): there a float kernel's t, whose error scales
    // with the coordinates rather than with t, can put a triangle hundreds of
    // ulps before the box it lies in (rays from 0.006 away), and which of the
    // overlapping triangles wins is the kernel's rounding (the table's `diff`).
    std::vector<std::string> configurations;
    for (const char* structure : {"grid:res=auto", "grid:res=1", "kdtree:split=sah", "kdtree:split=spatial",
                                  "bvh:split=sah-binned", "bvh:split=sah-binned,width=8"})
        for (const char* kernel : {"wt", "mt64"})
            configurations.push_back(std::string(structure) + ",kernel=" + kernel);
    const StabilityReport report =
        run_stability(configurations, CaseSize::full, {"2a", "2b", "4a", "5", "6", "11c"});
    for (const CaseReport& c : report.cases)
        for (const CaseOutcome& o : c.outcomes) {
            ASSERT_TRUE(o.traversal_misses && o.traversal_mismatches) << o.configuration;
            EXPECT_EQ(*o.traversal_misses, 0u) << "case " << c.info->id << " on " << o.configuration;
            EXPECT_EQ(*o.traversal_mismatches, 0u) << "case " << c.info->id << " on " << o.configuration;
        }
}

TEST(Stability, ZeroAreaTrianglesAndUntraceableRaysAreNeverHit) {
    for (const std::string id : {"12", "13"})
        for (const CaseOutcome& o : case_report(id).outcomes)
            EXPECT_EQ(o.hits, 0u) << "case " << id << " on " << o.configuration;
    const CaseReport& degenerate = case_report("12");
    EXPECT_EQ(degenerate.degenerate_triangles, degenerate.triangles);
    for (const CaseOutcome& o : degenerate.outcomes)
        if (in_house(o.configuration)) {
            EXPECT_EQ(o.degenerate_triangles, degenerate.triangles) << o.configuration;
        }
}

TEST(Stability, UntraceableRaysDoNotStall) {
    for (const CaseOutcome& o : case_report("13").outcomes)
        EXPECT_LT(o.trace_seconds, 0.5) << o.configuration;  // each ray is rejected before any traversal
}

TEST(Stability, BothIntervalEndsAreIncludedByEveryInHouseStructure) {
    const CaseReport& ends = case_report("14");
    for (const CaseOutcome& o : ends.outcomes) {
        if (!in_house(o.configuration)) continue;
        EXPECT_EQ(o.misses, 0u) << o.configuration;
        EXPECT_EQ(o.false_hits, 0u) << o.configuration;
    }
}

TEST(Stability, UnknownCasesAndSpecsAreRefusedBeforeAnyWork) {
    EXPECT_THROW(run_stability({"bvh:split=nope"}, CaseSize::small), SpecError);
    EXPECT_THROW(run_stability({"brute"}, CaseSize::small, {"99"}), std::invalid_argument);
}

}  // namespace
}  // namespace raybench
