#include "harness/stability/table.h"

#include <fmt/format.h>

#include <iomanip>

#include "datasets_gen/atomic_file.h"
#include "harness/accuracy.h"
#include "harness/context.h"

namespace raybench {
namespace {

/// A configuration's figures summed over every case.
struct Totals {
    std::size_t rays = 0, misses = 0, false_hits = 0, wrong_prim = 0, self_hits = 0, failed_cases = 0;
    std::optional<std::size_t> traversal_misses, traversal_mismatches;
    double max_t_error_ulps = 0, trace_seconds = 0;
};

Totals totals(const StabilityReport& report, std::size_t configuration) {
    Totals t;
    for (const CaseReport& c : report.cases) {
        const CaseOutcome& o = c.outcomes[configuration];
        t.failed_cases += !o.error.empty();
        t.rays += o.rays;
        t.misses += o.misses;
        t.false_hits += o.false_hits;
        t.wrong_prim += o.wrong_prim;
        t.self_hits += o.self_hits;
        if (o.traversal_misses) t.traversal_misses = t.traversal_misses.value_or(0) + *o.traversal_misses;
        if (o.traversal_mismatches)
            t.traversal_mismatches = t.traversal_mismatches.value_or(0) + *o.traversal_mismatches;
        t.max_t_error_ulps = std::max(t.max_t_error_ulps, o.max_t_error_ulps);
        t.trace_seconds += o.trace_seconds;
    }
    return t;
}

std::string cell(const CaseOutcome& o) {
    if (!o.error.empty()) return "ERR";
    return o.errors() == 0 ? "." : std::to_string(o.errors());
}

}  // namespace

void print_stability_table(const StabilityReport& report, std::ostream& out) {
    const std::size_t n = report.configurations.size();
    out << fmt::format("Errors per case and configuration (leaks + false hits + wrong primitives; . = none) "
                       "among the case's rays, size {}\n\n{:<25} {:>7}", report.size, "case", "rays");
    for (std::size_t k = 0; k < n; ++k) out << fmt::format("{:>5}", fmt::format("c{}", k + 1));
    out << "\n";
    for (const CaseReport& c : report.cases) {
        out << fmt::format("{:<4} {:<20} {:>7}", c.info->id, c.info->name, c.rays);
        for (const CaseOutcome& o : c.outcomes) out << fmt::format("{:>5}", cell(o));
        out << "\n";
    }
    out << fmt::format("\n{:<4} {:<44} {:>8} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>9} {:>8}\n", "", "configuration",
                       "rays", "leaks", "false", "wrong", "trav.", "diff", "self", "max ulps", "Mrays/s");
    for (std::size_t k = 0; k < n; ++k) {
        const Totals t = totals(report, k);
        const auto optional = [](std::optional<std::size_t> v) { return v ? std::to_string(*v) : "-"; };
        out << fmt::format("{:<4} {:<44} {:>8} {:>6} {:>6} {:>6} {:>6} {:>6} {:>6} {:>9.3g} {:>8.3g}{}\n",
                           fmt::format("c{}", k + 1), report.configurations[k], t.rays, t.misses, t.false_hits,
                           t.wrong_prim,
                           optional(t.traversal_misses), optional(t.traversal_mismatches), t.self_hits,
                           t.max_t_error_ulps, t.trace_seconds > 0 ? double(t.rays) / t.trace_seconds / 1e6 : 0.0,
                           t.failed_cases ? fmt::format("  ERROR in {} case(s)", t.failed_cases) : "");
    }
    out << "\nrays: over every case; leaks: expected hits missed; trav.: misses of the structure where brute\n"
           "force with its kernel hits; diff: other answers unlike brute force's with its kernel (another\n"
           "primitive or t: a candidate the kernel places beyond the cell it lies in); self: case 10 hits on the\n"
           "source triangle; max ulps: the hit point's distance from the reference's, in float ulps of the\n"
           "largest coordinate of the ray's origin and that point\n";
    for (const CaseReport& c : report.cases) {
        if (c.reference_misses)
            out << fmt::format("note: the reference {} misses {} ray(s) of case {} that must hit\n", reference_spec,
                               c.reference_misses, c.info->id);
        for (const CaseOutcome& o : c.outcomes)
            if (!o.error.empty()) out << fmt::format("error: case {} on {}: {}\n", c.info->id, o.configuration, o.error);
    }
}

nlohmann::ordered_json stability_json(const StabilityReport& report) {
    nlohmann::ordered_json j;
    j["size"] = report.size;
    j["reference"] = reference_spec;
    j["tie_rule"] = "a hit is correct when its primitive meets the ray at the reference's closest t "
                    "(relative tolerance 1e-6, barycentric slack 1e-6)";
    j["interval"] = "tmin <= t <= tmax, both ends included (DESIGN.md, Conventions)";
    nlohmann::ordered_json context;
    for (const auto& [key, value] : run_context()) context[key] = value;
    j["context"] = context;
    j["configurations"] = report.configurations;
    for (const CaseReport& c : report.cases) {
        nlohmann::ordered_json jc;
        jc["id"] = c.info->id;
        jc["name"] = c.info->name;
        jc["description"] = c.info->description;
        jc["property"] = c.info->property;
        jc["triangles"] = c.triangles;
        jc["degenerate_triangles"] = c.degenerate_triangles;
        jc["rays"] = c.rays;
        jc["multi_hit_rays"] = c.multi_hit_rays;
        jc["reference_misses"] = c.reference_misses;
        for (const CaseOutcome& o : c.outcomes) {
            nlohmann::ordered_json r;
            r["configuration"] = o.configuration;
            r["spec"] = o.spec;
            r["rays"] = o.rays;
            r["hits"] = o.hits;
            r["misses"] = o.misses;
            r["false_hits"] = o.false_hits;
            r["wrong_prim"] = o.wrong_prim;
            r["multi_hit_rays"] = o.multi_hit_rays;
            r["self_hits"] = o.self_hits;
            r["traversal_misses"] = o.traversal_misses ? nlohmann::ordered_json(*o.traversal_misses) : nullptr;
            r["traversal_mismatches"] =
                o.traversal_mismatches ? nlohmann::ordered_json(*o.traversal_mismatches) : nullptr;
            r["max_t_error_ulps"] = o.max_t_error_ulps;
            r["trace_seconds"] = o.trace_seconds;
            r["rays_per_second"] = o.trace_seconds > 0 ? double(o.rays) / o.trace_seconds : 0.0;
            r["degenerate_triangles"] = o.degenerate_triangles;
            r["error"] = o.error.empty() ? nullptr : nlohmann::ordered_json(o.error);
            jc["results"].push_back(r);
        }
        j["cases"].push_back(jc);
    }
    return j;
}

void write_stability_json(const StabilityReport& report, const std::string& path) {
    AtomicFile file(path);
    file.stream() << std::setw(1) << stability_json(report) << "\n";
    file.commit();
}

}  // namespace raybench
