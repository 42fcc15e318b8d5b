#pragma once
// Each command of the DESIGN.md contract adds itself to the program as a
// CLI11 subcommand; main.cpp only assembles them and turns errors into exit 1.
#include <CLI/CLI.hpp>

namespace raybench::cli {

/// For an unsigned option (a count, a seed): CLI11 reads "-5" into one as
/// 2^64 - 5, which then passes for a huge count, so a sign is refused.
inline const CLI::Validator unsigned_number(
    [](std::string& value) {
        const std::size_t first = value.find_first_not_of(" \t");
        return first != std::string::npos && value[first] == '-' ? value + " is negative" : std::string();
    },
    "", "unsigned");

void add_list(CLI::App& app);
void add_gen(CLI::App& app);
void add_rays(CLI::App& app);
void add_trace(CLI::App& app);
void add_bench(CLI::App& app);
void add_simplify(CLI::App& app);
void add_stability(CLI::App& app);

}  // namespace raybench::cli
