// `raybench stability [--accel SPEC ...] [--out FILE.json] [--size small|full] [--case ID ...]`
#include <iostream>
#include <memory>

#include "harness/cli/commands.h"
#include "harness/stability/run.h"
#include "harness/stability/table.h"

namespace raybench::cli {
namespace {

struct StabilityOptions {
    std::vector<std::string> accels, cases;
    std::string out, size = "full";
};

void run(const StabilityOptions& o) {
    const std::vector<std::string> configurations = o.accels.empty() ? default_stability_configurations() : o.accels;
    const StabilityReport report = run_stability(configurations, parse_case_size(o.size), o.cases);
    print_stability_table(report, std::cout);
    if (!o.out.empty()) write_stability_json(report, o.out);
}

}  // namespace

void add_stability(CLI::App& app) {
    auto o = std::make_shared<StabilityOptions>();
    CLI::App* cmd = app.add_subcommand(
        "stability", "Run the numerical-stability catalogue on every configuration and print the table");
    cmd->add_option("--accel", o->accels,
                    "accelerator spec, repeatable (default: every in-house structure x mt, wt, mt64; embree "
                    "robust=0 and 1 on every ISA this CPU has; cgal)");
    cmd->add_option("--out", o->out, "also write the results as JSON");
    cmd->add_option("--size", o->size, "small (seconds, for tests) or full")->capture_default_str()->check(
        CLI::IsMember({"small", "full"}));
    cmd->add_option("--case", o->cases, "run only these cases (ids as printed, e.g. 3b), repeatable");
    cmd->callback([o] { run(*o); });
}

}  // namespace raybench::cli
