"""The nightly history: runs and their measurements in SQLite, keyed by
machine fingerprint, so that a run is compared only with earlier runs on the
same machine."""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import secrets
import sqlite3
import statistics
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from . import interrupt
from .compare import (Thresholds, counter_changes, counter_table, failure_list, failures, has_regression,
                      judge_benchmark, load_note, markdown_table, power_note, summary)
from .model import (AUTO, DETERMINISTIC, WRONG_ANSWERS, Catalogue, Results, compiled_commit, finite_number, load_results, parse_name,
                    remove_quietly, write_atomically)
from .page import COUNT, NUMBER, TEXT, e, page, save_figure, sortable_table
from .plots.panels import figure_legend, group_by, panels
from .style import Palette

SCHEMA = """
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY,
    date TEXT NOT NULL,                 -- the result file's context.date (ISO 8601)
    machine_fingerprint TEXT NOT NULL,
    cpu_model TEXT, num_cpus INTEGER, memory TEXT, os TEXT,
    git_commit TEXT, sweep_sha256 TEXT,
    file_name TEXT NOT NULL,
    file_sha256 TEXT NOT NULL UNIQUE    -- the same file is added once
);
CREATE TABLE IF NOT EXISTS measurements (
    run_id INTEGER NOT NULL REFERENCES runs(id),
    benchmark TEXT NOT NULL,
    repetition INTEGER NOT NULL,
    real_time_ms REAL NOT NULL,
    rays_per_second REAL,
    build_seconds REAL, memory_bytes REAL, error_rate REAL,
    PRIMARY KEY (run_id, benchmark, repetition)
);
CREATE TABLE IF NOT EXISTS run_meshes (  -- the file of each `mesh =` scene of a run
    run_id INTEGER NOT NULL REFERENCES runs(id),
    scene TEXT NOT NULL,
    mesh_sha256 TEXT NOT NULL,
    PRIMARY KEY (run_id, scene)
);
CREATE INDEX IF NOT EXISTS runs_by_machine ON runs (machine_fingerprint, date);
"""

# Counters of each repetition stored beside the columns above, as columns of
# the same name; added to a database made before they existed (their old
# rows hold NULL: those runs are judged on what they have).
STORED_COUNTERS = ("trace_cpu_seconds", "baseline_ratio", "load_average", "steal_fraction", *WRONG_ANSWERS,
                   "trace_instructions_per_ray", "build_instructions_per_triangle")
COLUMNS = ("run_id", "benchmark", "repetition", "real_time_ms", "rays_per_second", "build_seconds", "memory_bytes",
           "error_rate", *STORED_COUNTERS)


class HistoryError(Exception):
    pass


# How long a command waits for another process's write (an add) to finish
# before it gives up: an add takes well under a second.
LOCK_TIMEOUT_S = 30


@contextmanager
def database_errors(db):
    """SQLite's errors (a database locked past LOCK_TIMEOUT_S, a full disk, a
    corrupt file) as a HistoryError naming the database: one line, exit 2."""
    try:
        yield
    except sqlite3.Error as e:
        raise HistoryError(f"{db}: not a usable history database: {e}") from None


def connect(db) -> sqlite3.Connection:
    """The database, its schema made or brought up to date; call it inside
    database_errors."""
    conn = sqlite3.connect(db, timeout=LOCK_TIMEOUT_S, isolation_level=None)  # transactions are explicit
    conn.executescript(SCHEMA)
    have = {row[1] for row in conn.execute("PRAGMA table_info(measurements)")}
    for column in STORED_COUNTERS:
        if column not in have:
            conn.execute(f"ALTER TABLE measurements ADD COLUMN {column} REAL")
    return conn


def _sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def add(results_path, db) -> int:
    """Adds one result file in one transaction: an interrupted or failed add
    leaves the database as it was, and one that would create the database
    leaves no file. Returns the new run's id."""
    results = load_results(results_path)
    c = results.context
    if not c.get("machine_fingerprint") or not c.get("date"):
        raise HistoryError(f"{results_path}: context has no machine_fingerprint or date; not a raybench result file")
    digest = _sha256(results_path)
    if not Path(db).exists():
        run_id = _add_to_new(db, results_path, results, digest)
        if run_id is not None:
            return run_id
    return _add_to(db, db, results_path, results, digest)


def _add_to_new(db, results_path, results: Results, digest) -> int | None:
    """add() to a database that does not exist yet: made in a temporary file
    beside it and linked into place with the run in it, so that a failed add
    leaves nothing behind. None when another add created `db` meanwhile (a
    link never replaces a file): add to that one."""
    db = Path(db)
    temp = db.with_name(f"{db.name}.tmp{os.getpid()}.{secrets.token_hex(4)}")
    try:
        run_id = _add_to(temp, db, results_path, results, digest)
        try:
            os.link(temp, db)
        except FileExistsError:
            return None
        except OSError as e:
            raise HistoryError(f"{db}: cannot create ({e.strerror})") from None
        return run_id
    finally:
        for created in (temp, temp.with_name(f"{temp.name}-journal")):
            remove_quietly(created)


def _add_to(path, db, results_path, results: Results, digest) -> int:
    """add() to the database file at `path` (named `db` in errors)."""
    with database_errors(db):
        conn = connect(path)
        try:
            conn.execute("BEGIN IMMEDIATE")
            try:
                run_id = _insert(conn, db, results_path, results, digest)
                interrupt.check()
                conn.execute("COMMIT")
            except BaseException:
                if conn.in_transaction:  # SQLite rolls back itself on some errors (a full disk)
                    conn.execute("ROLLBACK")
                raise
            return run_id
        finally:
            conn.close()


def _insert(conn, db, results_path, results: Results, digest) -> int:
    """The run's rows, inside the write transaction: the check for the same
    file comes after the write lock, so that of two processes adding it at
    once the second finds it added."""
    known = conn.execute("SELECT id FROM runs WHERE file_sha256 = ?", (digest,)).fetchone()
    if known:
        raise HistoryError(f"{results_path}: already in {db} as run {known[0]}")
    c = results.context
    run_id = conn.execute(
        "INSERT INTO runs (date, machine_fingerprint, cpu_model, num_cpus, memory, os, git_commit, "
        "sweep_sha256, file_name, file_sha256) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
        (c["date"], c["machine_fingerprint"], c.get("cpu_model"), c.get("num_cpus"), c.get("memory_total"),
         c.get("os"), compiled_commit(c), c.get("sweep_sha256"), Path(results_path).name, digest),
    ).lastrowid
    conn.executemany("INSERT INTO run_meshes (run_id, scene, mesh_sha256) VALUES (?, ?, ?)",
                     [(run_id, scene, h) for scene, h in results.catalogue.mesh_files.items()])
    insert = f"INSERT INTO measurements ({', '.join(COLUMNS)}) VALUES ({', '.join('?' * len(COLUMNS))})"
    for b in results.benchmarks:
        for i, rep in enumerate(b.repetitions):
            conn.execute(insert, (run_id, b.name, i, rep["real_time_ms"], rep.get("rays_per_second"),
                                  rep.get("build_seconds"), rep.get("memory_bytes"), b.error_rate,
                                  *(finite_number(rep, k) for k in STORED_COUNTERS)))
    return run_id


def _runs(conn, machine):
    """Runs on one machine, oldest first: [(id, date, commit, file name)]."""
    return conn.execute("SELECT id, date, git_commit, file_name FROM runs WHERE machine_fingerprint = ? "
                        "ORDER BY date, id", (machine,)).fetchall()


def _repetitions(conn, run_id) -> dict[str, list[dict]]:
    """{benchmark: its repetitions as {column: value}}, the keys the metrics
    read (model.metric_value)."""
    out: dict[str, list[dict]] = {}
    cursor = conn.execute(f"SELECT {', '.join(COLUMNS)} FROM measurements WHERE run_id = ? "
                          "ORDER BY benchmark, repetition", (run_id,))
    for row in cursor:
        rep = dict(zip(COLUMNS, row))
        out.setdefault(rep["benchmark"], []).append(rep)
    return out


def _mesh_files(conn, run_id) -> dict[str, str]:
    """{scene: SHA-256 of its `mesh =` file} of a run (none for a run added
    before they were recorded)."""
    return dict(conn.execute("SELECT scene, mesh_sha256 FROM run_meshes WHERE run_id = ?", (run_id,)).fetchall())


def _medians(repetitions: list[dict]) -> dict:
    """A run's counters for one benchmark, as the median over its repetitions."""
    keys = {k for r in repetitions for k, v in r.items() if isinstance(v, (int, float))}
    return {k: statistics.median(vs) for k in keys if (vs := [r[k] for r in repetitions if r.get(k) is not None])}


def judge_against_window(name, new: list[dict], window: list[dict[str, list[dict]]], metric, t: Thresholds):
    """A benchmark's repetitions against those of earlier runs (oldest
    first): (speed verdict or None, counter changes); (None, []) when no
    earlier run has it."""
    earlier = [run[name] for run in window if name in run]
    if not earlier:
        return None, []
    return (judge_benchmark(name, earlier, new, metric, t),
            counter_changes(name, [_medians(reps) for reps in earlier], _medians(new), t))


class NothingCompared(HistoryError):
    """Earlier runs exist but share no benchmark with this one (exit 2)."""


@dataclass
class Check:
    """A run judged against its history (`check_run`)."""

    results: Results
    earlier: list  # the earlier runs compared with: (id, date, commit, file name), oldest first
    verdicts: list  # speed verdicts
    changes: list  # counter changes
    short: int  # benchmarks in too few earlier runs for a speed verdict
    other_mesh: dict = field(default_factory=dict)  # scene -> earlier runs left out: another mesh file there

    @property
    def flagged(self):
        return [v for v in self.verdicts if v.verdict != "same"]

    @property
    def regressed(self) -> bool:
        return has_regression(self.verdicts, self.changes)


# The counters a re-run measures anew; the others are exact for an input.
REMEASURABLE = ("build_seconds",)


def check_run(results_path, db, window=10, thresholds=Thresholds(), metric=AUTO, remeasured=None) -> Check:
    """Judges a result file (normally the newest run) against up to `window`
    earlier runs on its machine (none: a Check with no earlier runs); raises
    NothingCompared when there are earlier runs and no benchmark of this one
    is among them. `remeasured`: a result file of the nightly's re-run of the
    suspects, whose speed and build time are judged on it instead (the
    counters that are exact for an input stay this run's)."""
    results: Results = load_results(results_path)
    again = {b.name: b for b in load_results(remeasured).benchmarks} if remeasured else {}
    if not Path(db).exists():  # a first night: no earlier run, and a check creates no database
        return Check(results, [], [], failures(results.failed, ()), 0)
    machine = results.context.get("machine_fingerprint")
    digest = _sha256(results_path)
    with database_errors(db):
        conn = connect(db)
        try:
            this = conn.execute("SELECT id, date FROM runs WHERE file_sha256 = ?", (digest,)).fetchone()
            date = this[1] if this else results.context.get("date", "")
            earlier = [r for r in _runs(conn, machine) if this is None or r[0] != this[0]]
            earlier = [r for r in earlier if (r[1], r[0]) < (date, this[0] if this else float("inf"))][-window:]
            window_reps = [_repetitions(conn, r[0]) for r in earlier]
            window_meshes = [_mesh_files(conn, r[0]) for r in earlier]
        finally:
            conn.close()
    check = Check(results, earlier, [], failures(results.failed, {n for run in window_reps for n in run}), 0)
    if not earlier:
        return check
    matched = 0
    for b in results.benchmarks:
        # A scene whose mesh file changed under the same name is another
        # scene: judged only against the runs that had this file.
        mine = results.catalogue.mesh_files.get(b.base_scene)
        window = [run for run, meshes in zip(window_reps, window_meshes) if meshes.get(b.base_scene, mine) == mine]
        if len(window) < len(window_reps):
            check.other_mesh[b.base_scene] = len(window_reps) - len(window)
        v, c = judge_against_window(b.name, b.repetitions, window, metric, thresholds)
        if b.name in again:
            v, c_again = judge_against_window(b.name, again[b.name].repetitions, window, metric, thresholds)
            c = [x for x in c if x.counter not in REMEASURABLE] + [x for x in c_again if x.counter in REMEASURABLE]
        runs_with_it = sum(b.name in run for run in window)
        matched += runs_with_it > 0
        check.short += 0 < runs_with_it < thresholds.history_runs
        check.verdicts += [v] if v else []
        check.changes += c
    if not matched and not results.failed:
        raise NothingCompared(f"{results_path}: none of its {len(results.benchmarks)} benchmarks is in the "
                              f"{len(earlier)} earlier run(s) on machine {machine} in {db} (a renamed sweep?)")
    return check


def write_suspects(c: Check, path):
    """What scripts/nightly re-measures before it reports: the benchmarks with
    a speed or build-time regression, and whether a regression a re-run
    cannot refute (wrong answers, memory, an instruction count) was found as well."""
    # An instruction count repeats exactly: a re-run (slow, under valgrind) could not refute it.
    remeasure = sorted({v.name for v in c.flagged if v.verdict == "regression" and v.metric not in DETERMINISTIC}
                       | {x.name for x in c.changes if x.verdict == "regression" and x.counter in REMEASURABLE})
    exact = (any(x.verdict == "regression" and x.counter not in REMEASURABLE for x in c.changes)
             or any(v.verdict == "regression" and v.metric in DETERMINISTIC for v in c.flagged))
    # `raybench bench --filter` takes an ECMAScript regular expression.
    escape = lambda name: re.sub(r"([.^$|?*+()\[\]{}\\])", r"\\\1", name)
    data = {"remeasure": remeasure, "filter": f"^({'|'.join(map(escape, remeasure))})$" if remeasure else "",
            "other_regressions": exact}
    write_atomically(path, json.dumps(data, indent=1) + "\n")


def check(results_path, db, window=10, thresholds=Thresholds(), metric=AUTO, suspects=None):
    """`history check`: (has regression, report text); with `suspects` a
    path, write_suspects there."""
    c = check_run(results_path, db, window, thresholds, metric)
    if suspects:
        write_suspects(c, suspects)
    machine = c.results.context.get("machine_fingerprint")
    failed = [failure_list(c.results.failed, results_path)] if c.results.failed else []
    if not c.earlier:
        first = f"No earlier run on machine {machine} in {db}: nothing to compare with (a first run)."
        return c.regressed, "\n".join([first, *failed])
    out = [f"{results_path} against {len(c.earlier)} earlier run(s) on machine {machine} "
           f"({c.earlier[0][1]} .. {c.earlier[-1][1]}): {len(c.verdicts)} benchmarks compared on speed "
           f"(metric {metric}: {', '.join(sorted({v.metric for v in c.verdicts})) or 'none recorded'})."]
    for scene, left_out in sorted(c.other_mesh.items()):
        out.append(f"Warning: scene '{scene}' is another mesh file than in {left_out} of the earlier run(s): its "
                   "benchmarks were judged only against the runs with the same file.")
    if c.short:
        out.append(f"{c.short} benchmark(s) are in fewer than {thresholds.history_runs} earlier runs: their speed is "
                   "not judged until the history shows its own run-to-run spread (wrong answers, build time and "
                   "memory are).")
    out += failed
    if c.flagged:
        out.append(markdown_table(c.flagged, base_title="earlier", new_title="this run"))
    if c.changes:
        out.append(counter_table(c.changes, base_title="earlier", new_title="this run"))
    for note in (power_note(c.verdicts, thresholds.alpha), load_note(c.results.benchmarks)):
        if note:
            out.append(note)
    out.append(summary(c.verdicts, c.changes, thresholds))
    return c.regressed, "\n".join(out)


# --- the history page ---------------------------------------------------------


@dataclass(frozen=True)
class HistoryMetric:
    title: str  # the y axis
    column: str  # the measurements' column its value is the median of
    scale: float  # to the axis' unit
    threshold: object  # Thresholds -> the relative change `history check` counts; None: any change counts


# What the history page plots, a figure each (a selector picks one).
HISTORY_METRICS = {
    "rays": HistoryMetric("Mrays/s", "rays_per_second", 1e-6, lambda t: t.speed),
    "cpu": HistoryMetric("CPU time of the tracing threads per pass (ms)", "trace_cpu_seconds", 1e3, lambda t: t.speed),
    "error": HistoryMetric("error rate", "error_rate", 1.0, None),
    "build": HistoryMetric("build time (s)", "build_seconds", 1.0, lambda t: t.build),
    "memory": HistoryMetric("memory (MiB)", "memory_bytes", 2.0**-20, lambda t: t.memory),
}


@dataclass(frozen=True)
class RunPoint:
    """One benchmark in one run of a machine's history."""

    run: int  # the run's place on its machine, oldest 1
    values: dict  # HISTORY_METRICS key -> the median over the run's repetitions (absent: not recorded)
    reference: dict  # key -> the median of the earlier window's medians (absent: no earlier run has it)
    regressed: bool  # as `history check` judged the run against its window
    why: tuple = ()  # then what regressed: (metric or counter, earlier median, this run, change in %)


def machine_series(conn, machine, window=10, thresholds=Thresholds()):
    """([label of each run: its place and commit], {benchmark: [RunPoint]})
    over the machine's runs, each judged against its own window of earlier
    runs."""
    runs = _runs(conn, machine)
    reps = [_repetitions(conn, r[0]) for r in runs]
    medians = [{name: _medians(rs) for name, rs in run.items()} for run in reps]

    def values(m):
        return {k: m[h.column] * h.scale for k, h in HISTORY_METRICS.items() if m.get(h.column) is not None}

    out: dict[str, list[RunPoint]] = {}
    for i, run in enumerate(reps):
        earlier = medians[max(0, i - window):i]
        for name, new in run.items():
            v, changes = judge_against_window(name, new, reps[max(0, i - window):i], AUTO, thresholds)
            before = [values(m[name]) for m in earlier if name in m]
            reference = {k: statistics.median(b[k] for b in before if k in b)
                         for k in HISTORY_METRICS if any(k in b for b in before)}
            why = tuple((c.counter, c.base, c.new, (c.new / c.base - 1) * 100 if c.base else None)
                        for c in changes if c.verdict == "regression")
            if v and v.verdict == "regression":
                why = ((v.metric, v.base, v.new, v.change * 100), *why)
            out.setdefault(name, []).append(RunPoint(i + 1, values(medians[i][name]), reference,
                                                     has_regression([v] if v else [], changes), why))
    labels = [f"{i}\n{str(commit or '?')[:7]}" for i, (_, _, commit, _) in enumerate(runs, 1)]
    return labels, out


def _readable(name):
    """A panel's title: the benchmark's scene, size, rays, query and threads, not its raw name."""
    n = parse_name(name)
    if n is None:
        return name
    size = "a mesh file" if n.tris == 0 else f"{n.tris:,} triangles asked"
    return f"{n.scene} ({size}), {n.rays} rays, {n.query}, {n.threads} thread{'s' if n.threads > 1 else ''}"


def history_figure(labels, series: dict, palette: Palette, metric: str, thresholds=Thresholds()):
    """One panel per scene, size, rays, query and threads; a line per spec
    over the runs (by place, labelled with the commit) on one of
    HISTORY_METRICS, the band `history check`'s threshold spans around the
    earlier window's median, regressions marked. None when no benchmark
    recorded the metric."""
    how = HISTORY_METRICS[metric]
    groups = group_by([(name, [p for p in points if metric in p.values]) for name, points in series.items()
                       if any(metric in p.values for p in points)], lambda kv: _readable(kv[0]))
    if not groups:
        return None
    fig, axes = panels(len(groups), ncols=2, width=6.5, height=3.8, legend_width=3.0)
    step = max(1, math.ceil(len(labels) / 12))  # at most a dozen labelled runs on an axis
    for ax, (title, members) in zip(axes, groups.items()):
        for name, points in sorted(members):
            spec = parse_name(name).spec if parse_name(name) else name
            style = palette(spec)
            ax.plot([p.run for p in points], [p.values[metric] for p in points], label=spec, **style)
            if how.threshold is not None:
                f = how.threshold(thresholds)
                banded = [p for p in points if metric in p.reference]
                if banded:
                    ax.fill_between([p.run for p in banded], [p.reference[metric] / (1 + f) for p in banded],
                                    [p.reference[metric] * (1 + f) for p in banded], color=style["color"], alpha=0.12,
                                    linewidth=0, label=f"_threshold {spec}")
            bad = [(p.run, p.values[metric]) for p in points if p.regressed]
            if bad:
                ax.plot(*zip(*bad), linestyle="none", marker="X", markersize=13, color="black",
                        markerfacecolor="none", label="regression")
        if metric != "error":
            ax.set_yscale("log")
        ax.set_title(title, fontsize="medium")
        ax.set_xlabel("run (place on this machine, commit)")
        ax.set_ylabel(how.title)
        ax.set_xticks(range(1, len(labels) + 1, step), labels[::step], fontsize="x-small")
        ax.grid(True, which="both", alpha=0.3)
    figure_legend(fig, axes, palette)
    return fig


def _metric_figures(labels, series, palette, folder, i) -> str:
    """A machine's figure for each of HISTORY_METRICS, one shown at a time by a selector."""
    t = Thresholds()
    figures = []
    for key, how in HISTORY_METRICS.items():
        fig = history_figure(labels, series, palette, key, t)
        if fig is not None:
            save_figure(fig, folder, f"history-{i}-{key}")
            figures.append((key, how))
    options = "".join(f"<option value=\"{key}\">{e(how.title)}</option>" for key, how in figures)
    switch = (f"document.querySelectorAll('img.history-{i}').forEach(function (img) "
              "{ img.hidden = img.dataset.metric !== this.value; }, this)")
    images = "".join(f"<img class=\"history-{i}\" data-metric=\"{key}\" src=\"history-{i}-{key}.png\" "
                     f"alt=\"{e(how.title)} by run\"{'' if n == 0 else ' hidden'}>" for n, (key, how) in enumerate(figures))
    return (f"<p class=\"caption\">Each benchmark's median per run, the runs in order with their commits. The band "
            f"spans the median of the 10 earlier runs' medians, divided and multiplied by 1 + the threshold "
            f"<code>history check</code> applies (speed {t.speed:.0%} on the most noise-resistant metric recorded, "
            f"build time {t.build:.0%}, memory {t.memory:.0%}; any increase of wrong answers counts, so the error "
            "rate has none); a point outside it is not a regression by itself. X marks a regression as "
            "<code>history check</code> finds them: slower beyond the threshold with Mann-Whitney p &lt; 0.05 and "
            "beyond every earlier run's median, more wrong answers, or a slower build or larger structure.</p>"
            f"<p><label>metric <select id=\"history-metric-{i}\" onchange=\"{switch}\">{options}</select></label></p>"
            f"{images}")


def _regressions(labels, series, i) -> str:
    """The machine's regressions page (asv's): a row for each regression
    `history check` finds in a run (an X on the figures), newest run first:
    what regressed, its earlier median and this run's."""
    rows = []
    for name, points in series.items():
        n = parse_name(name)
        for p in points:
            rows += [[p.run, labels[p.run - 1].split("\n")[1], _readable(name), n.spec if n else name, *why]
                     for why in p.why]
    rows.sort(key=lambda r: -r[0])
    table = (sortable_table([("run", COUNT), ("commit", TEXT), ("benchmark", TEXT), ("spec", TEXT),
                             ("metric or counter", TEXT), ("earlier median", NUMBER), ("this run", NUMBER),
                             ("change (%)", NUMBER)], rows, f"regressions-table-{i}")
             if rows else "<p>None: no run on this machine regressed against its earlier runs.</p>")
    return (f"<h3 id=\"regressions-{i}\">Regressions</h3><p class=\"caption\">Every regression marked X above, "
            "newest run first: the metric or counter, the median of the earlier runs' medians (as history check "
            "judges it) and this run's.</p>" + table)


def history_page(db, folder: Path, described: Catalogue) -> str:
    """described: what the report's result files say about their structures
    (the colours follow its family order, as on the report's other pages)."""
    with database_errors(db):
        return _history_page(db, folder, described)


def _history_page(db, folder: Path, described: Catalogue) -> str:
    conn = connect(db)
    try:
        machines = [m for (m,) in conn.execute(
            "SELECT machine_fingerprint FROM runs GROUP BY machine_fingerprint ORDER BY MAX(date) DESC")]
        body = ["<h1>raybench history</h1>", "<p><a href=\"index.html\">Back to the report</a></p>"]
        if not machines:
            body.append(f"<p class=\"note\">{e(str(db))} holds no runs yet (python3 -m reports history add).</p>")
        for i, machine in enumerate(machines):
            cpu, = conn.execute("SELECT cpu_model FROM runs WHERE machine_fingerprint = ? LIMIT 1", (machine,)).fetchone()
            runs = conn.execute("SELECT id, date, substr(git_commit, 1, 12), substr(sweep_sha256, 1, 12), file_name "
                                "FROM runs WHERE machine_fingerprint = ? ORDER BY date DESC, id DESC",
                                (machine,)).fetchall()
            labels, series = machine_series(conn, machine)
            body.append(f"<h2>Machine {e(machine)} ({e(str(cpu))}), {len(runs)} run(s)</h2>")
            if series:
                specs = {n.spec for n in map(parse_name, series) if n}
                palette = Palette(described.families, {s: described.accelerator(s).family for s in specs})
                body.append(_metric_figures(labels, series, palette, folder, i))
                body.append(_regressions(labels, series, i))
            places = [[len(runs) - k, *run[1:]] for k, run in enumerate(runs)]  # the plots' run numbers
            body.append(sortable_table([("run", COUNT), ("date", TEXT), ("commit", TEXT), ("sweep SHA-256 (start)", TEXT),
                                        ("file", TEXT)], places, f"runs-{i}"))
    finally:
        conn.close()
    return page("raybench history", "\n".join(body))
