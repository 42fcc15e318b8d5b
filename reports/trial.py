"""How far this machine's verdicts can be trusted, measured with real runs
(`python3 -m reports trial`): identical runs of a small nightly-like sweep,
every other one beside a CPU-burning process, each checked against the
earlier ones as `history check` would (a flag is a false regression), and as
many runs of costlier work under the same benchmark names (a genuine
slowdown of 25-35% in tracing, a watertight kernel swapped for
Möller–Trumbore, a 15x slower build) and of slightly costlier work (a
genuine slowdown of about 10%), each checked against the identical runs (a
missed flag is a missed regression). Per metric it prints these counts and
the run-to-run spread of the benchmarks' medians."""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from .compare import Thresholds, judge_benchmark
from .model import METRICS, ResultsError, load_results, metric_value


def _sweep(sphere_accels, edges_accel=None) -> str:
    accels = ", ".join(map(json.dumps, sphere_accels))
    edges = "" if edges_accel is None else f"""
[[scene]]
name = "edges"
generator = "sphere"
tris = 20000
rays = "edges"
ray_count = 20000
seed = 3
accels = [{json.dumps(edges_accel)}]
"""
    return f"""[run]
accels = ["bvh:split=sah-binned"]
repetitions = 5
build_repetitions = 3
min_time = 0.05

[[scene]]
name = "ball"
generator = "sphere"
tris = 20000
ray_count = 20000
seed = 3
accels = [{accels}]
{edges}"""


# What the trial's nightly measures: a SAH and a median BVH, and the
# watertight kernel on rays aimed at edges (where wrong answers happen).
NIGHTLY = _sweep(["bvh:split=sah-binned", "bvh:split=median"], "bvh:split=sah-binned,kernel=wt")

# The same names measured with costlier work: each benchmark on the left of
# RENAMED is traced as on the right and renamed, so its numbers are real
# measurements of what the code under that name would do had it regressed so.
COSTLIER = _sweep(["bvh:split=median", "kdtree:split=sah,ct=15"], "bvh:split=sah-binned")
RENAMED = {
    # 25-35% slower to trace: median splits instead of SAH
    "ball/20000/random/bvh:split=median/closest/1": "ball/20000/random/bvh:split=sah-binned/closest/1",
    # a kd-tree of Wald & Havran's costs builds about 6x slower and keeps 17% more memory than a median BVH
    "ball/20000/random/kdtree:split=sah,ct=15/closest/1": "ball/20000/random/bvh:split=median/closest/1",
    # Möller–Trumbore where the watertight kernel was: more false hits and wrong triangles
    "edges/20000/edges/bvh:split=sah-binned/closest/1": "edges/20000/edges/bvh:split=sah-binned,kernel=wt/closest/1",
}
SLOWER = RENAMED["ball/20000/random/bvh:split=median/closest/1"]  # the genuine slowdown

# About 10% more work under the SAH BVH's name: the double-precision
# Möller–Trumbore kernel where the single-precision one was (12% more
# instructions per ray on this sweep).
SLIGHTLY_COSTLIER = _sweep(["bvh:split=sah-binned,kernel=mt64"])
SLIGHTLY_RENAMED = {"ball/20000/random/bvh:split=sah-binned,kernel=mt64/closest/1": SLOWER}


def bench(raybench, folder: Path, name: str, sweep: str, cache: Path, flags=()) -> Path:
    """Runs `raybench bench` on a sweep text with `flags`; the result file."""
    (folder / f"{name}.toml").write_text(sweep)
    out = folder / f"{name}.json"
    subprocess.run([str(raybench), "bench", "--config", str(folder / f"{name}.toml"), "--out", str(out),
                    "--cache", str(cache), *flags], check=True, capture_output=True)
    return out


def renamed_run(raybench, folder: Path, name: str, sweep: str, renames: dict, cache: Path, **flags) -> Path:
    """A sweep measured, then its benchmarks renamed (old run name: new)."""
    measured = bench(raybench, folder, name + "-measured", sweep, cache, **flags)
    data = json.loads(measured.read_text())
    for entry in data["benchmarks"]:
        old = entry["run_name"]
        if old in renames:
            entry["run_name"] = renames[old]
            entry["name"] = renames[old] + entry["name"][len(old):]  # an aggregate keeps its _median
    accels = data["raybench"]["accelerators"]
    for old, new in renames.items():
        accels.setdefault(new.split("/")[3], accels[old.split("/")[3]])
    out = folder / f"{name}.json"
    out.write_text(json.dumps(data))
    return out


def costlier_run(raybench, folder: Path, name: str, cache: Path, **flags) -> Path:
    """The costlier work measured and renamed to the nightly's names."""
    return renamed_run(raybench, folder, name, COSTLIER, RENAMED, cache, **flags)


def busy_bench(raybench, folder, name, sweep, cache, **flags) -> Path:
    """`bench` beside a process that keeps one core busy."""
    burner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        return bench(raybench, folder, name, sweep, cache, **flags)
    finally:
        burner.kill()
        burner.wait()


COUNTED = ("--instructions",)


def run_trial(raybench, runs: int = 10, window: int = 10, thresholds=Thresholds(), progress=print) -> str:
    if not (Path(raybench).is_file() and os.access(raybench, os.X_OK)):  # before the first run says it starts
        raise ResultsError(f"{raybench}: no raybench program there (build it, or pass --raybench)")
    with tempfile.TemporaryDirectory(prefix="raybench-trial-") as tmp:
        folder, cache = Path(tmp), Path(tmp) / "cache"
        identical, costlier, slightly = [], [], []
        for i in range(runs):
            progress(f"[trial] run {i + 1}/{runs}{' (beside a busy process)' if i % 2 else ''}")
            make = busy_bench if i % 2 else bench
            # Counting instructions too, so that every metric is measured.
            identical.append(load_results(make(raybench, folder, f"same-{i}", NIGHTLY, cache, flags=COUNTED)))
            costlier.append(load_results(costlier_run(raybench, folder, f"costlier-{i}", cache, flags=COUNTED)))
            slightly.append(load_results(renamed_run(raybench, folder, f"slightly-{i}", SLIGHTLY_COSTLIER,
                                                     SLIGHTLY_RENAMED, cache, flags=COUNTED)))
    names = [b.name for b in identical[0].benchmarks]
    reps = [{b.name: b.repetitions for b in r.benchmarks} for r in identical]
    first = thresholds.history_runs  # the first run a history check can judge
    checks = (runs - first) * len(names)
    lines = [f"| metric | false regressions (of {checks} checks) | 25-35% slowdown flagged (of {runs}), its size "
             f"| ~10% slowdown flagged (of {runs}), its size "
             "| run-to-run spread of medians (CV, median over benchmarks) |", "|---|---:|---:|---:|---:|"]
    for metric in METRICS:
        verdicts = [judge_benchmark(name, [r[name] for r in reps[max(0, i - window):i]], reps[i][name], metric,
                                    thresholds) for i in range(first, runs) for name in names]
        false = sum(v is not None and v.verdict == "regression" for v in verdicts)

        def flagged(slower_runs):
            """How many of the slower runs are flagged, and their median change."""
            found = [judge_benchmark(SLOWER, [x[SLOWER] for x in reps[-window:]],
                                     next(b.repetitions for b in r.benchmarks if b.name == SLOWER), metric,
                                     thresholds) for r in slower_runs]
            sizes = [v.change for v in found if v is not None]
            count = sum(v is not None and v.verdict == "regression" for v in found)
            return f"{count}, {statistics.median(sizes):+.1%}" if sizes else None

        spreads = []
        for name in names:
            medians = [statistics.median(v) for r in reps
                       if (v := [m for rep in r[name] if (m := metric_value(rep, metric)) is not None])]
            if len(medians) == runs:
                spreads.append(statistics.stdev(medians) / statistics.mean(medians))
        much, little = flagged(costlier), flagged(slightly)
        lines.append(f"| {metric} | {false} | {much} | {little} | {statistics.median(spreads):.1%} |"
                     if much and little and spreads else f"| {metric} | not recorded |")
    return "\n".join(lines)
