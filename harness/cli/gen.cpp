// `raybench gen GENERATOR [--tris N] [--seed S] [--set key=value ...] --out MESH`
#include <iostream>
#include <memory>

#include "datasets_gen/generators/generator.h"
#include "datasets_gen/mesh_io.h"
#include "harness/cli/assignments.h"
#include "harness/cli/commands.h"

namespace raybench::cli {
namespace {

struct GenOptions {
    std::string generator;
    std::size_t tris = 10000;
    std::uint64_t seed = 1;
    std::vector<std::string> set;
    std::string out;
};

void run(const GenOptions& o) {
    const Mesh mesh = generate(o.generator, o.tris, o.seed, parse_assignments(o.set));
    write_mesh(mesh, o.out);
    std::cerr << o.generator << ": " << mesh.size() << " triangles, " << mesh.vertices().size() << " vertices, "
              << mesh.degenerate_count() << " degenerate -> " << o.out << "\n";
}

}  // namespace

void add_gen(CLI::App& app) {
    auto o = std::make_shared<GenOptions>();
    CLI::App* cmd = app.add_subcommand("gen", "Generate a procedural mesh");
    cmd->add_option("generator", o->generator, "generator name (see `raybench list`)")->required();
    cmd->add_option("--tris", o->tris, "target triangle count")->capture_default_str()->check(unsigned_number);
    cmd->add_option("--seed", o->seed, "random seed")->capture_default_str()->check(unsigned_number);
    cmd->add_option("--set", o->set, "generator parameter key=value (repeatable)");
    cmd->add_option("--out", o->out, "output mesh (.ply, .obj or .off)")->required();
    cmd->callback([o] { run(*o); });
}

}  // namespace raybench::cli
