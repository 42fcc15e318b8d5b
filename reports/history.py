"""The nightly history: runs and their measurements in SQLite, keyed by
machine fingerprint, so that a run is compared only with earlier runs on the
same machine."""

from __future__ import annotations

import hashlib
import sqlite3
import statistics
from datetime import datetime
from pathlib import Path

from .compare import judge, markdown_table, power_note
from .model import Catalogue, Results, compiled_commit, load_results, parse_name
from .page import e, page, save_figure, sortable_table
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
CREATE INDEX IF NOT EXISTS runs_by_machine ON runs (machine_fingerprint, date);
"""


class HistoryError(Exception):
    pass


def connect(db) -> sqlite3.Connection:
    try:
        conn = sqlite3.connect(db, isolation_level=None)  # transactions are explicit
        conn.executescript(SCHEMA)
    except sqlite3.DatabaseError as e:
        raise HistoryError(f"{db}: not a usable history database: {e}") from None
    return conn


def _sha256(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def add(results_path, db) -> int:
    """Adds one result file in one transaction: an interrupted add leaves the
    database as it was. Returns the new run's id."""
    results = load_results(results_path)
    c = results.context
    if not c.get("machine_fingerprint") or not c.get("date"):
        raise HistoryError(f"{results_path}: context has no machine_fingerprint or date; not a raybench result file")
    digest = _sha256(results_path)
    conn = connect(db)
    try:
        known = conn.execute("SELECT id FROM runs WHERE file_sha256 = ?", (digest,)).fetchone()
        if known:
            raise HistoryError(f"{results_path}: already in {db} as run {known[0]}")
        conn.execute("BEGIN IMMEDIATE")
        try:
            run_id = conn.execute(
                "INSERT INTO runs (date, machine_fingerprint, cpu_model, num_cpus, memory, os, git_commit, "
                "sweep_sha256, file_name, file_sha256) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (c["date"], c["machine_fingerprint"], c.get("cpu_model"), c.get("num_cpus"), c.get("memory_total"),
                 c.get("os"), compiled_commit(c), c.get("sweep_sha256"), Path(results_path).name, digest),
            ).lastrowid
            for b in results.benchmarks:
                for rep, (ms, counters) in enumerate(zip(b.real_time_ms, b.repetition_counters)):
                    conn.execute(
                        "INSERT INTO measurements VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                        (run_id, b.name, rep, ms, counters.get("rays_per_second"), counters.get("build_seconds"),
                         counters.get("memory_bytes"), b.error_rate),
                    )
            conn.execute("COMMIT")
        except BaseException:
            conn.execute("ROLLBACK")
            raise
        return run_id
    finally:
        conn.close()


def _runs(conn, machine):
    """Runs on one machine, oldest first: [(id, date, commit, file name)]."""
    return conn.execute("SELECT id, date, git_commit, file_name FROM runs WHERE machine_fingerprint = ? "
                        "ORDER BY date, id", (machine,)).fetchall()


def _times(conn, run_id) -> dict[str, list[float]]:
    out: dict[str, list[float]] = {}
    for name, ms in conn.execute("SELECT benchmark, real_time_ms FROM measurements WHERE run_id = ? "
                                 "ORDER BY benchmark, repetition", (run_id,)):
        out.setdefault(name, []).append(ms)
    return out


def judge_against_window(name, new, window_times, threshold, alpha):
    """new against earlier runs: the median of their medians, and the MWU
    test over their repetitions pooled."""
    earlier = [t[name] for t in window_times if name in t]
    if not earlier:
        return None
    pooled = [x for reps in earlier for x in reps]
    return judge(name, pooled, new, threshold, alpha, base_ms=statistics.median(map(statistics.median, earlier)))


def check(results_path, db, window=5, threshold=0.05, alpha=0.05):
    """Compares a result file (normally the newest run) with up to `window`
    earlier runs on its machine. Returns (has regression, report text)."""
    results: Results = load_results(results_path)
    machine = results.context.get("machine_fingerprint")
    conn = connect(db)
    try:
        digest = _sha256(results_path)
        this = conn.execute("SELECT id, date FROM runs WHERE file_sha256 = ?", (digest,)).fetchone()
        date = this[1] if this else results.context.get("date", "")
        earlier = [r for r in _runs(conn, machine) if this is None or r[0] != this[0]]
        earlier = [r for r in earlier if (r[1], r[0]) < (date, this[0] if this else float("inf"))][-window:]
        if not earlier:
            return False, f"No earlier run on machine {machine} in {db}: nothing to compare with."
        window_times = [_times(conn, r[0]) for r in earlier]
    finally:
        conn.close()
    verdicts = [v for b in results.benchmarks
                if (v := judge_against_window(b.name, b.real_time_ms, window_times, threshold, alpha))]
    flagged = [v for v in verdicts if v.verdict != "same"]
    out = [f"{results_path} against {len(earlier)} earlier run(s) on machine {machine} "
           f"({earlier[0][1]} .. {earlier[-1][1]}): {len(verdicts)} benchmarks compared."]
    if flagged:
        out.append(markdown_table(flagged, base_title="earlier", new_title="this run"))
    note = power_note(verdicts, alpha)
    if note:
        out.append(note)
    n_reg = sum(v.verdict == "regression" for v in verdicts)
    out.append(f"{n_reg} regression(s), {len(flagged) - n_reg} improvement(s) "
               f"(threshold {threshold:.0%}, alpha {alpha}).")
    return n_reg > 0, "\n".join(out)


# --- the history page ---------------------------------------------------------


def _date(text):
    return datetime.fromisoformat(text)


def machine_series(conn, machine, window=5, threshold=0.05, alpha=0.05):
    """{benchmark: [(date, median rays/s, is regression)]} over the machine's
    runs, each run judged against its own window of earlier runs."""
    runs = _runs(conn, machine)
    times = [_times(conn, r[0]) for r in runs]
    rps = {}
    for run_id, name, value in conn.execute(
            "SELECT m.run_id, m.benchmark, m.rays_per_second FROM measurements m JOIN runs r ON r.id = m.run_id "
            "WHERE r.machine_fingerprint = ? AND m.rays_per_second IS NOT NULL", (machine,)):
        rps.setdefault((run_id, name), []).append(value)
    out: dict[str, list] = {}
    for i, (run_id, date, _, _) in enumerate(runs):
        for name, reps in times[i].items():
            v = judge_against_window(name, reps, times[max(0, i - window):i], threshold, alpha)
            if (run_id, name) in rps:
                out.setdefault(name, []).append(
                    (_date(date), statistics.median(rps[(run_id, name)]), v is not None and v.verdict == "regression"))
    return out


def history_figure(series: dict, palette: Palette):
    """One panel per scene/size/rays/query/threads, a line per spec over run
    dates, regressions marked."""
    def group(name):
        n = parse_name(name)
        return "/".join(map(str, (n.scene, n.tris, n.rays, n.query, n.threads))) if n else name

    def spec(name):
        n = parse_name(name)
        return n.spec if n else name

    groups = group_by(series.items(), lambda kv: group(kv[0]))
    fig, axes = panels(len(groups), ncols=2, width=6.5, height=3.8, legend_width=3.0)
    for ax, (title, members) in zip(axes, groups.items()):
        for name, points in sorted(members):
            dates, values, regressed = zip(*points)
            ax.plot(dates, values, label=spec(name), **palette(spec(name)))
            bad = [(d, v) for d, v, r in points if r]
            if bad:
                ax.plot(*zip(*bad), linestyle="none", marker="X", markersize=13, color="black",
                        markerfacecolor="none", label="regression")
        ax.set_yscale("log")
        ax.set_title(title, fontsize="medium")
        ax.set_xlabel("run date")
        ax.set_ylabel("rays per second")
        ax.grid(True, which="both", alpha=0.3)
        for t in ax.get_xticklabels():
            t.set_rotation(30)
            t.set_horizontalalignment("right")
    figure_legend(fig, axes)
    return fig


def history_page(db, folder: Path, described: Catalogue) -> str:
    """described: what the report's result files say about their structures
    (the colours follow its family order, as on the report's other pages)."""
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
            series = machine_series(conn, machine)
            body.append(f"<h2>Machine {e(machine)} ({e(str(cpu))}), {len(runs)} run(s)</h2>")
            if series:
                specs = {n.spec for n in map(parse_name, series) if n}
                palette = Palette(described.families, {s: described.accelerator(s).family for s in specs})
                fig = history_figure(series, palette)
                save_figure(fig, folder, f"history-{i}")
                body.append("<p class=\"caption\">Median rays per second per run; X marks a run slower than its "
                            "5 earlier runs (median change over 5%, Mann-Whitney p &lt; 0.05).</p>"
                            f"<img src=\"history-{i}.png\" alt=\"history of machine {e(machine)}\">")
            body.append(sortable_table([("run", True), ("date", False), ("commit", False), ("sweep SHA-256 (start)", False),
                                        ("file", False)], runs, f"runs-{i}"))
    finally:
        conn.close()
    return page("raybench history", "\n".join(body))
