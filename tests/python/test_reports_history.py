"""reports history: add is one transaction (a process killed mid-add leaves
the database as it was), check flags a slowdown against the earlier runs on
the same machine only, and the report gains a history page."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

from test_reports import REPO, make_results, reports_cli, write
from test_reports_compare import SMALL, slowed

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
    panels = json.loads((out / "history-0.json").read_text())["panels"]
    series = {s["label"]: s for p in panels for s in p["series"] if "10000" in p["title"]}
    assert len(series["bvh:split=sah-binned"]["x"]) == 7
    marks = series["regression"]
    assert len(marks["x"]) == 1 and marks["x"][0] == series["bvh:split=sah-binned"]["x"][-1]


def test_unusable_db_exits_2(tmp_path):
    bad = tmp_path / "bad.sqlite"
    bad.write_text("not a database at all, just text" * 100)
    r = history("add", nightly(tmp_path, 1, 1), "--db", bad)
    assert r.returncode == 2 and "bad.sqlite" in r.stderr
