"""reports compare: a real 20% slowdown is flagged, noise alone is not;
other machines are refused unless forced; garbage exits 2."""

import json
import math
import random

import pytest

from test_reports import make_results, reports_cli, write


def compare(*args):
    return reports_cli("compare", *args, ok=False)


def slowed(data, factor, names, seed=7, noise=0.02):
    """A copy with the named benchmarks' repetitions scaled by factor, each
    with fresh noise (a new run of the same code would have its own)."""
    out = json.loads(json.dumps(data))
    rng = random.Random(seed)
    for e in out["benchmarks"]:
        if e.get("run_name") in names and e["run_type"] == "iteration":
            e["real_time"] *= factor * math.exp(rng.gauss(0, noise))
    return out


SMALL = dict(specs=["bvh:split=sah-binned", "kdtree:split=sah", "embree:quality=medium"], tris=[1000, 10000],
             threads=(1,), queries=("closest",))


@pytest.fixture
def base(tmp_path):
    return make_results(reps=6, seed=1, **SMALL)


def test_twenty_percent_slowdown_is_flagged(tmp_path, base):
    target = "sphere/10000/random/kdtree:split=sah/closest/1"
    new = slowed(make_results(reps=6, seed=2, **SMALL), 1.2, {target})
    r = compare(write(tmp_path / "a.json", base), write(tmp_path / "b.json", new))
    assert r.returncode == 1, r.stdout + r.stderr
    flagged = [ln for ln in r.stdout.splitlines() if "REGRESSION" in ln]
    assert len(flagged) == 1 and target in flagged[0]
    change = float(flagged[0].split("|")[4].strip().rstrip("%"))
    assert change == pytest.approx(20, abs=5)


def test_noise_alone_is_not_flagged(tmp_path, base):
    for seed in range(2, 6):  # fresh noise each time, same code
        r = compare(write(tmp_path / "a.json", base), write(tmp_path / "b.json", make_results(reps=6, seed=seed, **SMALL)))
        assert r.returncode == 0, r.stdout
        assert "REGRESSION" not in r.stdout


def test_three_repetitions_cannot_reach_alpha(tmp_path):
    base = make_results(reps=3, seed=1, **SMALL)
    new = slowed(make_results(reps=3, seed=2, **SMALL), 1.5, {b["run_name"] for b in base["benchmarks"]})
    r = compare(write(tmp_path / "a.json", base), write(tmp_path / "b.json", new))
    assert r.returncode == 0  # 50% slower everywhere, but p >= 0.1 > alpha
    assert "smallest p" in r.stdout and "0.1" in r.stdout


def test_other_machine_refused_unless_forced(tmp_path, base):
    other = json.loads(json.dumps(base))
    other["context"]["machine_fingerprint"] = "ffffffffffffffff"
    a, b = write(tmp_path / "a.json", base), write(tmp_path / "b.json", other)
    r = compare(a, b)
    assert r.returncode == 2 and "another machine" in r.stderr and "--force" in r.stderr
    r = compare(a, b, "--force")
    assert r.returncode == 0 and "different machines" in r.stdout


@pytest.mark.parametrize("content", ["not json {", '{"benchmarks": []}', '[1, 2]',
                                     '{"context": {}, "benchmarks": [{"name": "x", "real_time": "slow"}]}'])
def test_garbage_exits_2(tmp_path, base, content):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    r = compare(write(tmp_path / "a.json", base), bad)
    assert r.returncode == 2 and "bad.json" in r.stderr, r.stderr


def test_missing_file_and_nothing_in_common_exit_2(tmp_path, base):
    a = write(tmp_path / "a.json", base)
    r = compare(a, tmp_path / "missing.json")
    assert r.returncode == 2 and "missing.json" in r.stderr
    other = make_results(reps=3, specs=["cgal"], tris=[1000], threads=(1,), queries=("closest",))
    r = compare(a, write(tmp_path / "c.json", other))
    assert r.returncode == 2 and "no benchmark in common" in r.stderr


def failed(data, name, message="scene 'x': no such file"):
    """A copy in which benchmark `name` failed, as raybench bench writes a
    failure: one entry per repetition with error_occurred and no counters."""
    out = json.loads(json.dumps(data))
    reps = [e for e in out["benchmarks"] if e["run_name"] == name and e["run_type"] == "iteration"]
    out["benchmarks"] = [e for e in out["benchmarks"] if e["run_name"] != name] + [
        {"name": name, "family_index": 0, "per_family_instance_index": 0, "run_name": name,
         "run_type": "iteration", "repetitions": len(reps), "repetition_index": i, "threads": 1, "iterations": 0,
         "real_time": 0, "cpu_time": 0, "time_unit": "ms", "error_occurred": True, "error_message": message}
        for i in range(len(reps))]
    return out


def test_a_benchmark_that_failed_is_a_regression_not_a_missing_one(tmp_path, base):
    target = "sphere/10000/random/kdtree:split=sah/closest/1"
    r = compare(write(tmp_path / "a.json", base), write(tmp_path / "b.json", failed(base, target)))
    assert r.returncode == 1, r.stdout
    assert f"- {target}: scene 'x': no such file" in r.stdout
    assert f"| {target} | error_occurred | 0 | 1 | **REGRESSION** |" in r.stdout
    assert "in only one of the files" not in r.stdout
    # Failed in the base only: the new run measured it again, nothing to report.
    r = compare(write(tmp_path / "c.json", failed(base, target)), tmp_path / "a.json")
    assert r.returncode == 0 and "error_occurred" not in r.stdout, r.stdout


def test_the_report_names_a_benchmark_that_failed(tmp_path, base):
    from reports.html import verdict_section
    from reports.model import load_results

    target = "sphere/10000/random/kdtree:split=sah/closest/1"
    results = load_results(write(tmp_path / "b.json", failed(base, target)), warn=lambda m: None)
    assert (f"1 benchmark(s) of b.json failed and are not shown: {target} (scene &#x27;x&#x27;: no such file)"
            in verdict_section([results], None))
