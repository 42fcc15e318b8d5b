#include "harness/bench/resume.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <stdexcept>

namespace raybench {

const std::vector<std::string>& resume_identity_keys() {
    static const std::vector<std::string> keys = {
        "raybench_commit", "raybench_build_type", "raybench_compiler", "raybench_cxx_flags", "raybench_isa",
        "cpu_model", "machine_fingerprint", "os", "embree_version", "embree_isa", "cgal_version",
        "openmesh_version", "sweep_sha256", "shard", "raybench_reference", "raybench_baseline",
        "raybench_instructions"};
    return keys;
}

namespace {

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
    throw std::runtime_error(path + ": cannot resume: " + why + " (run without --resume to replace the file)");
}

std::string quoted(const nlohmann::ordered_json& v) {
    if (!v.is_string()) return v.dump();
    std::string text = "'";  // appended, not `"'" + s + "'"`, which GCC 12 warns about (-Wrestrict, a false alarm)
    text += v.get<std::string>();
    return text += "'";
}

}  // namespace

MeasuredEntries read_earlier_run(const std::string& path, const RunIdentity* identity,
                                 const std::vector<std::string>& names) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read");
    nlohmann::ordered_json data = nlohmann::ordered_json::parse(in, nullptr, false);
    if (data.is_discarded() || !data.is_object() || !data.contains("context") || !data["context"].is_object() ||
        !data.contains("benchmarks") || !data["benchmarks"].is_array())
        refuse(path, "not a raybench results file");
    const nlohmann::ordered_json& context = data["context"];
    if (identity)  // else not compared (see the header)
        for (const std::string& key : resume_identity_keys()) {
            const auto mine =
                std::find_if(identity->begin(), identity->end(), [&](const auto& kv) { return kv.first == key; });
            const bool here = mine != identity->end(), there = context.contains(key);
            if (here != there && key == "raybench_instructions")
                refuse(path, there ? "it counted instructions and this run does not (--instructions)"
                                   : "this run counts instructions and it did not (--instructions)");
            if (here != there)
                refuse(path, there ? "it has " + key + " " + quoted(context[key]) + ", which this run lacks"
                                   : "it lacks " + key + ", which this run has ('" + mine->second + "')");
            if (here && key != "raybench_instructions" && context[key] != mine->second)
                refuse(path, key + " " + quoted(context[key]) + " differs from this run's '" + mine->second + "'");
        }
    const std::set<std::string> selected(names.begin(), names.end());
    MeasuredEntries measured;
    std::set<std::string> failed;
    for (const auto& entry : data["benchmarks"]) {
        if (!entry.is_object() || !entry.contains("name") || !entry["name"].is_string())
            refuse(path, "a benchmark entry has no name");
        const std::string name = entry.value("run_name", entry["name"].get<std::string>());
        if (!selected.count(name))
            refuse(path, "it holds '" + name + "', which this run does not select (another --filter, --threads or "
                         "--only-needed?)");
        if (entry.value("error_occurred", false)) failed.insert(name);
        else measured[name].push_back(entry);
    }
    for (const std::string& name : failed) measured.erase(name);  // run again, whole
    return measured;
}

void put_back(nlohmann::ordered_json& results, const MeasuredEntries& earlier, const std::vector<std::string>& names) {
    MeasuredEntries now;
    for (auto& entry : results["benchmarks"])
        now[entry.value("run_name", entry["name"].get<std::string>())].push_back(std::move(entry));
    nlohmann::ordered_json all = nlohmann::ordered_json::array();
    for (const std::string& name : names) {
        const auto it = earlier.find(name);
        for (const auto& entry : it != earlier.end() ? it->second : now[name]) all.push_back(entry);
    }
    results["benchmarks"] = std::move(all);
}

}  // namespace raybench
