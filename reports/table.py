"""The speed table: every structure of a result file against one baseline
measured in the same run on the same rays (Embree by default), as a Markdown
table with the context that makes its numbers readable (CPU, load, build)."""

from __future__ import annotations

from collections import defaultdict

from .model import BASELINE, ResultsError, load_results, short_commit


def _fmt(v, digits=3):
    return "–" if v is None else f"{v:.{digits}g}"


def _ratio(v, base):
    return "–" if v is None or not base else f"{v / base:.2f}×"


def _rate(b):
    r = b.counter("rays_per_second") if b else None
    return r / 1e6 if r else None


def _names(entry, wanted: str) -> bool:
    """Whether a benchmark's structure fits `wanted`: its family with a
    subset of the canonical parameters (`embree` fits `embree:quality=medium,...`)."""
    family, _, tail = wanted.partition(":")
    given = dict(kv.split("=", 1) for kv in tail.split(",") if "=" in kv)
    return entry.family == family and given.items() <= entry.params.items()


def _baseline_of(path, group, specs, baseline):
    """The spec of `specs` (spec -> query -> Benchmark) that `baseline`
    names: the one spelled so, else the only one it fits; None if none
    fits; refuses a name that fits several."""
    if baseline in specs:  # `embree:quality=medium` also fits `embree:quality=medium,robust=1`
        return baseline
    named = [spec for spec, queries in specs.items() if _names(next(iter(queries.values())), baseline)]
    if len(named) > 1:
        raise ResultsError(f"{path}: --baseline '{baseline}' names {len(named)} structures of {group}: "
                           f"{', '.join(named)}; give one of them")
    return named[0] if named else None


def speed_table(paths, baseline=BASELINE, warn=None) -> str:
    """One table per (scene, size, ray kind, threads): a row per spec with
    closest and any Mrays/s and their ratios to `baseline`, build seconds and
    build speed as a ratio (baseline build time / this build time), bytes per
    triangle, nodes and triangles per ray and the SAH cost. A group without
    the baseline has no ratios and says so; raises ResultsError when no group
    of a file has it."""
    kwargs = {} if warn is None else {"warn": warn}
    out = []
    for path in paths:
        results = load_results(path, **kwargs)
        groups = defaultdict(dict)  # (scene, tris, rays, threads) -> spec -> query -> Benchmark
        for b in results.benchmarks:
            if b.is_raybench:
                groups[(b.scene, b.tris, b.rays, b.threads)].setdefault(b.spec, {})[b.query] = b
        if not groups:
            raise ResultsError(f"{path}: no raybench benchmarks")
        c = results.context
        out.append(f"CPU: {c.get('cpu_model', '?')}, {c.get('num_cpus', '?')} cores, load average "
                   f"{', '.join(f'{x:.2f}' for x in c.get('load_avg', []))}; {c.get('raybench_build_type', '?')} "
                   f"build, {c.get('raybench_compiler', '?')} {c.get('raybench_cxx_flags', '')}; "
                   f"Embree {c.get('embree_version', '?')}; commit {short_commit(c, 12)}; "
                   f"sweep {c.get('sweep_file', '?')}")
        found = {key: _baseline_of(path, f"scene '{key[0]}' ({key[1]} triangles, {key[2]} rays, {key[3]} threads)",
                                   specs, baseline) for key, specs in groups.items()}
        if not any(found.values()):
            raise ResultsError(f"{path}: no scene has '{baseline}' to compare with")
        for (scene, tris, rays, threads), specs in groups.items():
            base_spec = found[(scene, tris, rays, threads)]
            base = specs.get(base_spec, {})
            base_build = next((q.counter("build_seconds") for q in base.values()), None)
            any_entry = next(iter(next(iter(specs.values())).values()))
            ratios = f"ratios to `{base_spec}`" if base_spec else f"no `{baseline}` measured here, so no ratios"
            out.append("")
            out.append(f"**{scene}**: {int(any_entry.triangles):,} triangles, {int(any_entry.counter('rays') or 0):,} "
                       f"{rays} rays, {threads} thread(s); medians of the repetitions, {ratios}")
            out.append("")
            out.append("| spec | closest Mrays/s | vs base | any Mrays/s | vs base | build s | build speed vs base "
                       "| bytes/tri | nodes/ray | tris/ray | SAH cost |")
            out.append("|---|---|---|---|---|---|---|---|---|---|---|")
            for spec, queries in specs.items():
                closest, any_hit = queries.get("closest"), queries.get("any")
                first = closest or any_hit
                build = first.counter("build_seconds")
                counts = closest or any_hit  # per-ray counts of the closest query when there is one
                out.append(
                    f"| `{spec}` | {_fmt(_rate(closest))} | {_ratio(_rate(closest), _rate(base.get('closest')))} "
                    f"| {_fmt(_rate(any_hit))} | {_ratio(_rate(any_hit), _rate(base.get('any')))} "
                    f"| {_fmt(build)} | {_ratio(base_build, build)} | {_fmt(first.counter('bytes_per_triangle'))} "
                    f"| {_fmt(counts.counter('nodes_per_ray'))} | {_fmt(counts.counter('tris_per_ray'))} "
                    f"| {_fmt(first.counter('sah_cost'))} |")
    return "\n".join(out)
