// `raybench rays KIND --mesh MESH [--count N] [--seed S] [--set key=value ...] --out RAYS`
#include <iostream>
#include <memory>

#include "datasets_gen/mesh_io.h"
#include "datasets_gen/rays/ray_io.h"
#include "datasets_gen/rays/ray_kinds.h"
#include "harness/cli/assignments.h"
#include "harness/cli/commands.h"

namespace raybench::cli {
namespace {

struct RaysOptions {
    std::string kind, mesh, out;
    std::size_t count = 100000;
    std::uint64_t seed = 1;
    std::vector<std::string> set;
};

void run(const RaysOptions& o) {
    const Mesh mesh = read_mesh(o.mesh);
    const std::vector<Ray> rays = generate_rays(o.kind, mesh, o.count, o.seed, parse_assignments(o.set));
    write_rays(rays, o.out);
    std::cerr << o.kind << ": " << rays.size() << " rays -> " << o.out << "\n";
}

}  // namespace

void add_rays(CLI::App& app) {
    auto o = std::make_shared<RaysOptions>();
    CLI::App* cmd = app.add_subcommand("rays", "Generate a set of rays for a mesh");
    cmd->add_option("kind", o->kind, "ray kind (see `raybench list`)")->required();
    cmd->add_option("--mesh", o->mesh, "mesh the rays are aimed at")->required();
    cmd->add_option("--count", o->count, "number of rays")->capture_default_str()->check(unsigned_number);
    cmd->add_option("--seed", o->seed, "random seed")->capture_default_str()->check(unsigned_number);
    cmd->add_option("--set", o->set, "ray-kind parameter key=value (repeatable)");
    cmd->add_option("--out", o->out, "output rays (.csv)")->required();
    cmd->callback([o] { run(*o); });
}

}  // namespace raybench::cli
