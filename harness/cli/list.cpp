// `raybench list`: every accelerator spec with its parameters and defaults,
// every generator and ray kind.
#include <iostream>
#include <sstream>

#include "commands.h"
#include "generators/generator.h"
#include "rays/ray_kinds.h"
#include "spec.h"

namespace raybench::cli {
namespace {

void print_list() {
    std::cout.precision(12);
    std::cout << "Accelerators (SPEC = name[:key=value,...]):\n";
    for (const AcceleratorInfo& a : accelerator_registry()) {
        std::cout << "  " << a.name << "  - " << a.help << "\n";
        for (const ParamInfo& p : a.params)
            std::cout << "      " << p.key << "=" << describe_values(p, "|") << "  (default " << p.default_value << ")  "
                      << p.help << "\n";
    }
    std::cout << "\nGenerators (raybench gen NAME --set key=value):\n";
    for (const GeneratorInfo& g : generator_registry()) {
        std::cout << "  " << g.name << (g.closed ? "  [closed]" : "  [open]") << "  - " << g.help << "\n";
        for (const GeneratorParam& p : g.params)
            std::cout << "      " << p.key << " in [" << p.min << ", " << p.max << "]  (default " << p.default_value
                      << ")  " << p.help << "\n";
    }
    std::cout << "\nRay kinds (raybench rays KIND --set key=value):\n";
    for (const RayKindInfo& k : ray_kind_registry()) {
        std::cout << "  " << k.name << "  - " << k.help << "\n";
        for (const RayKindParam& p : k.params) {
            std::string values;
            for (const std::string& v : p.values) values += (values.empty() ? "" : "|") + v;
            std::cout << "      " << p.key << "=" << values << "  (default " << p.default_value << ")  " << p.help
                      << "\n";
        }
    }
}

}  // namespace

void add_list(CLI::App& app) {
    CLI::App* cmd = app.add_subcommand("list", "List every accelerator spec, generator and ray kind");
    cmd->callback(print_list);
}

}  // namespace raybench::cli
