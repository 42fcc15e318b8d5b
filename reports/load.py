"""Reading result files: Google Benchmark JSON as `raybench bench` writes it,
one entry per repetition named `scene/tris/rays/spec/query/threads`."""

from __future__ import annotations

import json
import math
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path

TIME_UNIT_MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}

# Entry keys that are Google Benchmark's own, not raybench's counters.
_BOOKKEEPING = {
    "name", "family_index", "per_family_instance_index", "run_name", "run_type", "repetitions",
    "repetition_index", "threads", "iterations", "real_time", "cpu_time", "time_unit", "label",
    "aggregate_name", "aggregate_unit", "error_occurred", "error_message",
}


def compiled_commit(context: dict) -> str:
    """The commit the results' raybench was compiled from, `-dirty` if its
    tracked files had changes then. Files written before raybench fixed it at
    build time have only `raybench_git_commit`, git's HEAD when they ran."""
    return str(context.get("raybench_commit") or context.get("raybench_git_commit") or "?")


class ResultsError(Exception):
    """A result file that cannot be used; the message names the file."""


@dataclass(frozen=True)
class Benchmark:
    """One benchmark of a result file, its repetitions gathered."""

    name: str
    label: str
    real_time_ms: tuple[float, ...]  # one per repetition
    counters: dict[str, float] = field(hash=False)  # medians over the repetitions
    source: str = ""
    repetition_counters: tuple[dict, ...] = field(default=(), hash=False)  # the counters of each repetition

    @property
    def parts(self) -> list[str]:
        return self.name.split("/")

    @property
    def is_raybench(self) -> bool:
        p = self.parts
        return len(p) == 6 and p[1].isdigit() and p[5].isdigit() and ":" not in p[0]

    @property
    def scene(self) -> str:
        return self.parts[0]

    @property
    def tris(self) -> int:
        """The requested size (0 for a mesh file); `triangles` is the actual count."""
        return int(self.parts[1])

    @property
    def rays(self) -> str:
        return self.parts[2]

    @property
    def spec(self) -> str:
        """The spec as the sweep wrote it (short); `label` is the canonical one."""
        return self.parts[3]

    @property
    def family(self) -> str:
        return self.spec.split(":")[0]

    @property
    def query(self) -> str:
        return self.parts[4]

    @property
    def threads(self) -> int:
        return int(self.parts[5])

    @property
    def params(self) -> dict[str, str]:
        """Every parameter, defaults included, from the canonical label."""
        _, _, tail = self.label.partition(":")
        return dict(kv.split("=", 1) for kv in tail.split(",") if "=" in kv)

    @property
    def median_ms(self) -> float:
        return statistics.median(self.real_time_ms)

    def counter(self, key: str) -> float | None:
        v = self.counters.get(key)
        return None if v is None or math.isnan(v) else v

    @property
    def triangles(self) -> float:
        return self.counters.get("triangles", float(self.tris))

    @property
    def error_rate(self) -> float | None:
        """(misses + false hits + wrong primitive) / rays, against the reference."""
        keys = ("misses", "false_hits", "wrong_prim")
        rays = self.counter("rays")
        if not rays or any(self.counter(k) is None for k in keys):
            return None
        return sum(self.counter(k) for k in keys) / rays

    @property
    def seconds_per_ray(self) -> float | None:
        rays = self.counter("rays")
        return self.median_ms / 1e3 / rays if rays else None


@dataclass
class Results:
    path: str
    context: dict
    benchmarks: list[Benchmark]


def _fail(path, message):
    raise ResultsError(f"{path}: {message}")


def _entry_ms(path, i, entry) -> float:
    unit = entry.get("time_unit", "ns")
    t = entry.get("real_time")
    if unit not in TIME_UNIT_MS:
        _fail(path, f"benchmarks[{i}] ('{entry.get('name')}'): unknown time_unit '{unit}'")
    if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t) or t < 0:
        _fail(path, f"benchmarks[{i}] ('{entry.get('name')}'): real_time must be a non-negative number, got {t!r}")
    return float(t) * TIME_UNIT_MS[unit]


def load_results(path: str | Path, warn=lambda m: print(m, file=sys.stderr)) -> Results:
    """Reads one result file. Per benchmark the repetitions (iteration entries)
    are kept; a file with only aggregates gives its median as one sample.
    Failed benchmarks (error_occurred) are skipped with a warning."""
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

    iterations: dict[str, list[dict]] = {}
    medians: dict[str, dict] = {}
    times: dict[str, list[float]] = {}
    for i, e in enumerate(data["benchmarks"]):
        if not isinstance(e, dict) or not isinstance(e.get("name"), str):
            _fail(path, f"benchmarks[{i}] has no 'name'")
        run_name = e.get("run_name", e["name"])
        if e.get("error_occurred"):
            if e.get("repetition_index", 0) == 0:
                warn(f"{path}: '{run_name}' failed ({e.get('error_message', 'no message')}); skipped")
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
                         if k not in _BOOKKEEPING and isinstance(v, (int, float)) and not isinstance(v, bool)}
                        for e in entries)
        counters = {k: float(statistics.median(r[k] for r in per_rep if k in r)) for k in per_rep[0]}
        benchmarks.append(Benchmark(name, str(entries[0].get("label", "")), tuple(samples), counters, path, per_rep))
    return Results(path, data["context"], benchmarks)


def load_all(paths, warn=lambda m: print(m, file=sys.stderr)) -> tuple[list[Results], list[Benchmark]]:
    """Several files (e.g. shards) as one list; a benchmark in a later file
    replaces one of the same name in an earlier file, with a warning."""
    runs = [load_results(p, warn) for p in paths]
    merged: dict[str, Benchmark] = {}
    for r in runs:
        for b in r.benchmarks:
            if not b.is_raybench:
                warn(f"{r.path}: '{b.name}' is not named scene/tris/rays/spec/query/threads; left out of the report")
                continue
            if b.name in merged:
                warn(f"{r.path}: '{b.name}' is also in {merged[b.name].source}; using {r.path}")
            merged[b.name] = b
    return runs, list(merged.values())
