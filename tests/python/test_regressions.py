"""Nightly verdicts from real `raybench bench` runs: two runs of the same
build, one beside a CPU-burning process, give no regression with the default
metric; work that really is costlier, measured under the same benchmark names
(reports/trial.py), is flagged on every metric; wrong answers, build time and
memory are each flagged; a run that matches nothing in the history is an
error (exit 2)."""

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from reports.trial import NIGHTLY, RENAMED, bench, busy_bench, costlier_run, renamed_run
from conftest import REPO
from test_reports import reports_cli

SLOWER = RENAMED["ball/20000/random/bvh:split=median/closest/1"]
BIGGER = RENAMED["ball/20000/random/kdtree:split=sah,ct=15/closest/1"]
LESS_ACCURATE = RENAMED["edges/20000/edges/bvh:split=sah-binned/closest/1"]


@pytest.fixture(scope="module")
def runs(raybench_bin, tmp_path_factory):
    """A history of identical runs, every other one beside a busy process,
    one more busy one, the costlier work, and the much costlier work: a
    slowdown no noise hides beside the wrong answers of Möller–Trumbore."""
    folder = tmp_path_factory.mktemp("runs")
    cache = folder / "cache"
    history = [(busy_bench if i % 2 else bench)(raybench_bin, folder, f"same-{i}", NIGHTLY, cache) for i in range(8)]
    # A grid traces this scene about 5x slower than the SAH BVH: a slowdown
    # that no metric's run-to-run spread on a shared machine can hide.
    much = (NIGHTLY.replace('accels = ["bvh:split=sah-binned", "bvh:split=median"]', 'accels = ["grid:res=8"]')
            .replace('"bvh:split=sah-binned,kernel=wt"]', '"bvh:split=sah-binned"]'))
    renames = {"ball/20000/random/grid:res=8/closest/1": SLOWER,
               "edges/20000/edges/bvh:split=sah-binned/closest/1": LESS_ACCURATE}
    return {"history": history, "busy": busy_bench(raybench_bin, folder, "busy", NIGHTLY, cache),
            "costlier": costlier_run(raybench_bin, folder, "costlier", cache),
            "much-costlier": renamed_run(raybench_bin, folder, "much-costlier", much, renames, cache)}


def flagged(stdout):
    return [line for line in stdout.splitlines() if "REGRESSION" in line]


def cells(line):
    return [c.strip() for c in line.split("|")][1:-1]


def speed_rows(stdout):
    """Flagged rows of the speed table: benchmark, metric, base, new, change, p, n, verdict."""
    return [c for line in flagged(stdout) if len(c := cells(line)) == 8]


def counter_rows(stdout):
    """Flagged rows of the counter table: benchmark, counter, base, new, verdict."""
    return [c for line in flagged(stdout) if len(c := cells(line)) == 5]


@pytest.fixture(scope="module")
def db(runs, tmp_path_factory):
    path = tmp_path_factory.mktemp("db") / "history.sqlite"
    for run in runs["history"]:
        reports_cli("history", "add", run, "--db", path)
    return path


def test_a_busy_machine_is_no_regression(runs, db):
    r = reports_cli("history", "check", runs["busy"], "--db", db, ok=False)
    assert r.returncode == 0 and not flagged(r.stdout), r.stdout
    assert "metric auto: ratio" in r.stdout  # judged on the interleaved ratio to Embree
    busy = json.loads(runs["busy"].read_text())
    loads = [e["load_average"] for e in busy["benchmarks"] if e["run_type"] == "iteration"]
    assert min(loads) >= 0  # read from /proc/loadavg


@pytest.mark.parametrize("metric", [None, "wall", "cpu", "ratio"])
def test_much_costlier_tracing_is_flagged_on_every_metric(runs, db, metric):
    # The 25-35% slowdown of the costlier run is flagged in about nine runs
    # of ten here (`python3 -m reports trial` measures that power); a test
    # needs a slowdown no history's spread can hide. By default (None) it is
    # judged on the ratio to Embree, and it is the only speed flag.
    chosen = ("--metric", metric) if metric else ()
    r = reports_cli("history", "check", runs["much-costlier"], "--db", db, *chosen, ok=False)
    assert r.returncode == 1, r.stdout + r.stderr
    speed = [row for row in speed_rows(r.stdout) if row[0] == SLOWER]
    assert len(speed) == 1 and speed[0][1] == (metric or "ratio"), r.stdout
    assert float(speed[0][4].rstrip("%")) >= 10, speed[0]
    if metric is None:
        assert [row[0] for row in speed_rows(r.stdout)] == [SLOWER], r.stdout


def test_wrong_answers_build_time_and_memory_are_each_flagged(runs, db):
    for r in (reports_cli("compare", runs["history"][0], runs["costlier"], ok=False),
              reports_cli("history", "check", runs["costlier"], "--db", db, ok=False)):
        assert r.returncode == 1
        rows = {(row[0], row[1]) for row in counter_rows(r.stdout)}
        assert (LESS_ACCURATE, "wrong_prim") in rows, r.stdout
        assert (LESS_ACCURATE, "false_hits") in rows, r.stdout
        assert (BIGGER, "build_seconds") in rows, r.stdout
        assert (BIGGER, "memory_bytes") in rows, r.stdout


def test_a_short_history_judges_no_speed(runs, tmp_path):
    path = tmp_path / "short.sqlite"
    reports_cli("history", "add", runs["history"][0], "--db", path)
    r = reports_cli("history", "check", runs["costlier"], "--db", path, ok=False)
    assert not speed_rows(r.stdout) and "fewer than 3 earlier runs" in r.stdout, r.stdout
    assert r.returncode == 1 and counter_rows(r.stdout)  # the exact counters are judged from the first run


def test_a_run_that_matches_nothing_exits_2(runs, db, tmp_path):
    stranger = tmp_path / "stranger.json"
    data = json.loads(runs["history"][0].read_text())
    for entry in data["benchmarks"]:
        entry["name"], entry["run_name"] = "other" + entry["name"], "other" + entry["run_name"]
    data["context"]["date"] = "2099-01-01T00:00:00+00:00"
    stranger.write_text(json.dumps(data))
    r = reports_cli("history", "check", stranger, "--db", db, ok=False)
    assert r.returncode == 2 and "none of its" in r.stderr, r.stdout + r.stderr


def test_the_report_opens_with_the_verdict(runs, db, tmp_path):
    # The much costlier run: the costlier one's 25-35% slowdown is missed in
    # about one run of ten (`python3 -m reports trial`), and more on a busy
    # machine.
    history = tmp_path / "history.sqlite"
    shutil.copy(db, history)
    reports_cli("history", "add", runs["much-costlier"], "--db", history)
    reports_cli("build", runs["much-costlier"], "--history", history, "--out", tmp_path / "report")
    page = (tmp_path / "report" / "index.html").read_text()
    verdict = page[page.index('id="verdict"'):page.index('id="context"')]
    assert "against 8 earlier run(s)" in verdict and 'href="history.html"' in verdict
    assert SLOWER in verdict and LESS_ACCURATE in verdict and "wrong_prim" in verdict
    assert re.search(f"regression</td><td[^>]*>{re.escape(SLOWER)}</td><td[^>]*>ratio<", verdict), verdict
    # The nightly's re-run of the suspects, here as fast as ever, refutes the
    # slowdown; the wrong answers, exact for the input, stay this run's.
    reports_cli("build", runs["much-costlier"], "--history", history, "--remeasured", runs["history"][0],
                "--scene", "edges", "--out", tmp_path / "refuted")
    page = (tmp_path / "refuted" / "index.html").read_text()
    verdict = page[page.index('id="verdict"'):page.index('id="context"')]
    assert not re.search(f"regression</td><td[^>]*>{re.escape(SLOWER)}</td><td[^>]*>ratio<", verdict), verdict
    assert LESS_ACCURATE in verdict and "wrong_prim" in verdict


def nightly(tmp_path, db_runs, raybench_bin, sweep=NIGHTLY):
    """scripts/nightly on a sweep (the trial's), over a history holding db_runs."""
    out = tmp_path / "out"
    (out / "nightly").mkdir(parents=True)
    for run in db_runs:
        reports_cli("history", "add", run, "--db", out / "history.sqlite")
    (tmp_path / "nightly.toml").write_text(sweep)
    env = {**os.environ, "RAYBENCH_SWEEP": str(tmp_path / "nightly.toml"), "RAYBENCH_OUT": str(out),
           "RAYBENCH_BUILD_DIR": str(Path(raybench_bin).parents[1])}
    r = subprocess.run(["bash", REPO / "scripts" / "nightly"], env=env, capture_output=True, text=True)
    return r, out


def test_the_nightly_passes_on_an_identical_history(runs, raybench_bin, tmp_path):
    r, out = nightly(tmp_path, runs["history"][:4], raybench_bin)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "done: no regression" in r.stdout
    page = (out / "report" / "index.html").read_text()
    assert "0 regression(s)" in page and 'href="history.html"' in page


def test_the_nightly_re_measures_a_suspect_and_reports_it_once_confirmed(runs, raybench_bin, tmp_path):
    # A history in which a coarse grid was as fast as an 8-wide SAH BVH: the
    # night's real grid (about 6x slower) is slower than all of it, and stays
    # so when re-measured. A slowdown no history's spread hides, even on a
    # busy machine, where the prediction interval of five runs (Student's t
    # with 4 degrees of freedom) is wide; a 2x one was missed there.
    suspect = "ball/20000/random/grid:res=8/closest/1"
    wide = NIGHTLY.replace('"bvh:split=median"', '"bvh:split=sah-binned,width=8"')
    faster = [renamed_run(raybench_bin, tmp_path, f"faster-{i}", wide,
                          {"ball/20000/random/bvh:split=sah-binned,width=8/closest/1": suspect}, tmp_path / "cache")
              for i in range(5)]
    r, out = nightly(tmp_path, faster, raybench_bin, NIGHTLY.replace('"bvh:split=median"', '"grid:res=8"'))
    assert r.returncode == 1, r.stdout + r.stderr
    assert "re-measuring the suspects" in r.stdout and suspect.replace(".", "\\.") in r.stdout, r.stdout
    assert list((out / "nightly").glob("*-rerun.json"))
