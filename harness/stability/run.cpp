#include "harness/stability/run.h"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <limits>
#include <map>

#include "accels/accelerator.h"
#include "harness/accuracy.h"
#include "harness/trace.h"

namespace raybench {
namespace {

/// A triangle ties with the reference's hit when the ray meets its plane at
/// a t within this (relative) of the reference's t: a few float ulps...
constexpr double tie_rel_tolerance = 1e-6;
/// ...at a point whose barycentric weights are within this of the triangle.
/// It is relative to the triangle's size: about the rounding of a float
/// point on an edge (so both sides of a shared edge tie for a ray aimed at
/// it), and far below the weights of a neighbour that is only a float ulp
/// further along the ray (case 8, where t alone cannot tell them apart).
constexpr double tie_barycentric_slack = 1e-6;

/// Whether the ray meets `tri` within the slack, and at which t: Moller-
/// Trumbore in double with the inside test widened by `slack`. The kernels
/// themselves decide a ray through an edge or a vertex by rounding, so no
/// kernel's exact verdict can list every triangle that meets there.
bool meets_within_slack(const Ray& ray, const Triangle& tri, double slack, double& t) {
    const Vec3d o(ray.org), d(ray.dir), p0(tri.p0);
    const Vec3d e1 = Vec3d(tri.p1) - p0, e2 = Vec3d(tri.p2) - p0, ng = cross(e1, e2);
    const double den = dot(d, ng);
    if (den == 0) return false;
    const Vec3d c = p0 - o, r = cross(c, d);
    const double u = dot(r, e2) / den, v = -dot(r, e1) / den;
    t = dot(c, ng) / den;
    return u >= -slack && v >= -slack && u + v <= 1 + slack;
}

/// The reference's answer to a case: its closest hits, and for each ray every
/// primitive met at that same t (shared edges, vertices, duplicates and
/// coplanar overlaps all tie).
struct Reference {
    std::vector<Hit> hits;
    std::vector<std::vector<std::int32_t>> ties;

    bool is_tied(std::size_t ray, std::int32_t prim) const {
        return std::find(ties[ray].begin(), ties[ray].end(), prim) != ties[ray].end();
    }
};

std::vector<Hit> closest_hits(const Accelerator& accel, const std::vector<Ray>& rays, Tracer& tracer,
                              double* seconds = nullptr) {
    TraceResult result = tracer.trace(accel, rays, Query::closest);
    if (seconds) *seconds = result.seconds;
    return std::move(result.hits);
}

Reference reference_for(const StabilityCase& c, Tracer& tracer) {
    Reference ref{closest_hits(*make_accelerator(reference_spec, c.mesh), c.rays, tracer), {}};
    const std::vector<std::uint32_t> prims = c.mesh.hittable_triangles();
    ref.ties.resize(c.rays.size());
    for (std::size_t i = 0; i < c.rays.size(); ++i) {
        const Hit& best = ref.hits[i];
        if (!best.found()) continue;
        const Ray& ray = c.rays[i];
        for (std::uint32_t p : prims) {
            double t = 0;
            if (meets_within_slack(ray, c.mesh.triangle(p), tie_barycentric_slack, t) &&
                std::abs(t - best.t) <= tie_rel_tolerance * std::abs(best.t))
                ref.ties[i].push_back(std::int32_t(p));
        }
        // The reference's BVH is tested against brute force; its own answer is tied by definition.
        if (!ref.is_tied(i, best.prim)) ref.ties[i].push_back(best.prim);
    }
    return ref;
}

bool same_answer(const Hit& a, const Hit& b) {
    return a.found() == b.found() && (!a.found() || (a.prim == b.prim && a.t == b.t));
}

void score(CaseOutcome& o, const StabilityCase& c, const Reference& ref, const std::vector<Hit>& got,
           const std::vector<Hit>* same_kernel_brute) {
    o.rays = c.rays.size();
    if (same_kernel_brute) o.traversal_misses = o.traversal_mismatches = 0;
    for (std::size_t i = 0; i < c.rays.size(); ++i) {
        const Hit& hit = got[i];
        const bool expected = c.must_hit.empty() ? ref.hits[i].found() : c.must_hit[i] != 0;
        o.hits += hit.found();
        o.misses += expected && !hit.found();
        o.false_hits += !expected && hit.found();
        o.multi_hit_rays += ref.ties[i].size() > 1;
        if (hit.found() && ref.hits[i].found()) {
            if (ref.is_tied(i, hit.prim))
                o.max_t_error_ulps = std::max(o.max_t_error_ulps, t_error_ulps(c.rays[i], hit.t, ref.hits[i].t));
            else
                ++o.wrong_prim;
        }
        if (!c.source.empty() && hit.found() && hit.prim == c.source[i] && hit.t < c.self_hit_epsilon) ++o.self_hits;
        if (same_kernel_brute) {
            const Hit& brute = (*same_kernel_brute)[i];
            if (brute.found() && !hit.found())
                ++*o.traversal_misses;
            else if (!same_answer(brute, hit))
                ++*o.traversal_mismatches;
        }
    }
}

CaseReport run_case(const CaseInfo& info, const std::vector<std::string>& configurations, CaseSize size,
                    Tracer& tracer) {
    const StabilityCase c = info.make(size);
    CaseReport report{&info, c.mesh.size(), c.mesh.degenerate_count(), c.rays.size()};
    const Reference ref = reference_for(c, tracer);
    for (std::size_t i = 0; i < c.rays.size(); ++i) {
        report.multi_hit_rays += ref.ties[i].size() > 1;
        report.reference_misses += !c.must_hit.empty() && c.must_hit[i] && !ref.hits[i].found();
    }

    std::map<KernelKind, std::vector<Hit>> brute_by_kernel;
    const auto brute = [&](KernelKind k) -> const std::vector<Hit>& {
        auto it = brute_by_kernel.find(k);
        if (it == brute_by_kernel.end()) {
            const std::string spec = "brute:kernel=" + std::string(kernel_name(k));
            it = brute_by_kernel.emplace(k, closest_hits(*make_accelerator(spec, c.mesh), c.rays, tracer)).first;
        }
        return it->second;
    };

    for (const std::string& configuration : configurations) {
        const Spec spec = parse_spec(configuration);
        CaseOutcome o{configuration, spec.canonical()};
        try {
            const auto accel = make_accelerator(configuration, c.mesh);
            o.degenerate_triangles = accel->stats().degenerate_triangles;
            const std::vector<Hit> got = closest_hits(*accel, c.rays, tracer, &o.trace_seconds);
            // A traversal's own errors show against brute force with its kernel.
            const std::optional<KernelKind> kernel = spec_kernel(spec);
            const bool has_traversal = spec_robust(spec).has_value();
            score(o, c, ref, got, kernel && has_traversal ? &brute(*kernel) : nullptr);
        } catch (const std::exception& e) {
            o.error = e.what();
        }
        report.outcomes.push_back(std::move(o));
    }
    return report;
}

}  // namespace

double t_error_ulps(const Ray& ray, float t, float reference) {
    const Vec3d o(ray.org), d(ray.dir);
    const double scale = std::max({max_component(abs(o)), max_component(abs(o + d * double(reference))),
                                   double(std::numeric_limits<float>::min())});
    const float at = float(scale);
    const double ulp = double(std::nextafter(at, INFINITY)) - double(at);
    return std::abs(double(t) - double(reference)) * length(d) / ulp;
}

std::vector<std::string> default_stability_configurations() {
    std::vector<std::string> out;
    for (const AcceleratorInfo& info : accelerator_registry())
        for (std::string& c : info.traits.stability_configurations()) out.push_back(std::move(c));
    return out;
}

StabilityReport run_stability(const std::vector<std::string>& configurations, CaseSize size,
                              const std::vector<std::string>& case_ids) {
    for (const std::string& c : configurations) parse_spec(c);  // a bad spec fails before any work
    for (const std::string& id : case_ids)
        if (std::none_of(stability_cases().begin(), stability_cases().end(), [&](const CaseInfo& c) { return c.id == id; }))
            throw std::invalid_argument("unknown stability case '" + id + "'");

    StabilityReport report{size == CaseSize::small ? "small" : "full", configurations, {}};
    Tracer tracer(1);
    for (const CaseInfo& info : stability_cases()) {
        if (!case_ids.empty() && std::find(case_ids.begin(), case_ids.end(), info.id) == case_ids.end()) continue;
        const auto start = std::chrono::steady_clock::now();
        report.cases.push_back(run_case(info, configurations, size, tracer));
        std::fprintf(stderr, "stability: case %-4s %-20s %.2f s\n", info.id.c_str(), info.name.c_str(),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    return report;
}

}  // namespace raybench
