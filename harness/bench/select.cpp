#include "harness/bench/select.h"

#include <cstdio>
#include <regex>
#include <stdexcept>

namespace raybench {

Shard Shard::parse(const std::string& text) {
    Shard s;
    char slash = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &s.index, &slash, &s.count, &extra) != 3 || slash != '/' ||
        s.count < 1 || s.index < 1 || s.index > s.count)
        throw std::invalid_argument("--shard '" + text + "': expected i/N with 1 <= i <= N");
    return s;
}

std::vector<BenchCase> select_cases(const Sweep& sweep, const std::string& filter, Shard shard, bool only_needed) {
    std::vector<BenchCase> all = expand(sweep);
    std::vector<BenchCase> out;
    std::regex re;
    try {
        re = std::regex(filter.empty() ? ".*" : filter);
    } catch (const std::regex_error& e) {
        throw std::invalid_argument("--filter '" + filter + "': " + e.what());
    }
    for (std::size_t i = 0; i < all.size(); ++i)
        if (int(i % std::size_t(shard.count)) == shard.index - 1 && std::regex_search(all[i].name(), re) &&
            (!only_needed || all[i].scene->needs.admits(all[i].accel, all[i].query)))
            out.push_back(all[i]);
    return out;
}

}  // namespace raybench
