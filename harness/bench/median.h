#pragma once
// The median of a handful of timings (builds, repetitions): what raybench
// reports of every repeated measurement, being robust to the outliers a
// shared machine produces.
#include <algorithm>
#include <vector>

namespace raybench {

inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace raybench
