#include "harness/accuracy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace raybench {

namespace {

/// (p99, max) of `values`, which it reorders.
std::pair<double, double> p99_and_max(std::vector<double>& values) {
    if (values.empty()) return {0, 0};
    const std::size_t k = std::min(values.size() - 1, std::size_t(std::ceil(0.99 * double(values.size()))) - 1);
    std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
    return {values[k], *std::max_element(values.begin(), values.end())};
}

void check_sizes(std::size_t a, std::size_t b, const char* what) {
    if (a != b) throw std::invalid_argument(std::string(what) + ": different ray counts");
}

/// The counts every comparison of closest hits shares (rays, reference hits,
/// misses, false hits); `both_hit(i)` handles the rays both answers hit.
template <class BothHit>
AccuracyMetrics compare_hits(std::span<const Hit> reference, std::span<const Hit> candidate, BothHit&& both_hit) {
    AccuracyMetrics m;
    m.rays = reference.size();
    for (std::size_t i = 0; i < reference.size(); ++i) {
        const bool r = reference[i].found(), c = candidate[i].found();
        m.reference_hits += r;
        if (r != c)
            (r ? m.misses : m.false_hits)++;
        else if (r)
            both_hit(i, m);
    }
    return m;
}

}  // namespace

AccuracyMetrics compare_closest(std::span<const Hit> reference, std::span<const Hit> candidate,
                                double rel_t_tolerance) {
    check_sizes(reference.size(), candidate.size(), "compare_closest");
    std::vector<double> errors;
    AccuracyMetrics m = compare_hits(reference, candidate, [&](std::size_t i, AccuracyMetrics& counts) {
        const Hit &r = reference[i], &c = candidate[i];
        // Relative to |t|; a t of exactly 0 (a ray starting on the surface)
        // must not divide by zero.
        const double error = std::abs(double(c.t) - double(r.t)) / std::max(std::abs(double(r.t)), 1e-30);
        if (c.prim != r.prim && error > rel_t_tolerance)
            ++counts.wrong_prim;
        else
            errors.push_back(error);
    });
    std::tie(m.p99_rel_t_error, m.max_rel_t_error) = p99_and_max(errors);
    return m;
}

AccuracyMetrics compare_simplified(std::span<const Hit> reference, std::span<const Hit> candidate,
                                   std::span<const Ray> rays, double scene_diagonal) {
    check_sizes(reference.size(), candidate.size(), "compare_simplified");
    check_sizes(reference.size(), rays.size(), "compare_simplified");
    std::vector<double> distances;
    AccuracyMetrics m = compare_hits(reference, candidate, [&](std::size_t i, AccuracyMetrics&) {
        // Both points lie on the same ray, so their distance is |dt| |d|.
        const double d = std::abs(double(candidate[i].t) - double(reference[i].t)) * length(Vec3d(rays[i].dir));
        distances.push_back(scene_diagonal > 0 ? d / scene_diagonal : d);
    });
    std::tie(m.p99_hit_distance, m.max_hit_distance) = p99_and_max(distances);
    return m;
}

AccuracyMetrics compare_any(std::span<const std::uint8_t> reference, std::span<const std::uint8_t> candidate) {
    check_sizes(reference.size(), candidate.size(), "compare_any");
    AccuracyMetrics m;
    m.rays = reference.size();
    for (std::size_t i = 0; i < reference.size(); ++i) {
        m.reference_hits += reference[i] != 0;
        if ((reference[i] != 0) != (candidate[i] != 0)) (reference[i] ? m.misses : m.false_hits)++;
    }
    return m;
}

}  // namespace raybench
