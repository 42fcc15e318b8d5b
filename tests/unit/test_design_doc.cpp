// DESIGN.md is the contract users read. These tests fail when the code
// accepts something the document does not describe (a sweep key, a spec,
// generator or ray-kind parameter, a stability JSON key) or the document
// lists something the code does not have.
//
// A table is read as the rows between a section's heading (a line equal to
// it) and the next heading of the same or a higher level, outside code
// fences; the names are the backticked words of a row's first cell.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "accels/spec.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "harness/bench/counters.h"
#include "harness/bench/sweep.h"
#include "harness/stability/cases.h"
#include "harness/stability/table.h"

using namespace raybench;

namespace {

const std::string design_path = std::string(RAYBENCH_SOURCE_DIR) + "/DESIGN.md";

const std::vector<std::string>& design_lines() {
    static const std::vector<std::string> lines = [] {
        std::ifstream in(design_path);
        std::vector<std::string> out;
        for (std::string line; std::getline(in, line);) out.push_back(line);
        return out;
    }();
    return lines;
}

/// '#' count of a Markdown heading line, 0 for any other line.
std::size_t heading_level(const std::string& line) {
    std::size_t n = 0;
    while (n < line.size() && line[n] == '#') ++n;
    return n > 0 && n < line.size() && line[n] == ' ' ? n : 0;
}

bool is_fence(const std::string& line) { return line.rfind("```", 0) == 0; }

/// The lines under `heading`; a missing heading fails the calling test.
std::vector<std::string> section(const std::string& heading) {
    const std::vector<std::string>& lines = design_lines();
    bool fenced = false;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        if (is_fence(lines[i])) fenced = !fenced;
        if (fenced || lines[i] != heading) continue;
        const std::size_t level = heading_level(lines[i]);
        std::vector<std::string> out;
        bool inner_fence = false;
        for (std::size_t j = i + 1; j < lines.size(); ++j) {
            if (is_fence(lines[j])) inner_fence = !inner_fence;
            const std::size_t l = inner_fence ? 0 : heading_level(lines[j]);
            if (l > 0 && l <= level) break;
            out.push_back(lines[j]);
        }
        return out;
    }
    ADD_FAILURE() << design_path << " has no section '" << heading << "'";
    return {};
}

/// The cells of a table row, split at '|' not escaped as '\|'; empty for a
/// line that is no row and for a header separator (|---|---|).
std::vector<std::string> cells(const std::string& line) {
    if (line.empty() || line[0] != '|') return {};
    std::vector<std::string> out;
    std::string cell;
    for (std::size_t i = 1; i < line.size(); ++i) {
        if (line[i] == '\\' && i + 1 < line.size() && line[i + 1] == '|') {
            cell += '|';
            ++i;
        } else if (line[i] == '|') {
            out.push_back(cell);
            cell.clear();
        } else {
            cell += line[i];
        }
    }
    if (!out.empty() && out[0].find_first_not_of(" -:") == std::string::npos) return {};
    return out;
}

std::vector<std::string> backticked(const std::string& cell) {
    std::vector<std::string> out;
    for (std::size_t open = cell.find('`'); open != std::string::npos; open = cell.find('`', open)) {
        const std::size_t close = cell.find('`', open + 1);
        if (close == std::string::npos) break;
        out.push_back(cell.substr(open + 1, close - open - 1));
        open = close + 1;
    }
    return out;
}

/// The table rows of a section.
std::vector<std::vector<std::string>> rows(const std::string& heading) {
    std::vector<std::vector<std::string>> out;
    for (const std::string& line : section(heading))
        if (std::vector<std::string> c = cells(line); !c.empty()) out.push_back(std::move(c));
    return out;
}

/// The names in the first column of a section's tables.
std::set<std::string> first_column(const std::string& heading) {
    std::set<std::string> out;
    for (const auto& row : rows(heading))
        for (const std::string& name : backticked(row[0])) out.insert(name);
    return out;
}

/// "a, b" of the names in `a` that are not in `b`.
std::string missing(const std::set<std::string>& a, const std::set<std::string>& b) {
    std::string out;
    for (const std::string& x : a)
        if (!b.count(x)) out += (out.empty() ? "" : ", ") + x;
    return out;
}

/// Both directions at once, each named in the failure.
void expect_same(const std::set<std::string>& code, const std::set<std::string>& doc, const std::string& what) {
    EXPECT_EQ(missing(code, doc), "") << what << ": in the code, not in " << design_path;
    EXPECT_EQ(missing(doc, code), "") << what << ": in " << design_path << ", not in the code";
}

std::set<std::string> as_set(const std::vector<std::string>& v) { return {v.begin(), v.end()}; }

TEST(DesignDoc, Exists) {
    ASSERT_FALSE(design_lines().empty()) << design_path << " is missing or empty";
}

TEST(DesignDoc, SweepKeysAreExactlyTheSweepTables) {
    const SweepKeys& keys = sweep_keys();
    expect_same(as_set(keys.file), first_column("### Tables of a sweep file"), "sweep file tables");
    expect_same(as_set(keys.run), first_column("### Keys of `[run]`"), "[run] keys");
    expect_same(as_set(keys.scene), first_column("### Keys of `[[scene]]`"), "[[scene]] keys");
    expect_same(as_set(keys.needs), first_column("### Keys of `needs`"), "needs keys");
}

/// load_sweep enforces sweep_keys() and nothing else: a key outside the
/// table is refused, and the message lists the table.
TEST(DesignDoc, TheSweepParserAcceptsOnlyItsKeyTable) {
    const std::string path = ::testing::TempDir() + "raybench-design-doc-sweep.toml";
    const auto error_of = [&](const std::string& text) -> std::string {
        std::ofstream(path) << text;
        try {
            load_sweep(path);
        } catch (const SweepError& e) {
            return e.what();
        }
        return "";
    };
    const auto listed = [](const std::vector<std::string>& keys) {
        const std::set<std::string> sorted(keys.begin(), keys.end());
        std::string out;
        for (const std::string& k : sorted) out += (out.empty() ? "" : ", ") + k;
        return "expected one of " + out;
    };
    const std::string run = "[run]\naccels = [\"brute\"]\n";
    const std::string scene = "[[scene]]\nname = \"s\"\ngenerator = \"sphere\"\ntris = 100\nray_count = 10\n";
    EXPECT_EQ(error_of(run + scene), "");
    EXPECT_NE(error_of(run + "bogus = 1\n" + scene).find(listed(sweep_keys().run)), std::string::npos);
    EXPECT_NE(error_of(run + scene + "bogus = 1\n").find(listed(sweep_keys().scene)), std::string::npos);
    EXPECT_NE(error_of(run + scene + "needs = { bogus = 1 }\n").find(listed(sweep_keys().needs)), std::string::npos);
    EXPECT_NE(error_of("bogus = 1\n" + run + scene).find(listed(sweep_keys().file)), std::string::npos);
    std::remove(path.c_str());
}

TEST(DesignDoc, EveryAcceleratorParameterIsInItsTable) {
    for (const AcceleratorInfo& info : accelerator_registry()) {
        SCOPED_TRACE(info.name);
        const std::string heading = "#### `" + info.name + "`";
        std::set<std::string> code;
        for (const ParamInfo& p : info.params) code.insert(p.key);
        expect_same(code, first_column(heading), "parameters of " + info.name);
        // Each row's default (the third column) is the schema's.
        for (const auto& row : rows(heading)) {
            const std::vector<std::string> names = backticked(row[0]);
            if (names.size() != 1 || row.size() < 3) continue;
            for (const ParamInfo& p : info.params)
                if (p.key == names[0]) {
                    EXPECT_EQ(backticked(row[2]), std::vector<std::string>{p.default_value}) << p.key;
                }
        }
    }
}

/// Rows `| `param` | owners | ... |` of a parameter table (5 cells), as
/// (param, owner) pairs, "*" for "every generator"; and each pair's row.
std::map<std::pair<std::string, std::string>, std::vector<std::string>> parameter_rows(const std::string& heading,
                                                                                       const std::string& every) {
    std::map<std::pair<std::string, std::string>, std::vector<std::string>> out;
    for (const auto& row : rows(heading)) {
        const std::vector<std::string> names = backticked(row[0]);
        if (row.size() != 5 || names.size() != 1) continue;
        std::vector<std::string> owners = backticked(row[1]);
        if (row[1].find(every) != std::string::npos) owners = {"*"};
        for (const std::string& owner : owners) out[{names[0], owner}] = row;
    }
    return out;
}

TEST(DesignDoc, EveryGeneratorAndItsParametersAreDocumented) {
    const auto documented = parameter_rows("## Generators", "every generator");
    std::set<std::string> generators_doc, generators_code;
    for (const auto& row : rows("## Generators"))
        if (row.size() == 3 && backticked(row[0]).size() == 1) {
            const std::string name = backticked(row[0])[0];
            generators_doc.insert(name);
            for (const GeneratorInfo& g : generator_registry())
                if (g.name == name) {
                    EXPECT_NE(row[1].find(g.closed ? "yes" : "no"), std::string::npos) << name << " closed";
                }
        }
    std::set<std::pair<std::string, std::string>> used;
    for (const GeneratorInfo& g : generator_registry()) {
        generators_code.insert(g.name);
        for (const ParamInfo& p : g.params) {
            auto it = documented.find({p.key, g.name});
            if (it == documented.end()) it = documented.find({p.key, "*"});
            if (it == documented.end()) {
                ADD_FAILURE() << "generator " << g.name << ": parameter " << p.key << " is not in " << design_path;
                continue;
            }
            used.insert(it->first);
            EXPECT_DOUBLE_EQ(std::strtod(it->second[3].c_str(), nullptr), std::strtod(p.default_value.c_str(), nullptr)) << g.name << " " << p.key;
        }
    }
    expect_same(generators_code, generators_doc, "generators");
    for (const auto& [pair, row] : documented)
        EXPECT_TRUE(used.count(pair)) << design_path << " lists parameter " << pair.first << " of " << pair.second
                                      << ", which no generator has";
}

TEST(DesignDoc, EveryRayKindAndItsParametersAreDocumented) {
    const auto documented = parameter_rows("## Ray kinds", "\x01");
    std::set<std::string> kinds_doc, kinds_code;
    for (const auto& row : rows("## Ray kinds"))
        if (row.size() == 2 && backticked(row[0]).size() == 1) kinds_doc.insert(backticked(row[0])[0]);
    std::set<std::pair<std::string, std::string>> code;
    for (const RayKindInfo& k : ray_kind_registry()) {
        kinds_code.insert(k.name);
        for (const ParamInfo& p : k.params) {
            code.insert({p.key, k.name});
            const auto it = documented.find({p.key, k.name});
            if (it == documented.end()) continue;  // reported below
            EXPECT_EQ(backticked(it->second[3]), std::vector<std::string>{p.default_value}) << k.name << " " << p.key;
            EXPECT_EQ(as_set(backticked(it->second[2])), as_set(p.words)) << k.name << " " << p.key;
        }
    }
    expect_same(kinds_code, kinds_doc, "ray kinds");
    std::set<std::string> code_pairs, doc_pairs;
    for (const auto& [key, kind] : code) code_pairs.insert(kind + ":" + key);
    for (const auto& [pair, row] : documented) doc_pairs.insert(pair.second + ":" + pair.first);
    expect_same(code_pairs, doc_pairs, "ray-kind parameters (kind:key)");
}

TEST(DesignDoc, TheCountersTableIsTheCounterTable) {
    // Names and units, in order: the C++ table bench writes through.
    std::vector<std::pair<std::string, std::string>> documented, code;
    for (const auto& row : rows("### Counters"))
        if (row.size() >= 2 && !backticked(row[0]).empty()) {
            const std::size_t first = row[1].find_first_not_of(' '), last = row[1].find_last_not_of(' ');
            documented.emplace_back(backticked(row[0])[0], row[1].substr(first, last - first + 1));
        }
    for (const CounterInfo& c : counter_table) code.emplace_back(std::string(c.name), std::string(c.unit));
    EXPECT_EQ(code, documented);
}

TEST(DesignDoc, TheCasesTableIsTheCatalogue) {
    std::vector<std::string> code, doc;
    for (const CaseInfo& c : stability_cases()) code.push_back(c.id + " " + c.name);
    for (const auto& row : rows("### The cases"))
        if (row.size() >= 2 && backticked(row[0]).size() == 1) {
            std::string name = row[1];
            name.erase(0, name.find_first_not_of(' '));
            name.erase(name.find_last_not_of(' ') + 1);
            doc.push_back(backticked(row[0])[0] + " " + name);
        }
    EXPECT_EQ(code, doc);
}

TEST(DesignDoc, EveryStabilityJsonKeyIsDocumented) {
    CaseOutcome outcome{"brute", "brute:kernel=mt"};
    outcome.traversal_misses = outcome.traversal_mismatches = 0;
    StabilityReport report{"small", {"brute"}, {CaseReport{&stability_cases().front()}}};
    report.cases[0].outcomes.push_back(outcome);
    const nlohmann::ordered_json j = stability_json(report);
    const auto keys = [](const nlohmann::ordered_json& object) {
        std::set<std::string> out;
        for (const auto& item : object.items()) out.insert(item.key());
        return out;
    };
    expect_same(keys(j), first_column("#### Stability JSON: top level"), "stability JSON");
    expect_same(keys(j["cases"][0]), first_column("#### Stability JSON: a case"), "stability JSON case");
    expect_same(keys(j["cases"][0]["results"][0]), first_column("#### Stability JSON: a result"),
                "stability JSON result");
    // Its context is the results' (run_context()): every key it writes is in
    // the results' context table.
    EXPECT_EQ(missing(keys(j["context"]), first_column("### Context")), "")
        << "stability JSON context: written, not in " << design_path;
}

}  // namespace
