// `raybench advise --results RESULTS.json --scene NAME [--tris N] [--rays N]
//                  [--query closest|any] [--max-error E] [--threads T]`
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>

#include "advise.h"
#include "commands.h"
#include "trace.h"

namespace raybench::cli {
namespace {

struct AdviseOptions {
    AdviceRequest request;
    std::size_t tris = 0;
    double rays = 0, max_error = -1;
    std::string query;
};

void print(const Advice& a) {
    const AdviceRequest& r = a.request;
    const Candidate& best = a.ranked.front();
    std::printf("Scene %s, %.3g rays per build, %s hits, %d thread(s), error at most %.3g:\n", r.scene.c_str(),
                *r.rays, r.query == Query::closest ? "closest" : "any", r.threads, *r.max_error);
    std::printf("  use %s", best.spec.c_str());
    if (best.simplify != 1.0) std::printf(" on the mesh simplified to %.3g (raybench simplify --ratio %.3g)", best.simplify, best.simplify);
    std::printf("  (build %.3g s + %.3g rays at %.3g Mrays/s = %.3g s, error %.3g)\n\n", best.build_seconds, *r.rays,
                best.rays_per_second / 1e6, best.cost_seconds, best.error);
    int width = 13;  // "configuration"
    for (const Candidate& c : a.ranked) width = std::max(width, int(c.spec.size()));
    std::printf("%-*s %6s %10s %10s %10s %10s  %s\n", width, "configuration", "mesh", "build s", "Mrays/s", "total s",
                "error", "verdict");
    for (const Candidate& c : a.ranked)
        std::printf("%-*s %6.3g %10.3g %10.3g %10.3g %10.3g  %s\n", width, c.spec.c_str(), c.simplify,
                    c.build_seconds, c.rays_per_second / 1e6, c.cost_seconds, c.error, c.verdict.c_str());
    for (const std::string& family : a.unmeasured)
        std::printf("%-*s  not measured for this scene\n", width, family.c_str());
}

}  // namespace

void add_advise(CLI::App& app) {
    auto o = std::make_shared<AdviseOptions>();
    CLI::App* cmd = app.add_subcommand("advise", "Recommend the cheapest measured configuration that is accurate enough");
    cmd->add_option("--results", o->request.results, "a raybench bench result file")->required();
    cmd->add_option("--scene", o->request.scene, "scene name from the sweep")->required();
    cmd->add_option("--tris", o->tris, "scene size, when it was measured at several");
    cmd->add_option("--rays", o->rays, "rays traced per build (default: the scene's needs, else 1e6)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--query", o->query, "closest or any (default: the scene's needs, else closest)")
        ->check(CLI::IsMember({"closest", "any"}));
    cmd->add_option("--max-error", o->max_error,
                    "largest acceptable fraction of wrong answers, and for a simplified mesh of p99 hit distance / "
                    "scene diagonal (default: the scene's needs, else 0)")
        ->check(CLI::Range(0.0, 1.0));
    cmd->add_option("--threads", o->request.threads, "thread count the results were measured with")
        ->capture_default_str()
        ->check(CLI::Range(1, 1024));
    cmd->callback([o] {
        AdviceRequest r = o->request;
        if (!o->query.empty()) r.query = parse_query(o->query);
        if (o->rays > 0) r.rays = o->rays;
        if (o->max_error >= 0) r.max_error = o->max_error;
        if (o->tris > 0) r.tris = o->tris;
        print(advise(r));
    });
}

}  // namespace raybench::cli
