// `raybench simplify --mesh MESH --ratio R --out MESH`
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include "datasets_gen/mesh_io.h"
#include "datasets_gen/simplify.h"
#include "harness/cli/commands.h"

namespace raybench::cli {
namespace {

struct SimplifyOptions {
    std::string mesh, out;
    double ratio = 0;
};

void run(const SimplifyOptions& o) {
    // Checked before the (possibly long) read.
    if (!(o.ratio > 0 && o.ratio <= 1))
        throw std::invalid_argument("--ratio " + (std::ostringstream() << o.ratio).str() + " is not in (0, 1]");
    const Mesh input = read_mesh(o.mesh);
    try {
        const Mesh output = simplify(input, o.ratio);
        write_mesh(output, o.out);
        std::cerr << "simplify: " << input.size() << " -> " << output.size() << " triangles -> " << o.out << "\n";
    } catch (const SimplifyError& e) {
        throw SimplifyError(o.mesh + ": " + e.what());
    }
}

}  // namespace

void add_simplify(CLI::App& app) {
    auto o = std::make_shared<SimplifyOptions>();
    CLI::App* cmd = app.add_subcommand("simplify", "Decimate a mesh to a share of its triangles (OpenMesh quadrics)");
    cmd->add_option("--mesh", o->mesh, "input mesh (.obj, .ply, .off or .stl)")->required();
    cmd->add_option("--ratio", o->ratio, "share of the triangles to keep, in (0, 1]")->required();
    cmd->add_option("--out", o->out, "output mesh (.ply, .obj or .off)")->required();
    cmd->callback([o] { run(*o); });
}

}  // namespace raybench::cli
