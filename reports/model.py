"""The results model: the one place in reports/ that knows how a `raybench
bench` result file is shaped (DESIGN.md, "Results"). It holds the benchmark
name format, the counters and what they mean, the error rate, the baseline
spec, the compiled commit, what the file's `raybench` block says about its
structures and scenes (and what stands in for it in files written before the
block existed), and the reading of files into `Results` and `Benchmark`s.
Every other module of the package imports what it needs from here."""

from __future__ import annotations

import contextlib
import json
import math
import os
import secrets
import statistics
import sys
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import Iterable, Mapping

from . import interrupt

# --- benchmark names ----------------------------------------------------------

QUERIES = ("closest", "any")


@dataclass(frozen=True)
class Name:
    """A benchmark name, `scene/tris/rays/spec/query/threads` (DESIGN.md,
    "Benchmark names"). Specs hold no '/', so the name splits exactly; a
    scene traced through its simplified mesh is `scene@ratio`."""

    scene: str
    tris: int  # the requested size; 0 for a mesh file
    rays: str  # the ray kind
    spec: str  # as the sweep wrote it
    query: str
    threads: int

    @property
    def base_scene(self) -> str:
        """The scene without its simplification ratio."""
        return self.scene.partition("@")[0]

    def __str__(self) -> str:
        return "/".join((self.scene, str(self.tris), self.rays, self.spec, self.query, str(self.threads)))


def parse_name(text: str) -> Name | None:
    """The parts of a raybench benchmark name; None for any other name."""
    p = text.split("/")
    if len(p) != 6 or not p[1].isdigit() or not p[5].isdigit() or ":" in p[0]:
        return None
    return Name(p[0], int(p[1]), p[2], p[3], p[4], int(p[5]))


# --- counters -----------------------------------------------------------------

# The counters of a result entry as the reports read them (DESIGN.md,
# "Counters", where they are defined in full); Benchmark.counter refuses any
# other name, so a typo cannot read as "not measured".
COUNTERS = {
    "rays_per_second": "rays traced per second of wall time of the traces",
    "trace_cpu_seconds": "CPU time of the tracing threads per pass, summed over them (s)",
    "baseline_ratio": "the baseline's wall time / this one's, passes interleaved on the same rays (>1: faster)",
    "load_average": "the machine's 1-minute load average after the repetition",
    "steal_fraction": "share of the machine's CPU time stolen by the hypervisor during the repetition",
    "rays": "rays in the scene's ray set",
    "triangles": "triangles of the mesh traced (of the simplified mesh for scene@ratio)",
    "threads": "tracing and build threads",
    "trace_threads": "threads the traces could run on, the fewest of any pass",
    "build_seconds": "median build time (s)",
    "memory_bytes": "everything the structure keeps: structure_bytes + geometry_bytes",
    "structure_bytes": "the structure alone",
    "geometry_bytes": "the triangle data the structure keeps",
    "bytes_per_triangle": "memory_bytes / triangles",
    "nodes_per_ray": "nodes visited per ray (counting traversal; in-house structures only)",
    "tris_per_ray": "triangle tests per ray (counting traversal; in-house structures only)",
    "sah_cost": "the tree's normalised SAH cost (bvh, kdtree)",
    "misses": "rays the reference hit and the structure missed",
    "false_hits": "rays the reference missed and the structure hit",
    "wrong_prim": "rays both hit, on another triangle at another t",
    "max_rel_t_error": "largest |t - t_ref| / |t_ref|",
    "p99_rel_t_error": "its 99th percentile",
    "trace_instructions_per_ray": "instructions of one single-threaded pass over the rays / rays (bench --instructions)",
    "build_instructions_per_triangle": "instructions of one single-threaded build / triangles (bench --instructions)",
    "simplify": "the simplification ratio; 1 for the full mesh",
    "max_hit_distance": "largest hit-point distance to the full mesh's hit, relative to its diagonal",
    "p99_hit_distance": "its 99th percentile",
}

# The counters that count wrong answers against the reference.
WRONG_ANSWERS = ("misses", "false_hits", "wrong_prim")

# Entry keys that are Google Benchmark's own, not raybench's counters.
BOOKKEEPING = {
    "name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
    "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit", "label",
    "aggregate_name", "aggregate_unit", "error_occurred", "error_message",
}

TIME_UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def finite_number(counters: Mapping, key: str) -> float | None:
    v = counters.get(key)
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isnan(v)
    return float(v) if ok else None


def wrong_answers(counters: Mapping) -> float | int | None:
    """misses + false_hits + wrong_prim; None if one is missing. Also reads
    the results of the stability JSON, which count the same way."""
    if any(finite_number(counters, k) is None for k in WRONG_ANSWERS):
        return None
    return sum(counters[k] for k in WRONG_ANSWERS)  # integers stay integers


def error_rate(counters: Mapping) -> float | None:
    """The error a configuration is judged by (`reports advise`, the report):
    (misses + false_hits + wrong_prim) / rays against the full mesh's
    reference; for a simplified mesh (simplify < 1) the larger of that and
    p99_hit_distance, which is already relative to the full mesh's diagonal
    (absent, as for the any-hit query, it counts 0). None where the rays or a
    wrong-answer counter is missing."""
    wrong, rays = wrong_answers(counters), finite_number(counters, "rays")
    if wrong is None or not rays:
        return None
    rate = wrong / rays
    if (finite_number(counters, "simplify") or 1.0) != 1.0:
        rate = max(rate, finite_number(counters, "p99_hit_distance") or 0.0)
    return rate


# --- metrics: what a change in speed is judged on ----------------------------
# Each is a cost per pass (larger is slower), read from one repetition: a
# result entry's counters with its real time as "real_time_ms", or a history
# row with the same keys.

METRICS = {
    "wall": "wall time per pass (ms): what a user waits for, and what a busy machine slows",
    "cpu": "CPU time of the tracing threads per pass (ms, trace_cpu_seconds): grows with the work, not with "
           "another process holding the core",
    "ratio": "time per pass in units of the sweep's baseline traced interleaved with it (1 / baseline_ratio): "
             "cancels whatever slows both",
    "instructions": "instructions per ray of one single-threaded pass, counted by callgrind (bench --instructions): "
                    "the same for the same binary and input, whatever else the machine runs",
}
# Metrics that repeat exactly for the same code: a change is judged on its
# size alone, with no test of significance over repetitions.
DETERMINISTIC = {"instructions"}
# `auto`: the most noise-resistant metric a benchmark has: instructions
# where counted (deterministic); else ratio, unless it is the baseline
# itself (always 1) or has none; then cpu; then wall.
# Measured on a shared 2-core VM with `python3 -m reports trial` (10 runs,
# every other one beside a CPU-burning process, three trials): the run-to-run
# spread of the benchmarks' medians was 3.0-4.6% for ratio, 6.9-15.4% for cpu
# and 7.0-15.1% for wall. A busy machine slows the baseline with the
# benchmark, and cancels out of the ratio.
AUTO = "auto"


def metric_value(repetition: Mapping, metric: str) -> float | None:
    """One repetition's cost under `metric`; None where it was not recorded."""
    if metric == "wall":
        return finite_number(repetition, "real_time_ms")
    if metric == "cpu":
        cpu = finite_number(repetition, "trace_cpu_seconds")
        return cpu * 1e3 if cpu else None
    if metric == "ratio":
        ratio = finite_number(repetition, "baseline_ratio")
        return 1.0 / ratio if ratio else None
    if metric == "instructions":
        return finite_number(repetition, "trace_instructions_per_ray")
    raise KeyError(f"unknown metric '{metric}', expected one of {', '.join(METRICS)}")


def metric_samples(repetitions: Iterable[Mapping], metric: str) -> list[float] | None:
    """Every repetition's cost, or None if one lacks it."""
    values = [metric_value(r, metric) for r in repetitions]
    return None if not values or None in values else values


def resolve_metric(repetitions: list[Mapping], metric: str) -> str:
    """`metric` itself, or for `auto` the first of instructions, ratio, cpu,
    wall that every repetition has (a ratio that is 1 throughout is the
    baseline's own)."""
    if metric != AUTO:
        return metric
    if metric_samples(repetitions, "instructions"):
        return "instructions"
    ratios = metric_samples(repetitions, "ratio")
    if ratios and set(ratios) != {1.0}:
        return "ratio"
    return "cpu" if metric_samples(repetitions, "cpu") else "wall"


# --- the baseline and the commit ----------------------------------------------

# What speeds are divided by (`reports table`, the ratio plot): measured in
# the same run on the same rays.
BASELINE = "embree:quality=medium"


def is_baseline(spec: str) -> bool:
    """BASELINE as a sweep may write it: in full, or as the bare family name
    (`embree` defaults to quality=medium)."""
    return spec in (BASELINE, BASELINE.partition(":")[0])


def compiled_commit(context: Mapping) -> str:
    """The commit the results' raybench was compiled from, `-dirty` if its
    tracked files had changes then. Files written before raybench fixed it at
    build time have only `raybench_git_commit`, git's HEAD when they ran."""
    return str(context.get("raybench_commit") or context.get("raybench_git_commit") or "?")


def short_commit(context: Mapping, digits: int) -> str:
    """compiled_commit to `digits` hex digits, keeping its `-dirty`: a
    label must not pass uncommitted code off as the commit."""
    commit, dirty, _ = compiled_commit(context).partition("-dirty")
    return commit[:digits] + dirty


# --- what the results say about their structures and scenes -------------------

BLOCK = "raybench"  # the result file's top-level object beside context and benchmarks


@dataclass(frozen=True)
class Accelerator:
    """One spec of a run, as the `raybench` block describes it. None means
    not known (kernel: no raybench kernel; robust: no robust switch; or, for
    a file without the block, not recorded)."""

    spec: str  # as written in the benchmark names
    canonical: str
    family: str
    in_house: bool | None = None
    watertight: bool | None = None
    kernel: str | None = None
    robust: bool | None = None


@dataclass(frozen=True)
class Needs:
    """A scene's declared needs; None where the sweep did not set the key."""

    query: str | None = None
    max_error: float | None = None
    rays: float | None = None


@dataclass(frozen=True)
class Catalogue:
    """The `raybench` block of a result file: the registry's families in its
    order (the colours follow it), each spec's traits, each scene's needs."""

    families: tuple[str, ...] = ()
    accelerators: Mapping[str, Accelerator] = field(default_factory=dict)
    scenes: Mapping[str, Needs] = field(default_factory=dict)
    mesh_files: Mapping[str, str] = field(default_factory=dict)  # scene -> SHA-256 of its `mesh =` file

    def accelerator(self, spec: str, label: str = "", counters: Mapping = {}) -> Accelerator:
        """The spec's entry, or for a spec the block does not list what the
        benchmark itself shows (see `legacy_accelerator`)."""
        return self.accelerators.get(spec) or legacy_accelerator(spec, label, counters)

    def needs(self, scene: str) -> Needs:
        """A scene's needs; `scene@ratio` has those of its scene."""
        return self.scenes.get(scene.partition("@")[0], Needs())

    @staticmethod
    def merged(catalogues: Iterable[Catalogue]) -> Catalogue:
        """Several files' blocks as one: the first file's family order, then
        families only later files know; an earlier file's entry wins."""
        families, accelerators, scenes, mesh_files = [], {}, {}, {}
        for c in catalogues:
            families += [f for f in c.families if f not in families]
            accelerators = {**c.accelerators, **accelerators}
            scenes = {**c.scenes, **scenes}
            mesh_files = {**c.mesh_files, **mesh_files}
        return Catalogue(tuple(families), accelerators, scenes, mesh_files)


def _optional(value, kind, path, where):
    if value is not None and not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise ResultsError(f"{path}: {BLOCK}.{where} must be {kind.__name__} or null, got {value!r}")
    return value


def catalogue(data: Mapping, path: str) -> Catalogue:
    """The file's `raybench` block; for a file without one, what its context
    says (`legacy_catalogue`). ResultsError names a malformed entry."""
    block = data.get(BLOCK)
    if block is None:
        return legacy_catalogue(data.get("context", {}))
    if not isinstance(block, dict):
        raise ResultsError(f"{path}: '{BLOCK}' must be an object")
    families = block.get("families", [])
    if not isinstance(families, list) or not all(isinstance(f, str) for f in families):
        raise ResultsError(f"{path}: {BLOCK}.families must be a list of names")
    accelerators = {}
    for spec, a in _object(block, "accelerators", path).items():
        if not isinstance(a, dict) or not isinstance(a.get("family"), str):
            raise ResultsError(f"{path}: {BLOCK}.accelerators['{spec}'] has no 'family'")
        where = f"accelerators['{spec}']."
        accelerators[spec] = Accelerator(
            spec, str(a.get("canonical") or spec), a["family"],
            *(_optional(a.get(k), t, path, where + k) for k, t in
              (("in_house", bool), ("watertight", bool), ("kernel", str), ("robust", bool))))
    scenes, mesh_files = {}, {}
    for scene, s in _object(block, "scenes", path).items():
        needs = s.get("needs", {}) if isinstance(s, dict) else None
        if not isinstance(needs, dict):
            raise ResultsError(f"{path}: {BLOCK}.scenes['{scene}'].needs must be an object")
        scenes[scene] = _needs(needs, f"{path}: {BLOCK}.scenes['{scene}'].needs")
        if "mesh_sha256" in s:
            mesh_files[scene] = _optional(s["mesh_sha256"], str, path, f"scenes['{scene}'].mesh_sha256")
    return Catalogue(tuple(families), accelerators, scenes, mesh_files)


def _object(block, key, path):
    value = block.get(key, {})
    if not isinstance(value, dict):
        raise ResultsError(f"{path}: {BLOCK}.{key} must be an object")
    return value


def _needs(items: Mapping, where: str) -> Needs:
    query, max_error, rays = items.get("query"), items.get("max_error"), items.get("rays")
    try:
        if query is not None and query not in QUERIES:
            raise ValueError(f"query '{query}' is not one of {', '.join(QUERIES)}")
        return Needs(query, None if max_error is None else float(max_error), None if rays is None else float(rays))
    except (TypeError, ValueError) as e:
        raise ResultsError(f"{where}: {e}") from None


# --- files without the `raybench` block ----------------------------------------
# The migration, in this one place: a file written before raybench recorded
# the block gets what can be derived from the file itself, so every reader
# sees the same model whatever the file's age.

# The registry's order when raybench wrote no block (`raybench list` then).
LEGACY_FAMILIES = ("brute", "grid", "kdtree", "bvh", "embree", "cgal")


def legacy_accelerator(spec: str, label: str = "", counters: Mapping = {}) -> Accelerator:
    """Family: the spec's name before ':'. In-house: whether the benchmark
    has the counting traversal's counters, which only raybench's own
    structures write. The kernel, robustness and watertightness are not
    recorded (None)."""
    in_house = ("nodes_per_ray" in counters) if counters else None
    return Accelerator(spec, label or spec, spec.partition(":")[0], in_house)


def legacy_catalogue(context: Mapping) -> Catalogue:
    """The legacy families, and each scene's needs from the context's
    `needs:<scene>` strings (`query=any,max_error=0.0001,rays=1e+08`)."""
    scenes = {}
    for key, value in context.items():
        if key.startswith("needs:") and isinstance(value, str):
            items = dict(item.split("=", 1) for item in value.split(",") if "=" in item)
            scenes[key[len("needs:"):]] = _needs(items, f"context '{key}'")
    return Catalogue(LEGACY_FAMILIES, {}, scenes)


# --- results ------------------------------------------------------------------


class ResultsError(Exception):
    """A result file that cannot be used; the message names the file."""


@dataclass(frozen=True)
class Benchmark:
    """One benchmark of a result file, its repetitions gathered."""

    name: str
    label: str  # the canonical spec
    real_time_ms: tuple[float, ...]  # one per repetition
    counters: dict[str, float] = field(hash=False)  # medians over the repetitions
    source: str = ""
    repetition_counters: tuple[dict, ...] = field(default=(), hash=False)  # the counters of each repetition
    accelerator: Accelerator | None = field(default=None, hash=False, compare=False)  # None: derived
    run: str = ""  # the run's label when a report overlays several runs (load_all); "" for one run

    @cached_property
    def parsed(self) -> Name | None:
        return parse_name(self.name)

    @property
    def is_raybench(self) -> bool:
        return self.parsed is not None

    @property
    def scene(self) -> str:
        return self.parsed.scene

    @property
    def base_scene(self) -> str:
        return self.parsed.base_scene

    @property
    def tris(self) -> int:
        """The requested size (0 for a mesh file); `triangles` is the actual count."""
        return self.parsed.tris

    @property
    def rays(self) -> str:
        return self.parsed.rays

    @property
    def spec(self) -> str:
        """The spec as the sweep wrote it (short); `label` is the canonical one."""
        return self.parsed.spec

    @property
    def series(self) -> str:
        """What a plot draws as one line: the spec, and of which run when a
        report overlays several (`spec [run]`)."""
        return f"{self.spec} [{self.run}]" if self.run else self.spec

    @property
    def query(self) -> str:
        return self.parsed.query

    @property
    def threads(self) -> int:
        return self.parsed.threads

    @cached_property
    def traits(self) -> Accelerator:
        return self.accelerator or legacy_accelerator(self.spec, self.label, self.counters)

    @property
    def family(self) -> str:
        return self.traits.family

    @property
    def params(self) -> dict[str, str]:
        """Every parameter, defaults included, from the canonical label."""
        _, _, tail = self.label.partition(":")
        return dict(kv.split("=", 1) for kv in tail.split(",") if "=" in kv)

    @property
    def repetitions(self) -> list[dict]:
        """Each repetition's counters with its real time as `real_time_ms`:
        what the metrics read."""
        return [{**c, "real_time_ms": ms} for ms, c in zip(self.real_time_ms, self.repetition_counters)]

    @property
    def median_ms(self) -> float:
        return statistics.median(self.real_time_ms)

    def counter(self, key: str) -> float | None:
        """The median of a counter over the repetitions; None where it was
        not written or not finite."""
        if key not in COUNTERS:
            raise KeyError(f"'{key}' is not a counter of raybench results (reports/model.py, COUNTERS)")
        return finite_number(self.counters, key)

    @property
    def triangles(self) -> float:
        return self.counters.get("triangles", float(self.tris))

    @property
    def simplify(self) -> float:
        return self.counter("simplify") or 1.0

    @property
    def error_rate(self) -> float | None:
        return error_rate(self.counters)

    @property
    def seconds_per_ray(self) -> float | None:
        rays = self.counter("rays")
        return self.median_ms / 1e3 / rays if rays else None


@dataclass
class Results:
    path: str
    context: dict
    benchmarks: list[Benchmark]
    catalogue: Catalogue = field(default_factory=lambda: Catalogue(LEGACY_FAMILIES))
    # The benchmarks that failed (error_occurred): name -> error_message. They
    # have no measurement; compare and history check judge them as failures.
    failed: dict[str, str] = field(default_factory=dict)
    run: str = ""  # the label of the run it is (part) of, where a report overlays several (load_all)


def _fail(path, message):
    raise ResultsError(f"{path}: {message}")


def entry_name(entry: Mapping) -> str:
    """A result entry's benchmark: aggregates share it with the repetitions."""
    return entry.get("run_name", entry["name"])


def read_result_file(path: str | Path) -> dict:
    """A result file as JSON, checked to be Google Benchmark's shape (an
    object with a `context` object and a `benchmarks` list of named entries)."""
    path = str(path)
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)  # Google Benchmark writes NaN for undefined counters; json accepts it
    except OSError as e:
        _fail(path, f"cannot read: {e.strerror}")
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        _fail(path, f"not JSON: {e}")
    if not isinstance(data, dict) or not isinstance(data.get("context"), dict) or not isinstance(
        data.get("benchmarks"), list
    ):
        _fail(path, "not a Google Benchmark result file (needs a 'context' object and a 'benchmarks' list)")
    for i, e in enumerate(data["benchmarks"]):
        if not isinstance(e, dict) or not isinstance(e.get("name"), str):
            _fail(path, f"benchmarks[{i}] has no 'name'")
        if not isinstance(e.get("run_name", ""), str):
            _fail(path, f"benchmarks[{i}] ('{e['name']}'): run_name must be a string, got {e['run_name']!r}")
    return data


def _entry_ms(path, i, entry) -> float:
    unit = entry.get("time_unit", "ns")
    t = entry.get("real_time")
    if not isinstance(unit, str) or unit not in TIME_UNIT_MS:
        _fail(path, f"benchmarks[{i}] ('{entry.get('name')}'): unknown time_unit '{unit}'")
    if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t) or t < 0:
        _fail(path, f"benchmarks[{i}] ('{entry.get('name')}'): real_time must be a non-negative number, got {t!r}")
    return float(t) * TIME_UNIT_MS[unit]


def load_results(path: str | Path, warn=lambda m: print(m, file=sys.stderr)) -> Results:
    """Reads one result file. Per benchmark the repetitions (iteration entries)
    are kept; a file with only aggregates gives its median as one sample.
    Failed benchmarks (error_occurred) are skipped with a warning."""
    return results_from(read_result_file(path), str(path), warn)


def results_from(data: Mapping, path: str, warn=lambda m: print(m, file=sys.stderr)) -> Results:
    """The model of a result file read by read_result_file."""
    described = catalogue(data, path)
    iterations: dict[str, list[dict]] = {}
    medians: dict[str, dict] = {}
    times: dict[str, list[float]] = {}
    failed: dict[str, str] = {}
    for i, e in enumerate(data["benchmarks"]):
        run_name = entry_name(e)
        if e.get("error_occurred"):
            if run_name not in failed:
                failed[run_name] = str(e.get("error_message") or "no message")
                warn(f"{path}: '{run_name}' failed ({failed[run_name]}); skipped")
            continue
        kind = e.get("run_type", "iteration")
        if kind == "iteration":
            iterations.setdefault(run_name, []).append(e)
            times.setdefault(run_name, []).append(_entry_ms(path, i, e))
        elif kind == "aggregate" and e.get("aggregate_name") == "median":
            _entry_ms(path, i, e)
            medians[run_name] = e

    benchmarks = []
    for name in dict.fromkeys([*iterations, *medians]):
        entries = iterations.get(name) or [medians[name]]
        samples = times.get(name) or [_entry_ms(path, -1, medians[name])]
        per_rep = tuple({k: float(v) for k, v in e.items()
                         if k not in BOOKKEEPING and isinstance(v, (int, float)) and not isinstance(v, bool)}
                        for e in entries)
        counters = {k: float(statistics.median(r[k] for r in per_rep if k in r)) for k in per_rep[0]}
        label = str(entries[0].get("label", ""))
        parsed = parse_name(name)
        accelerator = described.accelerator(parsed.spec, label, counters) if parsed else None
        benchmarks.append(Benchmark(name, label, tuple(samples), counters, path, per_rep, accelerator))
    return Results(path, data["context"], benchmarks, described, failed)


def check_disjoint(files: Iterable[tuple[str, Iterable[str]]]) -> None:
    """Result files joined (merged) must not share a benchmark: each of a
    sweep's shards runs its own. files: (path, benchmark names) in order;
    ResultsError names the first benchmark seen twice."""
    seen: dict[str, str] = {}
    for path, names in files:
        names = set(names)
        again = sorted(n for n in names if n in seen)
        if again:
            _fail(path, f"benchmark '{again[0]}' is already in an earlier file ({seen[again[0]]})")
        seen.update(dict.fromkeys(names, path))


def group_runs(runs: list[Results]) -> list[list[Results]]:
    """The files as runs: each file joins the first run it shares no
    benchmark with (the shards of a sweep make one run), else starts the
    next; files in order."""
    groups: list[tuple[list[Results], set[str]]] = []
    for r in runs:
        names = {b.name for b in r.benchmarks}
        group = next((g for g in groups if not names & g[1]), None)
        if group is None:
            groups.append(group := ([], set()))
        group[0].append(r)
        group[1].update(names)
    return [files for files, _ in groups]


def run_labels(groups: list[list[Results]]) -> list[str]:
    """A short label per run: its first file's name without `.json`; where
    two runs' names are the same, the compiled commit, then the date, then
    the run's place, until they differ."""
    def label(files, how):
        first = files[0]
        name = Path(first.path).name.removesuffix(".json") + ("+" if len(files) > 1 else "")
        parts = [name, short_commit(first.context, 8), str(first.context.get("date", ""))[:16]]
        return " ".join(parts[:how + 1]) if how < 3 else f"{name} #{groups.index(files) + 1}"

    for how in range(4):
        labels = [label(files, how) for files in groups]
        if len(set(labels)) == len(labels):
            return labels
    return labels


def load_all(paths, warn=lambda m: print(m, file=sys.stderr)) -> tuple[list[Results], list[Benchmark]]:
    """Several files as one list of raybench benchmarks. Files that share
    no benchmark (a sweep's shards) are one run; a file that repeats a
    benchmark of every run so far is another run (group_runs), which a
    report overlays: then each benchmark carries its run's label (`run`)."""
    runs = [load_results(p, warn) for p in paths]
    groups = group_runs(runs)
    if len(groups) > 1:
        for files, label in zip(groups, run_labels(groups)):
            for r in files:
                r.run = label
    benchmarks = []
    for r in runs:
        for b in r.benchmarks:
            if not b.is_raybench:
                warn(f"{r.path}: '{b.name}' is not named scene/tris/rays/spec/query/threads; left out of the report")
                continue
            benchmarks.append(replace(b, run=r.run) if r.run else b)
    return runs, benchmarks


def write_atomically(path, text: str):
    """Writes a temporary file beside `path` and renames it over it, so no
    reader ever sees half a file and a failure leaves `path` as it was. A
    path that exists and is not a regular file (/dev/null, a FIFO) is
    written in place."""
    path = Path(path)
    if path.is_dir():
        raise ResultsError(f"{path}: is a folder, not a file")
    if path.exists() and not path.is_file():
        path.write_text(text, encoding="utf-8")
        return
    temp = path.with_name(f"{path.name}.tmp{os.getpid()}.{secrets.token_hex(4)}")
    try:
        with open(temp, "x", encoding="utf-8") as f:
            f.write(text)
        interrupt.check()
        os.replace(temp, path)
    except OSError as e:
        remove_quietly(temp)
        raise ResultsError(f"{path}: cannot write ({e.strerror})") from None
    except BaseException:
        remove_quietly(temp)
        raise


def remove_quietly(path):
    """Removes a temporary file that may not exist: in a read-only folder
    even unlinking a missing file fails (EROFS), and that must not hide the
    error that made the temporary file useless."""
    with contextlib.suppress(OSError):
        Path(path).unlink()
