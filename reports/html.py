"""The HTML report: DIR/index.html with the run's context, every plot (PNG
beside it, its series in a JSON file of the same name) and a sortable table
of every benchmark; DIR/history.html when a history database is given. It
opens from disk: no server, no external resources."""

from __future__ import annotations

import csv
import io
import multiprocessing
import os
import shutil
import statistics
import sys
import tempfile
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

from . import interrupt, plots
from .compare import Thresholds, load_note
from .history import NothingCompared, check_run, history_page
from .model import COUNTERS, Catalogue, ResultsError, load_all, write_atomically
from .page import COUNT, NUMBER, TEXT, e, page, save_figure, sortable_table
from .plots.panels import quartiles
from .stability import write_stability_page
from .style import Palette

CONTEXT_KEYS = [
    ("date", "date"), ("host_name", "host"), ("cpu_model", "CPU"), ("num_cpus", "CPUs"),
    ("mhz_per_cpu", "MHz per CPU"), ("caches", "caches"), ("memory_total", "memory"), ("os", "OS"),
    ("machine_fingerprint", "machine fingerprint"), ("load_avg", "load average"),
    ("raybench_commit", "raybench commit (compiled)"), ("raybench_head_at_run", "git HEAD at run time"),
    ("raybench_git_commit", "git HEAD at run time"), ("raybench_compiler", "compiler"),
    ("raybench_cxx_flags", "C++ flags"), ("raybench_build_type", "build type"), ("raybench_isa", "raybench ISA"),
    ("embree_version", "Embree"), ("embree_isa", "Embree ISA (native)"), ("cgal_version", "CGAL"), ("openmesh_version", "OpenMesh"),
    ("sweep_file", "sweep file"), ("sweep_sha256", "sweep SHA-256"), ("shard", "shard"),
    ("raybench_reference", "accuracy reference"), ("raybench_baseline", "baseline (baseline_ratio)"),
]


def _context_value(key, value):
    if key == "caches" and isinstance(value, list):
        return ", ".join(f"L{c.get('level')} {c.get('type', '').lower()} {c.get('size', 0) // 1024} KiB"
                         + (f" (shared by {c['num_sharing']})" if c.get("num_sharing", 1) > 1 else "") for c in value)
    if key == "memory_total" and str(value).endswith(" kB") and str(value)[:-3].isdigit():
        return f"{int(str(value)[:-3]) / 2**20:.1f} GiB"
    if isinstance(value, list):
        return ", ".join(f"{v:.2f}" if isinstance(v, float) else str(v) for v in value)
    return str(value)


def context_table(results):
    """A column per result file, and the run it is of where a report overlays several."""
    rows = []
    for key, title in CONTEXT_KEYS:
        values = [r.context.get(key) for r in results]
        if any(v is not None for v in values):
            rows.append(f"<tr><th>{e(title)}</th>" + "".join(
                f"<td>{e(_context_value(key, v)) if v is not None else ''}</td>" for v in values) + "</tr>")
    head = "<tr><th>result file</th>" + "".join(f"<td>{e(os.path.basename(r.path))}</td>" for r in results) + "</tr>"
    if any(r.run for r in results):
        head += "<tr><th>run (in the plots and table)</th>" + "".join(f"<td>{e(r.run)}</td>" for r in results) + "</tr>"
    return f"<table class=\"context\">{head}{''.join(rows)}</table>"


# A benchmark whose repetitions vary by more than half the slowdown that
# `compare` and `history check` count as a regression cannot show such a
# change apart from its own noise: the table flags it.
NOISY_CV = Thresholds().speed / 2


def time_cv(b):
    """The coefficient of variation of the wall time per pass over the
    repetitions (standard deviation / mean, as Google Benchmark's _cv
    aggregate), in %; None for a single repetition."""
    ms = b.real_time_ms
    return statistics.stdev(ms) / statistics.mean(ms) * 100 if len(ms) >= 2 and statistics.mean(ms) else None


def _noisy(cv_percent):
    return "noisy" if cv_percent > NOISY_CV * 100 else ""


BENCHMARK_COLUMNS = [
    ("scene", TEXT), ("triangles", COUNT), ("rays", COUNT), ("ray kind", TEXT), ("spec", TEXT), ("query", TEXT),
    ("threads", COUNT),
    ("median time of a pass over all rays (ms)", NUMBER), ("repetitions", COUNT), ("CV (%)", "{:.1f}", _noisy),
    ("Mrays/s", NUMBER),
    ("build (s)", NUMBER), ("memory (MiB)", NUMBER), ("bytes/triangle", NUMBER), ("nodes/ray", NUMBER),
    ("triangles/ray", NUMBER), ("SAH cost", NUMBER), ("error rate", NUMBER), ("max rel. t error", NUMBER),
    ("p99 rel. t error", NUMBER),
]


TABLE_CAPTION = (
    "Click a column to sort. CV: the coefficient of variation (standard deviation / mean) of the wall time per "
    f"pass over the repetitions. Above {NOISY_CV:.0%} an entry is flagged noisy: that is half the "
    f"{Thresholds().speed:.0%} slowdown compare and history check count as a regression, and repetitions that "
    "vary so much cannot show such a change apart from their own noise.")


def benchmark_row(b):
    mem, rate = b.counter("memory_bytes"), b.counter("rays_per_second")
    return [b.scene, b.triangles, b.counter("rays"), b.rays, b.spec, b.query, b.threads, b.median_ms,
            len(b.real_time_ms), time_cv(b),
            None if rate is None else rate / 1e6, b.counter("build_seconds"), None if mem is None else mem / 2**20,
            b.counter("bytes_per_triangle"), b.counter("nodes_per_ray"), b.counter("tris_per_ray"),
            b.counter("sah_cost"), b.error_rate, b.counter("max_rel_t_error"), b.counter("p99_rel_t_error")]


# What the plot workers draw from: set before they are forked, so each
# inherits the parsed results instead of receiving them pickled.
_DRAWING = None


def _draw(index):
    """Draws and saves plots.ALL[index] (in a worker); its section's content."""
    benchmarks, palette, folder = _DRAWING
    p = plots.ALL[index]
    fig = p.make(benchmarks, palette)
    if fig is None:
        return f"<p class=\"note\">Not in these results. Provided by {e(p.provided_by)}.</p>"
    save_figure(fig, folder, p.id)
    return (f"<p class=\"caption\">{e(p.caption_for(benchmarks))}</p>"
            f"<img src=\"{p.id}.png\" alt=\"{e(p.title)}\"> <a href=\"{p.id}.json\">data</a>")


def plot_sections(benchmarks, palette, folder, progress=lambda m: print(m, file=sys.stderr)):
    """Every plot's section, drawn in parallel on every core (matplotlib's
    drawing is single-threaded, and a nightly's figures take a minute on one
    core), with progress on stderr."""
    global _DRAWING
    _DRAWING = (benchmarks, palette, folder)
    start, content = time.monotonic(), {}
    try:
        workers = min(len(plots.ALL), os.cpu_count() or 1)
        # A signal raised inside the pool's own code could leave it holding a
        # lock its shutdown waits for (a hang seen in CI): it is checked here
        # between waits, and the plots not yet begun are cancelled.
        with interrupt.deferred(), ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
            # Last first: the page's last plots (total time over N rays, the
            # speed-accuracy front) are its costliest to draw, so the pool
            # finishes them while the cheap ones fill the other cores.
            futures = {pool.submit(_draw, i): i for i in reversed(range(len(plots.ALL)))}
            pending = set(futures)
            try:
                while pending:
                    finished, pending = wait(pending, timeout=0.1, return_when=FIRST_COMPLETED)
                    for future in finished:
                        content[futures[future]] = future.result()
                        progress(f"[reports] {len(content)}/{len(plots.ALL)} plots "
                                 f"({plots.ALL[futures[future]].id}), {time.monotonic() - start:.1f} s")
                    interrupt.check()
            except BaseException:
                pool.shutdown(cancel_futures=True)
                raise
    finally:
        _DRAWING = None
    return [(p.id, p.title, content[i]) for i, p in enumerate(plots.ALL)]


def family_key(palette, families):
    """The colour of each family measured, in the registry's order."""
    return "".join(f"<span class=\"swatch\" style=\"background:{palette.color(f)}\"></span>{e(f)}"
                   for f in palette.families if f in families)


def verdict_section(results, history_db, remeasured=None) -> str:
    """What a person must see first: the benchmarks that failed, the newest
    run judged against its history (as `history check` judges it; with
    `remeasured`, the nightly's re-run of its suspects, as the nightly judges
    them), and a busy machine."""
    newest = max(results, key=lambda r: str(r.context.get("date", "")))
    body = [f"<p class=\"warning\">{len(r.failed)} benchmark(s) of {e(Path(r.path).name)} failed and are not shown: "
            + "; ".join(f"{e(name)} ({e(message)})" for name, message in r.failed.items()) + "</p>"
            for r in results if r.failed]
    if (note := load_note(newest.benchmarks)):
        body.append(f"<p class=\"warning\">{e(note)} Its timings are less certain than usual.</p>")
    if history_db is not None:
        try:
            c = check_run(newest.path, history_db, remeasured=remeasured)
        except NothingCompared as ex:
            c, body = None, body + [f"<p class=\"warning\">{e(str(ex))}</p>"]
        if c is not None and not c.earlier:
            body.append("<p>No earlier run on this machine in the history: nothing to judge against yet.</p>")
        elif c is not None:
            regressions = [x for x in c.flagged + c.changes if x.verdict == "regression"]
            improvements = [x for x in c.flagged + c.changes if x.verdict == "improvement"]
            body.append(f"<p><strong>{len(regressions)} regression(s), {len(improvements)} improvement(s)</strong> "
                        f"in {e(Path(newest.path).name)} against {len(c.earlier)} earlier run(s) on this machine "
                        "(<a href=\"history.html\">history</a>).</p>")
            rows = ([[v.verdict, v.name, v.metric, v.base, v.new, v.change * 100] for v in c.flagged]
                    + [[x.verdict, x.name, x.counter, x.base, x.new, (x.new / x.base - 1) * 100 if x.base else None]
                       for x in c.changes])
            if rows:
                body.append(sortable_table([("verdict", TEXT), ("benchmark", TEXT), ("metric or counter", TEXT),
                                            ("earlier median", NUMBER), ("this run", NUMBER), ("change (%)", NUMBER)],
                                           rows, "verdicts"))
            if c.short:
                body.append(f"<p class=\"note\">{c.short} benchmark(s) are in fewer than "
                            f"{Thresholds().history_runs} earlier runs: their speed is not judged yet.</p>")
    return "<h2 id=\"verdict\">Regressions</h2>" + "".join(body) if body else ""


@dataclass(frozen=True)
class Selection:
    """The benchmarks a report shows (`build --scene/--spec/--query`); an
    empty tuple keeps every one."""

    scenes: tuple[str, ...] = ()  # a scene also keeps its simplified meshes (scene@ratio)
    specs: tuple[str, ...] = ()  # as the sweep wrote it, canonical, or a family
    queries: tuple[str, ...] = ()

    def keeps(self, b) -> bool:
        return ((not self.scenes or b.scene in self.scenes or b.base_scene in self.scenes)
                and (not self.specs or bool({b.spec, b.label, b.family} & set(self.specs)))
                and (not self.queries or b.query in self.queries))

    def __str__(self):
        parts = [f"--{flag} {' '.join(values)}" for flag, values in
                 (("scene", self.scenes), ("spec", self.specs), ("query", self.queries)) if values]
        return ", ".join(parts)


OVERLAY = ("Each run's line of a spec has the spec's colour, line style and marker; the markers' fill tells the "
           "runs apart (in this order: filled, hollow, half-filled), lines without markers are thinner for later "
           "runs, and the speed-accuracy front has a panel per run. Ratios are to the same run's baseline.")


def index_page(results, benchmarks, sections, palette, has_history, has_stability=False, verdict="",
               selection=Selection()):
    runs = list(dict.fromkeys(r.run for r in results if r.run))  # overlaid runs (load_all); none for one run
    nav = "".join(f"<a href=\"#{sid}\">{e(title)}</a>" for sid, title, _ in sections)
    nav += "<a href=\"#benchmarks\">All benchmarks</a>"
    if has_history:
        nav += ("<a href=\"history.html\">History</a>"
                "<a href=\"history.html#regressions-0\">Regressions over the history</a>")
    if has_stability:
        nav += "<a href=\"stability.html\">Numerical stability</a>"
    body = [
        "<h1>raybench report</h1>",
        f"<p>{len(benchmarks)} benchmarks from {len(results)} result file{'s' if len(results) != 1 else ''}"
        f"{f', those {e(str(selection))} keeps' if str(selection) else ''}. "
        f"Colours: {family_key(palette, {b.family for b in benchmarks})}</p>",
        *([f"<p>{len(runs)} runs overlaid: {e(', '.join(runs))}. {e(OVERLAY)}</p>"] if len(runs) > 1 else []),
        f"<nav>{nav}</nav>",
        verdict,
        "<h2 id=\"context\">Run context</h2>", context_table(results),
    ]
    for sid, title, content in sections:
        body += [f"<h2 id=\"{sid}\">{e(title)}</h2>", content]
    body += ["<h2 id=\"benchmarks\">All benchmarks</h2>", f"<p class=\"caption\">{e(TABLE_CAPTION)}</p>",
             sortable_table([("run", TEXT)] * bool(runs) + BENCHMARK_COLUMNS,
                            [[b.run] * bool(runs) + benchmark_row(b) for b in benchmarks], "all-benchmarks")]
    return page("raybench report", "\n".join(body))


def replace_dir(built: Path, out: Path):
    """Puts a finished folder at out; an existing out is removed only after."""
    interrupt.check()
    old = None
    if out.exists():
        old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        os.rename(out, old / out.name)
    os.rename(built, out)
    if old:
        shutil.rmtree(old)


# The tidy CSV of `build --csv`: one row per benchmark, its identity, its
# wall time's median, quartiles and CV over the repetitions, the error rate
# and the median of every counter not already among those (blank where not
# written).
IDENTITY = ("file", "run", "benchmark", "scene", "triangles", "ray_kind", "spec", "canonical_spec", "family", "query",
            "threads", "repetitions")
CSV_COUNTERS = tuple(c for c in COUNTERS if c not in IDENTITY)
CSV_COLUMNS = (*IDENTITY, "median_ms", "q1_ms", "q3_ms", "cv_percent", "error_rate", *CSV_COUNTERS)


def write_csv(benchmarks, folder: Path):
    """folder/benchmarks.csv (CSV_COLUMNS), written atomically."""
    rows = io.StringIO()
    out = csv.writer(rows, lineterminator="\n")
    out.writerow(CSV_COLUMNS)
    for b in benchmarks:
        q1, q3 = quartiles(b.real_time_ms) or (b.median_ms, b.median_ms)
        out.writerow([os.path.basename(b.source), b.run, b.name, b.scene, int(b.triangles), b.rays, b.spec, b.label,
                      b.family, b.query, b.threads, len(b.real_time_ms), repr(b.median_ms), repr(q1), repr(q3),
                      *("" if v is None else repr(v) for v in (time_cv(b), b.error_rate,
                                                               *map(b.counter, CSV_COUNTERS)))])
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise ResultsError(f"{folder}: cannot make the CSV folder ({e.strerror})") from None
    write_atomically(folder / "benchmarks.csv", rows.getvalue())


def build_report(result_paths, out, history_db=None, stability=None, selection=Selection(), csv_dir=None,
                 remeasured=None):
    """The report of the benchmarks `selection` keeps (ResultsError when it
    keeps none); with csv_dir, their CSV there too."""
    out = Path(out).resolve()
    if history_db is not None and not Path(history_db).is_file():  # reading one never creates it
        raise ResultsError(f"{history_db}: no such history database (python3 -m reports history add makes one)")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    except OSError as e:
        raise ResultsError(f"{out}: cannot write the report there ({e.strerror})") from None
    try:
        results, benchmarks = load_all(result_paths)
        benchmarks = [b for b in benchmarks if selection.keeps(b)]
        if not benchmarks:
            raise ResultsError(f"no benchmark of {', '.join(map(str, result_paths))} matches {selection}")
        if csv_dir is not None:
            write_csv(benchmarks, Path(csv_dir))
        described = Catalogue.merged(r.catalogue for r in results)
        palette = Palette.of(benchmarks, described.families)
        # Before the plots, which take the longest: a bad file fails fast.
        if stability is not None:
            write_stability_page(stability, tmp)
        verdicts = verdict_section(results, history_db, remeasured)
        sections = plot_sections(benchmarks, palette, tmp)
        if history_db is not None:
            (tmp / "history.html").write_text(history_page(history_db, tmp, described), encoding="utf-8")
        (tmp / "index.html").write_text(index_page(results, benchmarks, sections, palette, history_db is not None,
                                                   stability is not None, verdicts, selection),
                                        encoding="utf-8")
        os.chmod(tmp, 0o755)  # mkdtemp makes it private
        replace_dir(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out
