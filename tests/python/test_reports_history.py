"""reports history: add is one transaction (a process killed mid-add leaves
the database as it was), racing adds of one file add it once, SQLite's
errors (locked, full, corrupt) are one line naming the database and a failed
add to a new database leaves no file; check flags a slowdown against the
earlier runs on the same machine only, and the report gains a history page."""

import json
import os
import re
import signal
import sqlite3
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest

from test_reports import REPO, chromium, make_results, reports_cli, write
from test_reports_compare import SMALL, failed, slowed

from reports import history as history_module
from reports.html import build_report


def history(*args):
    return reports_cli("history", *args, ok=False)


def nightly(tmp_path, day, seed, machine="00112233aabbccdd", factor=1.0, names=()):
    data = slowed(make_results(reps=5, seed=seed, **SMALL), factor, set(names))
    data["context"]["date"] = f"2026-12-{day:02d}T02:00:00+00:00"
    data["context"]["machine_fingerprint"] = machine
    return write(tmp_path / f"results-{day:02d}-{machine[:4]}.json", data)


def counts(db):
    with sqlite3.connect(db) as c:
        assert c.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        return c.execute("SELECT COUNT(*) FROM runs").fetchone()[0], \
            c.execute("SELECT COUNT(*) FROM measurements").fetchone()[0]


def test_add_stores_every_repetition_once(tmp_path):
    db = tmp_path / "h.sqlite"
    f = nightly(tmp_path, 1, 1)
    assert history("add", f, "--db", db).returncode == 0
    assert counts(db) == (1, 6 * 5)
    r = history("add", f, "--db", db)
    assert r.returncode == 2 and "already in" in r.stderr
    assert counts(db) == (1, 30)


TARGET = "sphere/10000/random/bvh:split=sah-binned/closest/1"


def test_check_flags_regression_on_same_machine_only(tmp_path):
    db = tmp_path / "h.sqlite"
    for day in range(1, 7):
        history("add", nightly(tmp_path, day, seed=day), "--db", db)
    # Another machine's slow runs must not be the baseline.
    for day in range(1, 4):
        history("add", nightly(tmp_path, day, seed=50 + day, machine="ffff0000ffff0000", factor=3.0,
                               names={TARGET}), "--db", db)
    same = history("check", nightly(tmp_path, 7, seed=7), "--db", db)
    assert same.returncode == 0, same.stdout
    slow_file = nightly(tmp_path, 8, seed=8, factor=1.2, names={TARGET})
    history("add", slow_file, "--db", db)
    slow = history("check", slow_file, "--db", db, "--window", "5")
    assert slow.returncode == 1, slow.stdout
    flagged = [ln for ln in slow.stdout.splitlines() if "REGRESSION" in ln]
    assert len(flagged) == 1 and TARGET in flagged[0]
    assert "5 earlier run(s)" in slow.stdout  # the window, not all six


def test_check_without_earlier_runs_passes(tmp_path):
    db = tmp_path / "h.sqlite"
    f = nightly(tmp_path, 1, 1)
    history("add", f, "--db", db)
    r = history("check", f, "--db", db)
    assert r.returncode == 0 and "No earlier run" in r.stdout


# The child adds a file and, after some measurement rows, announces itself
# and sleeps inside the transaction, through sqlite3's statement trace.
KILLED_ADD = """
import sqlite3, sys, time
from pathlib import Path
connect = sqlite3.connect
def slow_connect(*a, **k):
    conn = connect(*a, **k)
    seen = [0]
    def trace(statement):
        if statement.startswith("INSERT INTO measurements"):
            seen[0] += 1
            if seen[0] == 50:
                Path(sys.argv[3]).touch()
                time.sleep(600)
    conn.set_trace_callback(trace)
    return conn
sqlite3.connect = slow_connect
from reports.__main__ import main
sys.exit(main(["history", "add", sys.argv[1], "--db", sys.argv[2]]))
"""


def test_killed_add_leaves_database_as_it_was(tmp_path):
    db = tmp_path / "h.sqlite"
    history("add", nightly(tmp_path, 1, 1), "--db", db)
    before = counts(db)
    big = write(tmp_path / "big.json", make_results(reps=5, seed=3, tris=[1000, 10000], threads=(1, 2)))
    marker = tmp_path / "inside-transaction"
    child = subprocess.Popen([sys.executable, "-c", KILLED_ADD, big, str(db), str(marker)], cwd=REPO,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while not marker.exists():
        assert child.poll() is None, child.stderr.read().decode()
        assert time.time() < deadline, "child never reached the middle of add"
        time.sleep(0.05)
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    assert child.returncode == -signal.SIGKILL
    assert counts(db) == before
    # And the database is still usable: the same file adds cleanly now.
    assert history("add", big, "--db", db).returncode == 0
    assert counts(db)[0] == before[0] + 1


def test_report_history_page(tmp_path):
    db = tmp_path / "h.sqlite"
    files = [nightly(tmp_path, day, seed=day) for day in range(1, 7)]
    files.append(nightly(tmp_path, 7, seed=7, factor=1.3, names={TARGET}))
    for f in files:
        history("add", f, "--db", db)
    out = build_report([files[-1]], tmp_path / "report", history_db=db)
    assert 'href="history.html"' in (out / "index.html").read_text()
    assert "Machine 00112233aabbccdd" in (out / "history.html").read_text()
    page = (out / "history.html").read_text()
    panels = json.loads((out / "history-0-rays.json").read_text())["panels"]
    series = {s["label"]: s for p in panels for s in p["series"] if "10,000 triangles asked" in p["title"]}
    assert series["bvh:split=sah-binned"]["x"] == [1, 2, 3, 4, 5, 6, 7]  # by run, not by date
    marks = series["regression"]
    assert marks["x"] == [7]
    # The regressions page lists each X: the run, its commit, the benchmark's panel and spec, what regressed.
    listed = page.split('id="regressions-0"')[1]
    rows = re.findall(r"<tr><td[^>]*>(\d+)</td><td>(\w+)</td><td>([^<]*)</td><td>([^<]*)</td><td>(\w+)</td>"
                      r"<td[^>]*>[^<]*</td><td[^>]*>[^<]*</td><td[^>]*>([^<]*)</td>", listed)
    assert [(run, spec) for run, _, title, spec, _, _ in rows] == [("7", "bvh:split=sah-binned")]
    assert float(rows[0][5]) == pytest.approx(30, abs=8)  # 1.3 times slower: +30%, within the noise
    # Every metric recorded has its figure (these results have no CPU time), one shown at a time; titles
    # are readable, not benchmark names.
    assert re.findall(r'<option value="(\w+)">', page) == ["rays", "error", "build", "memory"]
    assert not (out / "history-0-cpu.png").exists()
    assert re.findall(r'data-metric="(\w+)" src="history-0-\1.png"[^>]*?( hidden)?>', page) == [
        ("rays", ""), ("error", " hidden"), ("build", " hidden"), ("memory", " hidden")]
    assert all("/" not in p["title"] for p in panels)
    # The selector shows the figure picked, and only it.
    picked = out / "picked.html"
    pick = ("var s = document.getElementById('history-metric-0'); s.value = 'build';"
            "s.dispatchEvent(new Event('change'));")
    picked.write_text(page.replace("</body>", f"<script>{pick}</script></body>"))
    dom = chromium("--dump-dom", picked.as_uri()).stdout
    shown = re.findall(r'<img class="history-0" data-metric="(\w+)"[^>]*>', dom)
    hidden = re.findall(r'<img class="history-0" data-metric="(\w+)"[^>]*hidden[^>]*>', dom)
    assert sorted(set(shown) - set(hidden)) == ["build"] and len(shown) == 4
    # Runs are labelled by place and commit.
    fig_labels = history_module.machine_series(sqlite3.connect(db), "00112233aabbccdd")[0]
    commit = json.load(open(files[0]))["context"]["raybench_commit"][:7]
    assert fig_labels == [f"{i}\n{commit}" for i in range(1, 8)]


def test_history_threshold_band_spans_the_earlier_runs_median(tmp_path):
    """The band at run i: the median of runs 1..i-1's medians, / and * (1 + threshold)."""
    db = tmp_path / "h.sqlite"
    files = [nightly(tmp_path, day, seed=day) for day in range(1, 5)]
    for f in files:
        history("add", f, "--db", db)
    labels, series = history_module.machine_series(sqlite3.connect(db), "00112233aabbccdd")
    name = next(n for n in series if "bvh:split=sah-binned" in n)
    fig = history_module.history_figure(labels, series, history_module.Palette((), {}), "rays")
    ax = next(ax for ax in fig.axes if ax.get_visible() and any(
        ln.get_label() == "bvh:split=sah-binned" for ln in ax.get_lines()) and name.split("/")[0] in ax.get_title()
        and f"{int(name.split('/')[1]):,} triangles" in ax.get_title() and name.split("/")[4] in ax.get_title())
    band = next(c for c in ax.collections if c.get_label() == "_threshold bvh:split=sah-binned")
    medians = [statistics.median(e["rays_per_second"] / 1e6 for e in json.load(open(f))["benchmarks"]
                                 if e.get("run_name") == name and e["run_type"] == "iteration") for f in files]
    reference = statistics.median(medians[:3])  # at run 4
    top = max(v[1] for v in band.get_paths()[0].vertices if v[0] == 4)
    bottom = min(v[1] for v in band.get_paths()[0].vertices if v[0] == 4)
    assert (bottom, top) == pytest.approx((reference / 1.1, reference * 1.1))


def test_unusable_db_exits_2(tmp_path):
    bad = tmp_path / "bad.sqlite"
    bad.write_text("not a database at all, just text" * 100)
    r = history("add", nightly(tmp_path, 1, 1), "--db", bad)
    assert r.returncode == 2 and "bad.sqlite" in r.stderr


def one_line_error(r, db, why):
    """A failed history command: exit 2 and one line naming the database and the cause."""
    assert r.returncode == 2, r.stdout
    assert r.stderr.splitlines() == [r.stderr.strip()] and str(db) in r.stderr and why in r.stderr, r.stderr


def test_corrupt_db_is_a_one_line_error(tmp_path):
    db = tmp_path / "h.sqlite"
    history("add", nightly(tmp_path, 1, 1), "--db", db)
    page = sqlite3.connect(db).execute("PRAGMA page_size").fetchone()[0]
    data = bytearray(db.read_bytes())
    data[page:] = b"\xff" * (len(data) - page)  # the header and schema intact, the tables garbage
    db.write_bytes(data)
    for action in ("add", "check"):
        one_line_error(history(action, nightly(tmp_path, 2, 2), "--db", db), db, "malformed")


def test_db_locked_past_the_timeout_is_a_one_line_error(tmp_path, monkeypatch):
    db = tmp_path / "h.sqlite"
    history("add", nightly(tmp_path, 1, 1), "--db", db)
    before = counts(db)
    monkeypatch.setattr(history_module, "LOCK_TIMEOUT_S", 0.2)
    writer = sqlite3.connect(db, isolation_level=None)
    writer.execute("BEGIN IMMEDIATE")  # another process's add, taking its time
    try:
        one_line_error(history("add", nightly(tmp_path, 2, 2), "--db", db), db, "locked")
    finally:
        writer.close()
    assert counts(db) == before


def full_disk(monkeypatch):
    """SQLite's own 'database or disk is full' (SQLITE_FULL), as on a full
    disk: no database file may grow by a page from now on."""
    connect = sqlite3.connect

    def no_room(*args, **kwargs):
        conn = connect(*args, **kwargs)
        pages = conn.execute("PRAGMA page_count").fetchone()[0]
        conn.execute(f"PRAGMA max_page_count = {max(pages, 1)}")  # 0 would leave the limit unset
        return conn

    monkeypatch.setattr(sqlite3, "connect", no_room)


def test_failed_add_to_a_new_db_leaves_no_file(tmp_path, monkeypatch):
    f = nightly(tmp_path, 1, 1)
    before = sorted(tmp_path.iterdir())
    db = tmp_path / "h.sqlite"
    full_disk(monkeypatch)
    one_line_error(history("add", f, "--db", db), db, "full")
    assert sorted(tmp_path.iterdir()) == before  # neither the database nor a journal or temporary file
    monkeypatch.undo()
    assert history("add", f, "--db", db).returncode == 0 and counts(db) == (1, 30)


def test_failed_add_to_an_existing_db_leaves_it_as_it_was(tmp_path, monkeypatch):
    db = tmp_path / "h.sqlite"
    history("add", nightly(tmp_path, 1, 1), "--db", db)
    before, files = counts(db), sorted(tmp_path.iterdir())
    big = write(tmp_path / "big.json", make_results(reps=5, seed=3, tris=[1000, 10000], threads=(1, 2)))
    full_disk(monkeypatch)
    one_line_error(history("add", big, "--db", db), db, "full")
    monkeypatch.undo()
    assert counts(db) == before and sorted(tmp_path.iterdir()) == sorted([*files, Path(big)])
    assert history("add", big, "--db", db).returncode == 0 and counts(db)[0] == before[0] + 1


# `python3 -m reports history add ARGS` once every racer is ready (the file
# argv[2] exists), each slowed down for a second before it asks for the write
# lock, as on a loaded machine: every racer has read the history by then.
RACING_ADD = """
import runpy, sqlite3, sys, time
from pathlib import Path
connect = sqlite3.connect
def slow_connect(*a, **k):
    conn = connect(*a, **k)
    def trace(statement):
        if statement.startswith("BEGIN IMMEDIATE"):
            time.sleep(1)
    conn.set_trace_callback(trace)
    return conn
sqlite3.connect = slow_connect
import reports.html  # the slow imports (matplotlib) before the start
Path(sys.argv[1]).touch()
while not Path(sys.argv[2]).exists():
    time.sleep(0.01)
sys.argv = ["reports", "history", "add", *sys.argv[3:]]
runpy.run_module("reports", run_name="__main__")
"""


def race(tmp_path, results, db, racers=4):
    """Runs `history add results --db db` in `racers` processes at once: their
    (exit code, stdout, stderr)."""
    go = tmp_path / "go"
    ready = [tmp_path / f"ready-{i}" for i in range(racers)]
    children = [subprocess.Popen([sys.executable, "-c", RACING_ADD, r, go, results, "--db", db], cwd=REPO,
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for r in ready]
    deadline = time.time() + 120
    while not all(r.exists() for r in ready):
        assert all(c.poll() is None for c in children), [c.communicate() for c in children]
        assert time.time() < deadline, "the racers never got ready"
        time.sleep(0.05)
    go.touch()
    out = [c.communicate(timeout=120) for c in children]
    for path in (go, *ready):
        path.unlink()
    return [(c.returncode, stdout, stderr) for c, (stdout, stderr) in zip(children, out)]


@pytest.mark.parametrize("existing", [True, False], ids=["existing-db", "new-db"])
def test_racing_adds_of_one_file_add_it_once(tmp_path, existing):
    db = tmp_path / "h.sqlite"
    if existing:
        history("add", nightly(tmp_path, 1, 1), "--db", db)
    f = nightly(tmp_path, 2, 2)
    files = sorted(tmp_path.iterdir())
    results = race(tmp_path, f, db)
    assert all("Traceback" not in stderr for _, _, stderr in results), results
    added = [stdout for rc, stdout, _ in results if rc == 0]
    run = 1 + existing
    assert added == [f"{f}: added to {db} as run {run}\n"], results
    refused = [(rc, stderr) for rc, _, stderr in results if rc != 0]
    # What a second add after the first gets.
    assert refused == [(2, f"reports history: {f}: already in {db} as run {run}\n")] * (len(results) - 1)
    assert counts(db) == (run, 30 * run)
    assert sorted(tmp_path.iterdir()) == sorted({*files, db})  # no temporary file left


def test_check_reports_a_benchmark_that_failed_and_creates_no_database(tmp_path):
    db = tmp_path / "h.sqlite"
    target = "sphere/1000/random/bvh:split=sah-binned/closest/1"
    tonight = json.loads(Path(nightly(tmp_path, 2, 2)).read_text())
    broken = write(tmp_path / "broken.json", failed(tonight, target, "decimation failed"))
    # A first night: nothing to compare with, the failure is one all the same, and no database appears.
    r = history("check", broken, "--db", db)
    assert r.returncode == 1 and f"- {target}: decimation failed" in r.stdout and not db.exists(), r.stdout
    history("add", nightly(tmp_path, 1, 1), "--db", db)
    r = history("check", broken, "--db", db)
    assert r.returncode == 1 and f"| {target} | error_occurred | 0 | 1 | **REGRESSION** |" in r.stdout, r.stdout
    # Stored without it; the other benchmarks are all there.
    assert history("add", broken, "--db", db).returncode == 0 and counts(db) == (2, 30 + 25)
