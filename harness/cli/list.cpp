// `raybench list`: every accelerator spec with its parameters and defaults,
// every generator and ray kind.
#include <iostream>
#include <sstream>

#include "accels/spec.h"
#include "datasets_gen/generators/generator.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "harness/cli/commands.h"

namespace raybench::cli {
namespace {

/// One parameter's line, the same for structures, generators and ray kinds.
void print_param(const ParamInfo& p) {
    std::cout << "      " << p.key << "=" << describe_values(p, "|") << "  (default " << p.default_value << ")  "
              << p.help << "\n";
}

void print_list() {
    std::cout.precision(12);
    std::cout << "Accelerators (SPEC = name[:key=value,...]):\n";
    for (const AcceleratorInfo& a : accelerator_registry()) {
        std::cout << "  " << a.name << "  - " << a.help << "\n";
        for (const ParamInfo& p : a.params) print_param(p);
    }
    std::cout << "\nGenerators (raybench gen NAME --set key=value):\n";
    for (const GeneratorInfo& g : generator_registry()) {
        std::cout << "  " << g.name << (g.closed ? "  [closed]" : "  [open]") << "  - " << g.help << "\n";
        for (const ParamInfo& p : g.params) print_param(p);
    }
    std::cout << "\nRay kinds (raybench rays KIND --set key=value):\n";
    for (const RayKindInfo& k : ray_kind_registry()) {
        std::cout << "  " << k.name << "  - " << k.help << "\n";
        for (const ParamInfo& p : k.params) print_param(p);
    }
}

}  // namespace

void add_list(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand("list", "List every accelerator spec, generator and ray kind");
    cmd->callback(print_list);
}

}  // namespace raybench::cli
