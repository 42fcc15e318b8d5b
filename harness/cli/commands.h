#pragma once
// Each command of the DESIGN.md contract adds itself to the program as a
// CLI11 subcommand; main.cpp only assembles them and turns errors into exit 1.
#include <CLI/CLI.hpp>

namespace raybench::cli {

void add_list(CLI::App& app);
void add_gen(CLI::App& app);
void add_rays(CLI::App& app);
void add_trace(CLI::App& app);
void add_bench(CLI::App& app);
void add_simplify(CLI::App& app);
void add_stability(CLI::App& app);

}  // namespace raybench::cli
