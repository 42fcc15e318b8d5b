#include "accuracy.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace raybench {

AccuracyMetrics compare_closest(std::span<const Hit> reference, std::span<const Hit> candidate,
                                double rel_t_tolerance) {
    if (reference.size() != candidate.size()) throw std::invalid_argument("compare_closest: different ray counts");
    AccuracyMetrics m;
    m.rays = reference.size();
    std::vector<double> errors;
    for (std::size_t i = 0; i < reference.size(); ++i) {
        const Hit& r = reference[i];
        const Hit& c = candidate[i];
        m.reference_hits += r.found();
        if (r.found() != c.found()) {
            (r.found() ? m.misses : m.false_hits)++;
            continue;
        }
        if (!r.found()) continue;
        // Relative to |t|; a t of exactly 0 (a ray starting on the surface)
        // must not divide by zero.
        const double scale = std::max(std::abs(double(r.t)), 1e-30);
        const double error = std::abs(double(c.t) - double(r.t)) / scale;
        if (c.prim != r.prim && error > rel_t_tolerance) {
            ++m.wrong_prim;
            continue;
        }
        errors.push_back(error);
    }
    if (!errors.empty()) {
        const std::size_t k = std::min(errors.size() - 1, std::size_t(std::ceil(0.99 * double(errors.size()))) - 1);
        std::nth_element(errors.begin(), errors.begin() + std::ptrdiff_t(k), errors.end());
        m.p99_rel_t_error = errors[k];
        m.max_rel_t_error = *std::max_element(errors.begin(), errors.end());
    }
    return m;
}

AccuracyMetrics compare_any(std::span<const std::uint8_t> reference, std::span<const std::uint8_t> candidate) {
    if (reference.size() != candidate.size()) throw std::invalid_argument("compare_any: different ray counts");
    AccuracyMetrics m;
    m.rays = reference.size();
    for (std::size_t i = 0; i < reference.size(); ++i) {
        m.reference_hits += reference[i] != 0;
        if ((reference[i] != 0) != (candidate[i] != 0)) (reference[i] ? m.misses : m.false_hits)++;
    }
    return m;
}

}  // namespace raybench
