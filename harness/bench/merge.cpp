#include "bench/merge.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>
#include <stdexcept>

#include "atomic_file.h"
#include "bench/json_text.h"

namespace raybench {
namespace {

nlohmann::json read_json(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot open");
    try {
        std::stringstream text;
        text << in.rdbuf();
        nlohmann::json j = nlohmann::json::parse(non_finite_to_null(text.str()));
        if (!j.contains("context") || !j.contains("benchmarks") || !j["benchmarks"].is_array())
            throw std::runtime_error("not a Google Benchmark result file (no context or benchmarks)");
        return j;
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(path + ": " + e.what());
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(path + ": " + e.what());
    }
}

std::string context_field(const nlohmann::json& j, const char* key) {
    const auto& c = j["context"];
    return c.contains(key) && c[key].is_string() ? c[key].get<std::string>() : "";
}

}  // namespace

void merge_results(const std::vector<std::string>& inputs, const std::string& out) {
    if (inputs.empty()) throw std::invalid_argument("merge: no input files");
    nlohmann::json merged = read_json(inputs[0]);
    const std::string machine = context_field(merged, "machine_fingerprint");
    const std::string sweep = context_field(merged, "sweep_sha256");
    std::set<std::string> seen;
    auto add = [&](const nlohmann::json& benchmarks, const std::string& path) {
        for (const auto& b : benchmarks) {
            // Repetitions and aggregates share a name; a benchmark is in one
            // shard only, so a name seen in an earlier file is a mix-up.
            const std::string name = b.value("run_name", b.value("name", ""));
            if (seen.count(name) && b.value("repetition_index", 0) == 0 && b.value("run_type", "") == "iteration")
                throw std::runtime_error(path + ": benchmark '" + name + "' is already in an earlier file");
        }
        for (const auto& b : benchmarks) seen.insert(b.value("run_name", b.value("name", "")));
    };
    add(merged["benchmarks"], inputs[0]);
    for (std::size_t i = 1; i < inputs.size(); ++i) {
        const nlohmann::json j = read_json(inputs[i]);
        if (context_field(j, "machine_fingerprint") != machine)
            throw std::runtime_error(inputs[i] + ": measured on another machine than " + inputs[0] +
                                     " (fingerprint " + context_field(j, "machine_fingerprint") + " vs " + machine +
                                     "); results from different machines are not comparable");
        if (context_field(j, "sweep_sha256") != sweep)
            throw std::runtime_error(inputs[i] + ": from another sweep file than " + inputs[0]);
        add(j["benchmarks"], inputs[i]);
        for (const auto& b : j["benchmarks"]) merged["benchmarks"].push_back(b);
    }
    merged["context"]["shard"] = "merged from " + std::to_string(inputs.size()) + " files";
    AtomicFile file(out);
    file.stream() << std::setw(2) << merged << "\n";
    file.commit();
}

}  // namespace raybench
