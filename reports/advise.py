"""`python3 -m reports advise`: from measured results only, the cheapest
configuration for a scene that is accurate enough (DESIGN.md, question 3).
A candidate's cost is its build seconds + rays / its rays per second; those
over the allowed error lose, with a verdict saying why."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .model import Benchmark, Needs, Results


class Refused(Exception):
    """The results cannot answer the question; the message says why."""


@dataclass(frozen=True)
class Request:
    results: str  # the result file, for messages
    scene: str  # NAME weighs the full mesh and every NAME@ratio together; NAME@ratio that mesh alone
    tris: int | None = None  # required when the scene was measured at several sizes
    # Unset: the scene's declared needs, else DEFAULTS.
    rays: float | None = None  # rays the user will trace with one build
    query: str | None = None
    max_error: float | None = None  # the largest acceptable model.error_rate
    threads: int = 1


DEFAULTS = Needs(query="closest", max_error=0.0, rays=1e6)


@dataclass(frozen=True)
class Candidate:
    """One measured configuration and what it would cost the user."""

    benchmark: Benchmark
    spec: str  # the canonical spec
    simplify: float  # the share of the scene's triangles kept; 1: the full mesh
    build_seconds: float  # medians over the repetitions
    rays_per_second: float
    error: float  # model.error_rate; inf where the file has no accuracy counters
    cost_seconds: float  # build + rays / rays_per_second
    cost_range: tuple[float, float]  # the lowest and highest cost over the repetitions
    verdict: str = ""  # "chosen", "runner-up: ...", or why it lost


@dataclass(frozen=True)
class Advice:
    request: Request  # with every default filled in
    ranked: list[Candidate]  # chosen first, then the runner-up, then the rest by cost, the inaccurate last
    unmeasured: list[str]  # families with no result for this scene, in the registry's order


def with_needs(request: Request, needs: Needs) -> Request:
    """The request's unset fields from the scene's needs, then DEFAULTS."""
    pick = lambda key: next(v for v in (getattr(request, key), getattr(needs, key), getattr(DEFAULTS, key))
                            if v is not None)
    return replace(request, query=pick("query"), max_error=pick("max_error"), rays=pick("rays"))


def _cost(build: float, rate: float, rays: float) -> float:
    return build + rays / rate if rate > 0 else math.inf


def _candidate(b: Benchmark, rays: float) -> Candidate:
    rate, build = b.counter("rays_per_second") or 0.0, b.counter("build_seconds") or 0.0
    error = b.error_rate
    costs = [_cost(r.get("build_seconds") or build, r.get("rays_per_second") or 0.0, rays) for r in b.repetitions]
    return Candidate(b, b.label or b.traits.canonical, b.simplify, build, rate, math.inf if error is None else error,
                     _cost(build, rate, rays), (min(costs), max(costs)) if costs else (math.inf, math.inf))


def _list(sizes):
    return ", ".join(map(str, sorted(sizes)))


def advise(results: Results, request: Request) -> Advice:
    """Raises Refused when the scene, size, query or thread count has no
    results, or nothing measured meets max_error."""
    req = with_needs(request, results.catalogue.needs(request.scene))
    runs, sizes, scene_seen = [], set(), False
    for b in sorted(results.benchmarks, key=lambda b: b.name):
        n = b.parsed
        if n is None or req.scene not in (n.scene, n.base_scene):
            continue
        scene_seen = True
        if n.query != req.query or n.threads != req.threads:
            continue
        sizes.add(n.tris)
        if req.tris is None or n.tris == req.tris:
            runs.append(b)
    if not scene_seen:
        raise Refused(f"{req.results}: no results for scene '{req.scene}'")
    if not sizes:
        raise Refused(f"{req.results}: scene '{req.scene}' has no {req.query} results with {req.threads} thread(s)")
    if req.tris is None and len(sizes) > 1:
        raise Refused(f"scene '{req.scene}' was measured at {_list(sizes)} triangles; say which with --tris")
    if not runs:
        raise Refused(f"scene '{req.scene}' has no results at {req.tris} triangles (measured: {_list(sizes)})")

    accurate = lambda c: c.error <= req.max_error
    # Accurate enough first, then by cost (ties by name); the rest keep their reason.
    ranked = sorted((_candidate(b, req.rays) for b in runs), key=lambda c: (not accurate(c), c.cost_seconds))
    best = ranked[0]
    if not accurate(best):
        closest = min(ranked, key=lambda c: c.error)
        raise Refused(f"nothing measured for scene '{req.scene}' meets --max-error {req.max_error:.3g}: the most "
                      f"accurate, {closest.spec}, errs by {closest.error:.3g} of its rays")
    for i, c in enumerate(ranked):
        if not accurate(c):
            why = "no accuracy counters" if c.error == math.inf else f"{c.error:.3g} > {req.max_error:.3g}" + (
                " (wrong answers, or p99 hit distance / diagonal)" if c.simplify != 1.0 else " of rays wrong")
            verdict = f"too inaccurate: {why}"
        elif i == 0:
            verdict = "chosen"
        elif i == 1:
            verdict = f"runner-up: {c.cost_seconds - best.cost_seconds:.3g} s slower"
        else:
            verdict = f"too slow: {c.cost_seconds:.3g} s against {best.cost_seconds:.3g} s"
        ranked[i] = replace(c, verdict=verdict)
    measured = {c.benchmark.family for c in ranked}
    unmeasured = [f for f in results.catalogue.families if f not in measured]
    return Advice(req, ranked, unmeasured)


def render(advice: Advice) -> str:
    """The recommendation, then every candidate with its verdict, then the
    families not measured."""
    r, best = advice.request, advice.ranked[0]
    use = f"  use {best.spec}"
    if best.simplify != 1.0:
        use += f" on the mesh simplified to {best.simplify:.3g} (raybench simplify --ratio {best.simplify:.3g})"
    use += (f"  (build {best.build_seconds:.3g} s + {r.rays:.3g} rays at {best.rays_per_second / 1e6:.3g} Mrays/s"
            f" = {best.cost_seconds:.3g} s, error {best.error:.3g})")
    lines_margin = []
    runner_up = next((c for c in advice.ranked[1:] if c.verdict.startswith("runner-up")), None)
    if runner_up is not None:
        margin = runner_up.cost_seconds / best.cost_seconds - 1
        overlap = runner_up.cost_range[0] <= best.cost_range[1]
        lines_margin.append(
            f"  margin over the runner-up {runner_up.spec}: {margin:+.1%}, "
            + ("WITHIN the spread of their repetitions" if overlap else "beyond the spread of their repetitions")
            + f" ({best.cost_range[0]:.3g}-{best.cost_range[1]:.3g} s against "
              f"{runner_up.cost_range[0]:.3g}-{runner_up.cost_range[1]:.3g} s)"
            + ("; another run may choose the runner-up" if overlap else
               "; runs on a shared machine differ more than repetitions do, so confirm a small margin with a "
               "second run" if margin < 0.1 else ""))
    width = max([len("configuration")] + [len(c.spec) for c in advice.ranked])
    lines = [f"Scene {r.scene}, {r.rays:.3g} rays per build, {r.query} hits, {r.threads} thread(s), "
             f"error at most {r.max_error:.3g}:", use, *lines_margin, "",
             f"{'configuration':<{width}} {'mesh':>6} {'build s':>10} {'Mrays/s':>10} {'total s':>10} {'error':>10}"
             "  verdict"]
    lines += [f"{c.spec:<{width}} {c.simplify:6.3g} {c.build_seconds:10.3g} {c.rays_per_second / 1e6:10.3g} "
              f"{c.cost_seconds:10.3g} {c.error:10.3g}  {c.verdict}" for c in advice.ranked]
    lines += [f"{family:<{width}}  not measured for this scene" for family in advice.unmeasured]
    return "\n".join(lines)
