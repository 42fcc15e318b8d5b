#include "advise.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "bench/json_text.h"
#include "spec.h"

namespace raybench {
namespace {

/// A benchmark name is scene/tris/rays/spec/query/threads; the spec may hold
/// no '/' (specs use ':' ',' '='), so splitting on '/' is exact. A scene
/// traced through its simplified mesh is named scene@ratio.
struct BenchName {
    std::string scene, rays, spec, query;
    std::size_t tris = 0;
    int threads = 0;

    /// The scene without its simplification ratio.
    std::string base_scene() const { return scene.substr(0, scene.find('@')); }
};

std::optional<BenchName> parse_name(const std::string& name) {
    std::vector<std::string> parts;
    std::stringstream in(name);
    for (std::string part; std::getline(in, part, '/');) parts.push_back(part);
    if (parts.size() != 6) return std::nullopt;
    try {
        return BenchName{parts[0], parts[2], parts[3], parts[4], std::stoul(parts[1]), std::stoi(parts[5])};
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

std::string seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g s", s);
    return buf;
}

std::string number(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return buf;
}

/// A counter of a result entry, or `fallback` where it is absent or was not
/// finite (written as null).
double counter(const nlohmann::json& entry, const char* key, double fallback = 0) {
    const auto it = entry.find(key);
    return it != entry.end() && it->is_number() ? it->get<double>() : fallback;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Fills the unset fields of `req` from the scene's needs in the context
/// (`needs:NAME` = "query=any,max_error=0.0001,rays=1e+08"), then defaults.
AdviceRequest with_needs(AdviceRequest req, const nlohmann::json& context) {
    const std::string key = "needs:" + req.scene;
    if (context.contains(key) && context[key].is_string()) {
        std::stringstream items(context[key].get<std::string>());
        for (std::string item; std::getline(items, item, ',');) {
            const std::size_t eq = item.find('=');
            if (eq == std::string::npos) continue;
            const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
            if (k == "query" && !req.query) req.query = v == "any" ? Query::any : Query::closest;
            if (k == "max_error" && !req.max_error) req.max_error = std::stod(v);
            if (k == "rays" && !req.rays) req.rays = std::stod(v);
        }
    }
    if (!req.query) req.query = Query::closest;
    if (!req.max_error) req.max_error = 0;
    if (!req.rays) req.rays = 1e6;
    return req;
}

}  // namespace

Advice advise(const AdviceRequest& request) {
    std::ifstream in(request.results);
    if (!in) throw std::runtime_error(request.results + ": cannot open");
    std::stringstream text;
    text << in.rdbuf();
    nlohmann::json results;
    try {
        results = nlohmann::json::parse(non_finite_to_null(text.str()));
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(request.results + ": " + e.what());
    }
    if (!results.contains("benchmarks") || !results["benchmarks"].is_array())
        throw std::runtime_error(request.results + ": not a raybench result file (no benchmarks)");
    const AdviceRequest req = with_needs(request, results.value("context", nlohmann::json::object()));
    const double max_error = *req.max_error;

    const std::string query = req.query == Query::closest ? "closest" : "any";
    // Repetitions of one configuration, gathered by name.
    std::map<std::string, std::vector<const nlohmann::json*>> runs;
    std::set<std::size_t> sizes;
    bool scene_seen = false;
    for (const auto& b : results["benchmarks"]) {
        if (b.value("run_type", "") != "iteration" || b.value("error_occurred", false)) continue;
        const auto name = parse_name(b.value("run_name", b.value("name", "")));
        // Every simplification of the scene competes with the full mesh; a
        // name given with its ratio (scene@0.1) asks for that mesh alone.
        if (!name || (name->scene != req.scene && name->base_scene() != req.scene)) continue;
        scene_seen = true;
        if (name->query != query || name->threads != req.threads) continue;
        sizes.insert(name->tris);
        if (req.tris && name->tris != *req.tris) continue;
        runs[b.value("run_name", b.value("name", ""))].push_back(&b);
    }
    if (!scene_seen) throw std::runtime_error(req.results + ": no results for scene '" + req.scene + "'");
    auto list = [](const std::set<std::size_t>& s) {
        std::string out;
        for (std::size_t x : s) out += (out.empty() ? "" : ", ") + std::to_string(x);
        return out;
    };
    if (sizes.empty())
        throw std::runtime_error(req.results + ": scene '" + req.scene + "' has no " + query + " results with " +
                                 std::to_string(req.threads) + " thread(s)");
    if (!req.tris && sizes.size() > 1)
        throw std::runtime_error("scene '" + req.scene + "' was measured at " + list(sizes) +
                                 " triangles; say which with --tris");
    if (runs.empty())
        throw std::runtime_error("scene '" + req.scene + "' has no results at " + std::to_string(*req.tris) +
                                 " triangles (measured: " + list(sizes) + ")");

    Advice advice;
    advice.request = req;
    std::set<std::string> families;
    for (const auto& [name, reps] : runs) {
        Candidate c;
        c.name = name;
        c.spec = reps.front()->value("label", parse_name(name)->spec);
        std::vector<double> rates, builds;
        for (const nlohmann::json* r : reps) {
            rates.push_back(counter(*r, "rays_per_second"));
            builds.push_back(counter(*r, "build_seconds"));
        }
        c.rays_per_second = median(rates);
        c.build_seconds = median(builds);
        const nlohmann::json& r = *reps.front();
        const double wrong = counter(r, "misses") + counter(r, "false_hits") + counter(r, "wrong_prim");
        c.error = counter(r, "rays") > 0 ? wrong / counter(r, "rays") : 0.0;
        c.simplify = counter(r, "simplify", 1.0);
        if (c.simplify != 1.0) c.error = std::max(c.error, counter(r, "p99_hit_distance"));
        c.cost_seconds = c.rays_per_second > 0 ? c.build_seconds + *req.rays / c.rays_per_second : INFINITY;
        families.insert(c.spec.substr(0, c.spec.find(':')));
        advice.ranked.push_back(std::move(c));
    }
    for (const AcceleratorInfo& info : accelerator_registry())
        if (!families.count(info.name)) advice.unmeasured.push_back(info.name);

    // Accurate enough first, then by cost; the rest keep their reason.
    std::stable_sort(advice.ranked.begin(), advice.ranked.end(), [&](const Candidate& a, const Candidate& b) {
        const bool ok_a = a.error <= max_error, ok_b = b.error <= max_error;
        return ok_a != ok_b ? ok_a : a.cost_seconds < b.cost_seconds;
    });
    const Candidate& best = advice.ranked.front();
    if (best.error > max_error)
        throw std::runtime_error("nothing measured for scene '" + req.scene + "' meets --max-error " +
                                 number(max_error) + ": the most accurate, " + best.spec + ", errs by " +
                                 number(std::min_element(advice.ranked.begin(), advice.ranked.end(),
                                                         [](const Candidate& a, const Candidate& b) {
                                                             return a.error < b.error;
                                                         })->error) +
                                 " of its rays");
    for (std::size_t i = 0; i < advice.ranked.size(); ++i) {
        Candidate& c = advice.ranked[i];
        if (c.error > max_error)
            c.verdict = "too inaccurate: " + number(c.error) + " > " + number(max_error) +
                        (c.simplify != 1.0 ? " (wrong answers, or p99 hit distance / diagonal)" : " of rays wrong");
        else if (i == 0)
            c.verdict = "chosen";
        else if (i == 1)
            c.verdict = "runner-up: " + seconds(c.cost_seconds - best.cost_seconds) + " slower";
        else
            c.verdict = "too slow: " + seconds(c.cost_seconds) + " against " + seconds(best.cost_seconds);
    }
    return advice;
}

}  // namespace raybench
