#pragma once
// The order in which a run's repetitions are measured. Each repetition is its
// own slot, and the slots of the benchmarks that share a scene are shuffled
// among themselves, so that a machine that slows down (another job starts, the
// CPU heats up) slows all of that scene's benchmarks alike instead of the ones
// that happened to run last. Scenes stay one after another: one scene's mesh,
// rays and structures are in memory at a time.
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace raybench {

/// Slots in run order, each the index of the case it measures: every case
/// `repetitions` times. `group[i]` names case i's scene; cases of one group
/// must be contiguous. The same seed gives the same order on every
/// platform: std::mt19937_64's output is fixed by the standard, and the
/// Fisher–Yates shuffle is written out (std::shuffle's is the library's).
inline std::vector<std::size_t> interleaved_order(const std::vector<std::size_t>& group, int repetitions,
                                                  std::uint64_t seed) {
    std::mt19937_64 random(seed);
    std::vector<std::size_t> order;
    order.reserve(group.size() * std::size_t(repetitions));
    for (std::size_t begin = 0; begin < group.size();) {
        std::size_t end = begin;
        while (end < group.size() && group[end] == group[begin]) ++end;
        const std::size_t first = order.size();
        for (int r = 0; r < repetitions; ++r)
            for (std::size_t i = begin; i < end; ++i) order.push_back(i);
        for (std::size_t k = order.size() - first; k > 1; --k)  // the modulo's bias is under 2^-40 here
            std::swap(order[first + k - 1], order[first + std::size_t(random() % k)]);
        begin = end;
    }
    return order;
}

}  // namespace raybench
