"""`bench --instructions` (DESIGN.md, "Instruction counts"): callgrind's
counts of each benchmark's build and of one pass over its rays are on every
repetition, repeat from run to run to well under 1% and across thread
counts, grow with the work as brute force's closed form says, and are what
`history check` judges by default: identical runs beside a busy process
give no regression, costlier tracing and a costlier build under the same
names are flagged. Without valgrind the flag is a one-line error."""

import json
import os
import subprocess

import pytest

from reports.trial import COSTLIER, COUNTED, NIGHTLY, RENAMED, bench, busy_bench, renamed_run
from test_regressions import counter_rows, flagged, speed_rows
from test_reports import reports_cli

SWEEP = """[run]
accels = ["brute", "bvh:split=sah-binned", "embree:quality=medium"]
threads = [1, 2]
repetitions = 2
build_repetitions = 1
min_time = 0.01

[[scene]]
name = "ball"
generator = "sphere"
tris = [1000, 2000]
ray_count = 2000
seed = 5
"""


def counts(path):
    """Per benchmark: the set of (trace, build) counts over its repetitions."""
    out = {}
    for e in json.loads(path.read_text())["benchmarks"]:
        if e["run_type"] == "iteration":
            out.setdefault(e["run_name"], set()).add(
                (e["trace_instructions_per_ray"], e["build_instructions_per_triangle"], e["triangles"]))
    return out


@pytest.fixture(scope="module")
def two_runs(raybench_bin, tmp_path_factory):
    folder = tmp_path_factory.mktemp("instructions")
    return [bench(raybench_bin, folder, f"run-{i}", SWEEP, folder / "cache", flags=COUNTED) for i in range(2)]


def test_every_repetition_carries_one_count_that_the_next_run_repeats(two_runs):
    first, second = map(counts, two_runs)
    assert len(first) == 12 and first.keys() == second.keys()
    for name, values in first.items():
        assert len(values) == 1, (name, values)  # one count, on every repetition
        (trace, build, _), = values
        (trace2, build2, _), = second[name]
        assert trace > 0 and build > 0
        # Measured here: most repeat exactly; malloc's state moves some by under 0.05%.
        assert abs(trace2 / trace - 1) < 0.001 and abs(build2 / build - 1) < 0.01, (name, values, second[name])
    context = json.loads(two_runs[0].read_text())["context"]
    assert context["raybench_instructions"].startswith("Valgrind-3.")


def test_thread_counts_share_the_single_threaded_count(two_runs):
    c = counts(two_runs[0])
    for name in c:
        if name.endswith("/1"):
            assert c[name] == c[name[:-1] + "2"], name


def test_brute_force_counts_grow_with_the_triangles(two_runs):
    # Brute force tests every triangle for every ray: per ray a fixed cost
    # plus one per triangle, so the count's ratio between the two sizes is
    # the triangles' (within the fixed cost's share).
    c = counts(two_runs[0])
    (small, _, n_small), = c["ball/1000/random/brute/closest/1"]
    (big, _, n_big), = c["ball/2000/random/brute/closest/1"]
    assert abs((big / small) / (n_big / n_small) - 1) < 0.02, (small, n_small, big, n_big)


def shorter(sweep):
    """The trial's sweep on a smaller scene, timed briefly: the counts need no repetitions."""
    return (sweep.replace("repetitions = 5", "repetitions = 2").replace("min_time = 0.05", "min_time = 0.01")
            .replace("ray_count = 20000", "ray_count = 4000").replace("tris = 20000", "tris = 5000"))


SHORTER_NAMES = {k.replace("/20000/", "/5000/"): v.replace("/20000/", "/5000/") for k, v in RENAMED.items()}


@pytest.fixture(scope="module")
def counted_runs(raybench_bin, tmp_path_factory):
    """Three identical counted runs of the trial's nightly for a history, a
    fourth beside a busy process, and the costlier work under their names."""
    folder = tmp_path_factory.mktemp("counted")
    cache = folder / "cache"
    nightly = shorter(NIGHTLY)
    history = [bench(raybench_bin, folder, f"same-{i}", nightly, cache, flags=COUNTED) for i in range(3)]
    db = folder / "history.sqlite"
    for run in history:
        reports_cli("history", "add", run, "--db", db)
    return {"db": db, "busy": busy_bench(raybench_bin, folder, "busy", nightly, cache, flags=COUNTED),
            "costlier": renamed_run(raybench_bin, folder, "costlier", shorter(COSTLIER), SHORTER_NAMES, cache,
                                    flags=COUNTED)}


def test_a_busy_machine_is_no_regression_in_instructions(counted_runs):
    r = reports_cli("history", "check", counted_runs["busy"], "--db", counted_runs["db"], ok=False)
    assert r.returncode == 0 and not flagged(r.stdout), r.stdout
    assert "metric auto: instructions" in r.stdout


@pytest.mark.parametrize("metric", [None, "instructions"])
def test_costlier_tracing_and_building_are_flagged_in_instructions(counted_runs, metric):
    chosen = ("--metric", metric) if metric else ()
    r = reports_cli("history", "check", counted_runs["costlier"], "--db", counted_runs["db"], *chosen, ok=False)
    assert r.returncode == 1, r.stdout + r.stderr
    slower = SHORTER_NAMES["ball/5000/random/bvh:split=median/closest/1"]
    speed = {row[0]: row for row in speed_rows(r.stdout)}
    assert speed[slower][1] == "instructions" and float(speed[slower][4].rstrip("%")) > 1, r.stdout
    # A kd-tree's SAH build under the median BVH's name: more instructions per triangle.
    bigger = SHORTER_NAMES["ball/5000/random/kdtree:split=sah,ct=15/closest/1"]
    assert (bigger, "build_instructions_per_triangle") in {(row[0], row[1]) for row in counter_rows(r.stdout)}


def test_without_valgrind_the_flag_is_a_one_line_error(raybench_bin, tmp_path):
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "res.json"
    r = subprocess.run([str(raybench_bin), "bench", "--config", str(tmp_path / "s.toml"), "--out", str(out),
                        "--cache", str(tmp_path / "cache"), "--instructions"],
                       capture_output=True, text=True, env={**os.environ, "PATH": str(tmp_path)})
    assert r.returncode == 1, r.stderr
    last = r.stderr.strip().splitlines()[-1]
    assert last.startswith("raybench: error: bench --instructions: cannot start valgrind"), r.stderr
    assert not out.exists()

