// raybench: a benchmark and analysis harness for ray/triangle-mesh
// acceleration structures. The commands are the contract of DESIGN.md.
#include <cstdio>
#include <exception>
#include <iostream>

#include "accels/core/excerpt.h"
#include "harness/cli/commands.h"

int main(int argc, char** argv) {
    CLI::App app{"raybench: benchmark and analysis harness for ray/triangle-mesh acceleration structures"};
    app.require_subcommand(1);
    raybench::cli::add_list(app);
    raybench::cli::add_gen(app);
    raybench::cli::add_rays(app);
    raybench::cli::add_trace(app);
    raybench::cli::add_bench(app);
    raybench::cli::add_simplify(app);
    raybench::cli::add_stability(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::RuntimeError& e) {
        return e.get_exit_code();  // a command that reported its own failure
    } catch (const CLI::ParseError& e) {
        // CLI11 has an exit code per error class; the contract is 1 for all,
        // and one line (CLI11's own hint would be a second).
        std::cerr << "raybench: error: " << raybench::one_line(e.what()) << " (see --help)\n";
        return e.get_exit_code() == 0 ? 0 : 1;
    } catch (const std::exception& e) {
        std::cerr << "raybench: error: " << raybench::one_line(e.what()) << "\n";
        return 1;
    }
    return 0;
}
