// The only translation unit that includes toml++ (header-only and slow to
// compile).
#include "harness/bench/sweep.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "accels/spec.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "harness/sha256.h"

namespace raybench {
namespace {

/// Builds "sweep.toml:12: message" errors from a node's position.
class Reporter {
public:
    explicit Reporter(std::string path) : path_(std::move(path)) {}

    [[noreturn]] void fail(const toml::source_region& where, const std::string& message) const {
        std::ostringstream out;
        out << path_;
        if (where.begin.line) out << ":" << where.begin.line;
        out << ": " << message;
        throw SweepError(out.str());
    }

    void only_keys(const toml::table& table, const std::vector<std::string>& allowed_keys,
                   const std::string& where) const {
        const std::set<std::string> allowed(allowed_keys.begin(), allowed_keys.end());
        for (auto&& [key, value] : table) {
            if (allowed.count(std::string(key.str()))) continue;
            std::string list;
            for (const std::string& k : allowed) list += (list.empty() ? "" : ", ") + k;
            fail(key.source(), "unknown key '" + std::string(key.str()) + "' in " + where + ", expected one of " + list);
        }
    }

    template <class T>
    T get(const toml::table& table, const std::string& key, const std::string& type, const T& fallback) const {
        const toml::node* node = table.get(key);
        if (!node) return fallback;
        if (auto v = node->value<T>()) return *v;
        fail(node->source(), "'" + key + "' must be " + type);
    }

    /// A scalar or an array of scalars, as a list.
    template <class T>
    std::vector<T> list(const toml::table& table, const std::string& key, const std::string& type,
                        std::vector<T> fallback) const {
        const toml::node* node = table.get(key);
        if (!node) return fallback;
        std::vector<T> out;
        if (const toml::array* arr = node->as_array()) {
            for (const toml::node& item : *arr) {
                auto v = item.value<T>();
                if (!v) fail(item.source(), "every item of '" + key + "' must be " + type);
                out.push_back(*v);
            }
            if (out.empty()) fail(node->source(), "'" + key + "' must not be empty");
            return out;
        }
        if (auto v = node->value<T>()) return {*v};
        fail(node->source(), "'" + key + "' must be " + type + " or a list of them");
    }

    const toml::source_region& where(const toml::table& table, const std::string& key) const {
        const toml::node* node = table.get(key);
        return node ? node->source() : table.source();
    }

private:
    std::string path_;
};

/// A scene's generator and `set`, or its ray kind and `ray_set`, checked by
/// the registry's own validator; the error points at the offending key.
template <class Info>
void check_params(const Reporter& r, const toml::table& t, const char* what, const char* name_key,
                  const char* set_key, const Info& info, const std::map<std::string, std::string>& set) {
    const std::optional<ParamProblem> problem = raybench::check_params(
        std::string(what) + " '" + info.name + "'", info.params, ParamValues(set.begin(), set.end()));
    if (!problem) return;
    const toml::table* table = t.get_as<toml::table>(set_key);
    const toml::node* node = table ? table->get(problem->key) : nullptr;
    r.fail(node ? node->source() : r.where(t, name_key), problem->message);
}

/// The registry entry `name` names, or a failure at `key` naming the known ones.
template <class Info, class Lookup>
const Info& find_in_registry(const Reporter& r, const toml::table& t, const char* key, const std::string& name,
                             Lookup lookup) {
    try {
        return lookup(name);
    } catch (const std::exception& e) {
        r.fail(r.where(t, key), e.what());
    }
}

void check_specs(const Reporter& r, const toml::table& t, const char* key, const std::vector<std::string>& specs) {
    for (const std::string& spec : specs) {
        try {
            parse_spec(spec);
        } catch (const SpecError& e) {
            r.fail(r.where(t, key), std::string(key) + ": " + e.what());
        }
    }
}

/// What every benchmark is timed against when the sweep names no baseline:
/// Embree's default build, the engine users compare with (none in a build
/// without Embree).
std::string default_baseline() { return RAYBENCH_WITH_EMBREE ? "embree:quality=medium" : ""; }

SceneSpec parse_scene(const Reporter& r, const toml::table& t, const std::filesystem::path& folder) {
    r.only_keys(t, sweep_keys().scene, "[[scene]]");
    SceneSpec s;
    s.name = r.get<std::string>(t, "name", "a string", "");
    if (s.name.empty()) r.fail(t.source(), "[[scene]] needs a 'name'");
    if (s.name.find_first_of("/@") != std::string::npos)
        r.fail(r.where(t, "name"), "scene names may not contain '/' or '@'");
    s.generator = r.get<std::string>(t, "generator", "a string", "");
    s.mesh = r.get<std::string>(t, "mesh", "a string", "");
    if (s.generator.empty() == s.mesh.empty())
        r.fail(t.source(), "scene '" + s.name + "' needs exactly one of 'generator' and 'mesh'");
    if (!s.mesh.empty()) {
        if (t.get("tris")) r.fail(r.where(t, "tris"), "'tris' applies only to generated scenes");
        if (t.get("set")) r.fail(r.where(t, "set"), "'set' applies only to generated scenes");
        s.mesh = (folder / s.mesh).lexically_normal().string();
        s.tris = {0};
    } else {
        for (std::int64_t n : r.list<std::int64_t>(t, "tris", "a positive integer", {10000})) {
            if (n <= 0 || std::size_t(n) > max_tris)
                r.fail(r.where(t, "tris"), "'tris' must be in [1, " + std::to_string(max_tris) + "]");
            s.tris.push_back(std::size_t(n));
        }
        if (const toml::node* set = t.get("set")) {
            const toml::table* table = set->as_table();
            if (!table) r.fail(set->source(), "'set' must be a table of numbers, e.g. { bumps = 0.05 }");
            for (auto&& [key, value] : *table) {
                auto x = value.value<double>();
                // Built by appending: GCC 12's -Wrestrict misfires on "'" + std::string(...).
                if (!x) r.fail(value.source(), std::string(1, '\'').append(key.str()).append("' in 'set' must be a number"));
                std::ostringstream text;
                text.precision(17);
                text << *x;
                s.set[std::string(key.str())] = text.str();
            }
        }
        const GeneratorInfo& generator =
            find_in_registry<GeneratorInfo>(r, t, "generator", s.generator, generator_info);
        check_params(r, t, "generator", "generator", "set", generator, s.set);
    }
    s.rays = r.get<std::string>(t, "rays", "a string", s.rays);
    const RayKindInfo& kind = find_in_registry<RayKindInfo>(r, t, "rays", s.rays, ray_kind_info);
    if (const toml::node* node = t.get("ray_set")) {
        const toml::table* table = node->as_table();
        if (!table) r.fail(node->source(), "'ray_set' must be a table, e.g. { aim = \"features\" }");
        for (auto&& [key, value] : *table) {
            const auto v = value.value<std::string>();
            if (!v) r.fail(value.source(), std::string(1, '\'').append(key.str()).append("' in 'ray_set' must be a string"));
            s.ray_set[std::string(key.str())] = *v;
        }
        check_params(r, t, "ray kind", "rays", "ray_set", kind, s.ray_set);
    }
    const std::int64_t count = r.get<std::int64_t>(t, "ray_count", "a positive integer", std::int64_t(s.ray_count));
    if (count <= 0 || std::size_t(count) > max_rays)
        r.fail(r.where(t, "ray_count"), "'ray_count' must be in [1, " + std::to_string(max_rays) + "]");
    s.ray_count = std::size_t(count);
    const std::int64_t seed = r.get<std::int64_t>(t, "seed", "a non-negative integer", 1);
    if (seed < 0) r.fail(r.where(t, "seed"), "'seed' must be non-negative");
    s.seed = std::uint64_t(seed);
    s.accels = r.list<std::string>(t, "accels", "a spec string", {});
    check_specs(r, t, "accels", s.accels);
    s.simplify = r.list<double>(t, "simplify", "a ratio in (0, 1]", {1.0});
    for (double ratio : s.simplify)
        if (!(ratio > 0 && ratio <= 1)) r.fail(r.where(t, "simplify"), "'simplify' ratios must be in (0, 1]");
    if (const toml::node* node = t.get("needs")) {
        const toml::table* needs = node->as_table();
        if (!needs) r.fail(node->source(), "'needs' must be a table, e.g. { query = \"any\", max_error = 1e-4 }");
        r.only_keys(*needs, sweep_keys().needs, "'needs'");
        if (needs->get("query")) {
            const std::string q = r.get<std::string>(*needs, "query", "\"closest\" or \"any\"", "");
            if (q != "closest" && q != "any")
                r.fail(r.where(*needs, "query"), "unknown query '" + q + "' in 'needs', expected closest or any");
            s.needs.query = q == "closest" ? Query::closest : Query::any;
        }
        if (needs->get("max_error")) {
            s.needs.max_error = r.get<double>(*needs, "max_error", "a number", 0);
            if (!(*s.needs.max_error >= 0 && *s.needs.max_error <= 1))
                r.fail(r.where(*needs, "max_error"), "'max_error' must be a fraction in [0, 1]");
        }
        if (needs->get("rays")) {
            s.needs.rays = r.get<double>(*needs, "rays", "a number", 0);
            if (!(*s.needs.rays > 0)) r.fail(r.where(*needs, "rays"), "'rays' in 'needs' must be positive");
        }
    }
    return s;
}

}  // namespace

const SweepKeys& sweep_keys() {
    static const SweepKeys keys = {
        {"run", "scene"},
        {"accels", "baseline", "queries", "threads", "repetitions", "build_repetitions", "min_time"},
        {"name", "generator", "mesh", "tris", "set", "rays", "ray_set", "ray_count", "seed", "simplify", "needs",
         "accels"},
        {"query", "max_error", "rays"},
    };
    return keys;
}

bool SceneNeeds::admits(const std::string& accel, Query q) const {
    if (query && *query != q) return false;
    // No error at all: only what cannot leak by construction.
    return !max_error || *max_error > 0 || spec_watertight(parse_spec(accel));
}

std::string BenchCase::name() const {
    std::ostringstream scene_part;
    scene_part << scene->name;
    if (simplify != 1.0) scene_part << "@" << simplify;
    return scene_part.str() + "/" + std::to_string(tris) + "/" + scene->rays + "/" + accel + "/" + query_name(query) +
           "/" + std::to_string(threads);
}

Sweep load_sweep(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SweepError(path + ": cannot open sweep file");
    std::stringstream bytes;
    bytes << in.rdbuf();
    const std::string text = bytes.str();

    toml::table root;
    try {
        root = toml::parse(text, path);
    } catch (const toml::parse_error& e) {
        std::ostringstream out;
        out << path << ":" << e.source().begin.line << ": " << e.description();
        throw SweepError(out.str());
    }
    const Reporter r(path);
    r.only_keys(root, sweep_keys().file, "the sweep file");

    Sweep sweep;
    sweep.path = path;
    sweep.sha256 = sha256_hex(text);
    const toml::table* run = root.get_as<toml::table>("run");
    if (!run) r.fail(root.source(), "missing [run] table");
    r.only_keys(*run, sweep_keys().run, "[run]");
    sweep.accels = r.list<std::string>(*run, "accels", "a spec string", {});
    if (sweep.accels.empty()) r.fail(run->source(), "[run] needs 'accels'");
    check_specs(r, *run, "accels", sweep.accels);
    sweep.baseline = r.get<std::string>(*run, "baseline", "a spec string (\"\": none)", default_baseline());
    if (!sweep.baseline.empty()) check_specs(r, *run, "baseline", {sweep.baseline});
    sweep.queries.clear();
    for (const std::string& q : r.list<std::string>(*run, "queries", "\"closest\" or \"any\"", {"closest"})) {
        if (q != "closest" && q != "any")
            r.fail(r.where(*run, "queries"), "unknown query '" + q + "', expected closest or any");
        sweep.queries.push_back(q == "closest" ? Query::closest : Query::any);
    }
    sweep.threads.clear();
    for (std::int64_t t : r.list<std::int64_t>(*run, "threads", "a positive integer", {1})) {
        if (t < 1 || t > 1024) r.fail(r.where(*run, "threads"), "'threads' must be in [1, 1024]");
        sweep.threads.push_back(int(t));
    }
    sweep.repetitions = int(r.get<std::int64_t>(*run, "repetitions", "a positive integer", 5));
    if (sweep.repetitions < 1) r.fail(r.where(*run, "repetitions"), "'repetitions' must be at least 1");
    sweep.build_repetitions =
        int(r.get<std::int64_t>(*run, "build_repetitions", "a positive integer", std::min(sweep.repetitions, 3)));
    if (sweep.build_repetitions < 1)
        r.fail(r.where(*run, "build_repetitions"), "'build_repetitions' must be at least 1");

    sweep.min_time = r.get<double>(*run, "min_time", "a number of seconds", sweep.min_time);
    if (!(sweep.min_time > 0 && sweep.min_time <= 60))
        r.fail(r.where(*run, "min_time"), "'min_time' must be in (0, 60] seconds");

    const toml::node* scenes = root.get("scene");
    const toml::array* arr = scenes ? scenes->as_array() : nullptr;
    if (!arr || arr->empty()) r.fail(root.source(), "the sweep needs at least one [[scene]]");
    const std::filesystem::path folder = std::filesystem::path(path).parent_path();
    std::set<std::string> names;
    for (const toml::node& node : *arr) {
        const toml::table* t = node.as_table();
        if (!t) r.fail(node.source(), "'scene' must be an array of tables ([[scene]])");
        sweep.scenes.push_back(parse_scene(r, *t, folder));
        if (!names.insert(sweep.scenes.back().name).second)
            r.fail(t->source(), "scene name '" + sweep.scenes.back().name + "' used twice");
    }
    return sweep;
}

std::vector<BenchCase> expand(const Sweep& sweep) {
    std::vector<BenchCase> cases;
    for (const SceneSpec& scene : sweep.scenes)
        for (std::size_t tris : scene.tris)
            for (double ratio : scene.simplify)
                for (const std::string& accel : scene.accels.empty() ? sweep.accels : scene.accels)
                    for (Query q : sweep.queries)
                        for (int t : sweep.threads) cases.push_back({&scene, tris, ratio, accel, q, t});
    return cases;
}

}  // namespace raybench
