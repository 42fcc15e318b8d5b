"""`raybench bench` and `python3 -m reports merge` through the real CLI:
Google Benchmark's JSON schema, accuracy counters, shards, merge refusals,
and Google Benchmark's own tools/compare.py reading raybench's results."""

import hashlib
import json
import os
import re
import resource
import shutil
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

import pytest

from test_reports import reports_cli

REPO = Path(__file__).resolve().parents[2]
COMPARE = Path("/usr/share/benchmark/compare.py")

SWEEP = """
[run]
accels = ["brute:kernel=mt", "brute:kernel=wt", "bvh:split=sah-binned", "embree:quality=medium"]
queries = ["closest", "any"]
threads = [1]
repetitions = 2
build_repetitions = 1
min_time = 0.01

[[scene]]
name = "ball"
generator = "sphere"
tris = [400]
rays = "random"
ray_count = 300
seed = 5
"""

COUNTERS = ["rays_per_second", "build_seconds", "memory_bytes", "bytes_per_triangle", "misses", "false_hits",
            "wrong_prim", "max_rel_t_error", "p99_rel_t_error"]


def run_bench(cli, tmp_path, sweep_text, *extra, name="results.json"):
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(sweep_text)
    out = tmp_path / name
    cli("bench", "--config", sweep, "--out", out, "--cache", tmp_path / "cache", *extra)
    return json.loads(out.read_text())


@pytest.fixture(scope="module")
def results(cli, tmp_path_factory):
    return run_bench(cli, tmp_path_factory.mktemp("bench"), SWEEP)


def git(*args):
    r = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else None


def test_context_names_the_compiled_commit_and_isas(results):
    """The commit is fixed when raybench is built, so it names the code that
    ran; HEAD at run time is added only where it moved on since."""
    context = results["context"]
    commit = context["raybench_commit"]
    head = git("rev-parse", "HEAD")
    if head is None:
        assert commit == "unknown" and "raybench_head_at_run" not in context
        return
    assert re.fullmatch(r"[0-9a-f]{40}(-dirty)?", commit), commit
    if commit.split("-")[0] == head:
        assert "raybench_head_at_run" not in context
    else:
        assert context["raybench_head_at_run"] == head
    assert context["raybench_isa"] in ("x86-64", "x86-64-v2", "x86-64-v3", "x86-64-v4")
    assert context["embree_isa"] in ("sse2", "sse4.2", "avx", "avx2", "avx512")


def test_json_follows_google_benchmarks_schema(results):
    context = results["context"]
    for key in ["date", "num_cpus", "caches", "raybench_commit", "sweep_sha256", "raybench_compiler",
                "raybench_cxx_flags", "raybench_isa", "cpu_model", "machine_fingerprint", "embree_version",
                "embree_isa", "cgal_version", "openmesh_version"]:
        assert key in context, key
    assert len(context["sweep_sha256"]) == 64
    benchmarks = results["benchmarks"]
    names = {b["run_name"] for b in benchmarks}
    assert len(names) == 4 * 2
    assert "ball/400/random/bvh:split=sah-binned/closest/1" in names
    for b in benchmarks:
        assert b["run_type"] in ("iteration", "aggregate")
        assert isinstance(b["real_time"], (int, float)) and b["real_time"] > 0
        assert b["time_unit"] == "ms"
        if b["run_type"] == "aggregate":
            assert b["aggregate_name"] in ("mean", "median", "stddev", "cv")
            continue
        for counter in COUNTERS:
            assert counter in b, (b["name"], counter)
        assert b["rays_per_second"] > 0
        assert b["memory_bytes"] > 0
    iterations = [b for b in benchmarks if b["run_type"] == "iteration"]
    assert len(iterations) == 4 * 2 * 2  # two repetitions each
    # The counting traversal exists for in-house structures only.
    bvh = next(b for b in iterations if b["run_name"].startswith("ball/400/random/bvh"))
    assert bvh["nodes_per_ray"] > 0 and bvh["tris_per_ray"] > 0
    assert "sah_cost" in bvh


def test_accuracy_counters_against_the_reference(results):
    iterations = [b for b in results["benchmarks"] if b["run_type"] == "iteration"]
    # On random rays every structure agrees with the double reference up to
    # rays that graze an edge; the watertight kernel in float is exact here.
    for b in iterations:
        assert b["misses"] + b["false_hits"] + b["wrong_prim"] <= 3, b["name"]
        assert b["max_rel_t_error"] < 1e-4, b["name"]
    wt = [b for b in iterations if "kernel=wt" in b["run_name"] and b["run_name"].endswith("/closest/1")]
    assert wt and all(b["misses"] == 0 and b["false_hits"] == 0 for b in wt)


def strict_json(path):
    """The file as JSON, refusing the bare NaN and Infinity strict JSON lacks."""
    def refuse(word):
        raise AssertionError(f"{path}: bare {word}")
    return json.loads(Path(path).read_text(), parse_constant=refuse)


def test_shards_merge_to_the_unsharded_benchmark_set(cli, tmp_path, results):
    a = run_bench(cli, tmp_path, SWEEP, "--shard", "1/3", name="a.json")
    b = run_bench(cli, tmp_path, SWEEP, "--shard", "2/3", name="b.json")
    c = run_bench(cli, tmp_path, SWEEP, "--shard", "3/3", name="c.json")
    names = [{x["run_name"] for x in r["benchmarks"]} for r in (a, b, c)]
    assert not (names[0] & names[1]) and not (names[1] & names[2]) and not (names[0] & names[2])
    # The real entry point, as scripts/sweep runs it: from the repository root.
    r = subprocess.run([sys.executable, "-m", "reports", "merge", tmp_path / "a.json", tmp_path / "b.json",
                        tmp_path / "c.json", "--out", tmp_path / "all.json"], cwd=REPO, capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    merged = strict_json(tmp_path / "all.json")
    key = lambda r: sorted((x["name"], x["run_type"], x.get("aggregate_name", "")) for x in r["benchmarks"])
    assert key(merged) == key(results)
    assert merged["context"]["shard"] == "merged from 3 files"
    assert {k: v for k, v in merged["context"].items() if k != "shard"} == \
        {k: v for k, v in a["context"].items() if k != "shard"}
    # Each shard describes its own structures; together they describe the run's.
    if "raybench" in results:
        assert merged["raybench"] == results["raybench"]
    # Still Google Benchmark's format: its compare.py reads the merged file.
    r = google_compare(tmp_path / "all.json", tmp_path / "a.json")
    assert r.returncode == 0, r.stderr


def merge(*args):
    return reports_cli("merge", *map(str, args), ok=False)


def test_merge_refuses_mixed_machines_and_duplicates(tmp_path, results):
    a = tmp_path / "a.json"
    a.write_text(json.dumps(results))
    other = json.loads(json.dumps(results))
    other["context"]["machine_fingerprint"] = "0000000000000000"
    b = tmp_path / "b.json"
    b.write_text(json.dumps(other))
    out = tmp_path / "all.json"
    r = merge(a, b, "--out", out)
    assert r.returncode == 1 and "another machine" in r.stderr and not out.exists()
    r = merge(a, a, "--out", out)
    assert r.returncode == 1 and "already in an earlier file" in r.stderr and not out.exists()


def halves(results, tmp_path):
    """The results split in two shard files by benchmark (a and b)."""
    names = sorted({e["run_name"] for e in results["benchmarks"]})
    paths = []
    for part, half in (("a", names[::2]), ("b", names[1::2])):
        data = json.loads(json.dumps(results))
        data["benchmarks"] = [e for e in data["benchmarks"] if e["run_name"] in half]
        paths.append(tmp_path / f"{part}.json")
        paths[-1].write_text(json.dumps(data))
    return paths


def test_merge_refuses_other_sweeps_and_unreadable_files_and_keeps_the_old_output(tmp_path, results):
    a, b = halves(results, tmp_path)
    out = tmp_path / "all.json"
    out.write_text("the previous merge")
    other = json.loads(b.read_text())
    other["context"]["sweep_sha256"] = "0" * 64
    c = tmp_path / "c.json"
    c.write_text(json.dumps(other))
    r = merge(a, c, "--out", out)
    assert r.returncode == 1 and "c.json: from another sweep file than" in r.stderr
    garbage = tmp_path / "g.json"
    garbage.write_text("{not json")
    r = merge(a, garbage, "--out", out)
    assert r.returncode == 1 and "g.json: not JSON" in r.stderr
    garbage.write_text(json.dumps({"benchmarks": []}))
    r = merge(a, garbage, "--out", out)
    assert r.returncode == 1 and "g.json: not a Google Benchmark result file" in r.stderr
    r = merge(a, tmp_path / "nosuch.json", "--out", out)
    assert r.returncode == 1 and "nosuch.json: cannot read" in r.stderr
    assert out.read_text() == "the previous merge"  # every refusal left it alone
    assert [f.name for f in tmp_path.iterdir() if ".tmp" in f.name] == []
    # A bad flag is argparse's usage error.
    assert merge(a, b).returncode == 2 and "--out" in merge(a, b).stderr


def test_merge_joins_the_raybench_blocks_and_writes_strict_json(tmp_path, results):
    a, b = halves(results, tmp_path)
    block = {"families": ["brute", "grid", "kdtree", "bvh", "embree", "cgal"],
             "accelerators": {}, "scenes": {"ball": {"needs": {"query": "closest"}}}}
    for path, spec in ((a, "bvh:split=sah-binned"), (b, "brute:kernel=wt")):
        data = json.loads(path.read_text())
        data["raybench"] = json.loads(json.dumps(block))
        data["raybench"]["accelerators"][spec] = {"canonical": spec, "family": spec.split(":")[0],
                                                  "in_house": True, "watertight": False, "kernel": "mt",
                                                  "robust": True}
        data["benchmarks"][0]["max_rel_t_error"] = float("nan")  # as Google Benchmark's aggregates may have
        path.write_text(json.dumps(data))
    out = tmp_path / "all.json"
    assert merge(a, b, "--out", out).returncode == 0
    merged = strict_json(out)
    assert sorted(merged["raybench"]["accelerators"]) == ["brute:kernel=wt", "bvh:split=sah-binned"]
    assert merged["raybench"]["scenes"] == block["scenes"]
    assert merged["benchmarks"][0]["max_rel_t_error"] is None
    # Blocks that disagree come from different raybench builds.
    data = json.loads(b.read_text())
    data["raybench"]["families"].append("octree")
    b.write_text(json.dumps(data))
    r = merge(a, b, "--out", tmp_path / "x.json")
    assert r.returncode == 1 and "families differ" in r.stderr and not (tmp_path / "x.json").exists()
    del data["raybench"]
    b.write_text(json.dumps(data))
    r = merge(a, b, "--out", tmp_path / "x.json")
    assert r.returncode == 1 and "another raybench" in r.stderr


def test_bad_sweeps_fail_before_running(cli, tmp_path):
    sweep = tmp_path / "bad.toml"
    sweep.write_text(SWEEP.replace('"bvh:split=sah-binned"', '"bvh:split=foo"'))
    out = tmp_path / "r.json"
    r = cli("bench", "--config", sweep, "--out", out, "--cache", tmp_path / "cache", ok=False)
    assert r.returncode == 1
    assert "bad.toml:3:" in r.stderr and "bad value 'foo' for 'split'" in r.stderr
    assert r.stdout == "" and not out.exists()


def test_progress_goes_to_stderr_only(cli, tmp_path):
    sweep = tmp_path / "s.toml"
    sweep.write_text(SWEEP)
    r = cli("bench", "--config", sweep, "--filter", "bvh", "--cache", tmp_path / "cache")
    assert "[1/4 " in r.stderr and "[4/4 " in r.stderr  # two benchmarks, two repetitions each
    assert "elapsed" not in r.stdout and "ball/400/random/bvh" in r.stdout
    # The console shows each benchmark's median and spread, not its
    # repetitions, when its last repetition has run.
    rows = [line.split()[0] for line in r.stdout.splitlines() if line.startswith("ball/")]
    names = [f"ball/400/random/bvh:split=sah-binned/{q}/1" for q in ("closest", "any")]
    assert sorted(zip(rows[::2], rows[1::2])) == sorted((f"{n}_median", f"{n}_cv") for n in names)
    assert "nan" not in r.stdout
    # Google Benchmark's context is stated beside its table; stderr has only
    # raybench's own progress lines.
    assert "Run on (" in r.stdout and all(line.startswith(("[", "done")) for line in r.stderr.splitlines()), r.stderr


def progress_order(stderr):
    return [line.split("] ", 1)[1] for line in stderr.splitlines() if line.startswith("[")]


def test_repetitions_are_interleaved_in_an_order_the_results_record(cli, tmp_path, results):
    # The repetitions' statistics are the ones Google Benchmark computes, over
    # repetitions that ran apart: recomputed here from the iteration entries.
    iterations = {}
    for b in results["benchmarks"]:
        if b["run_type"] == "iteration":
            iterations.setdefault(b["run_name"], []).append(b)
    for b in results["benchmarks"]:
        reps = iterations[b["run_name"]]
        assert [r["repetition_index"] for r in reps] == list(range(len(reps))) == list(range(b["repetitions"]))
        if b["run_type"] == "aggregate":
            times = [r["real_time"] for r in reps]
            expected = {"mean": statistics.mean(times), "median": statistics.median(times),
                        "stddev": statistics.stdev(times), "cv": statistics.stdev(times) / statistics.mean(times)}
            assert b["real_time"] == pytest.approx(expected[b["aggregate_name"]], rel=1e-6), b["name"]
    # A run without a seed records the one it drew; given it, a run repeats the order.
    sweep = tmp_path / "s.toml"
    sweep.write_text(SWEEP.replace("repetitions = 2", "repetitions = 3"))
    first = cli("bench", "--config", sweep, "--filter", "brute", "--out", tmp_path / "a.json",
                "--cache", tmp_path / "cache")
    seed = json.loads((tmp_path / "a.json").read_text())["context"]["raybench_order_seed"]
    again = cli("bench", "--config", sweep, "--filter", "brute", "--order-seed", seed, "--cache", tmp_path / "cache")
    order = progress_order(first.stderr)
    assert order == progress_order(again.stderr)
    assert sorted(order) == sorted(3 * [f"ball/400/random/brute:kernel={k}/{q}/1" for k in ("mt", "wt")
                                        for q in ("closest", "any")])


THREADS = """
[run]
accels = ["embree:quality=medium", "bvh:split=sah-binned"]
queries = ["closest"]
threads = [1, 2]
repetitions = 3
build_repetitions = 1
min_time = 0.02

[[scene]]
name = "ball"
generator = "sphere"
tris = [2_000]
rays = "random"
ray_count = 20_000
seed = 5
"""


def test_two_thread_repetitions_trace_on_two_threads_after_an_embree_device_of_one(cli, tmp_path):
    # Making an Embree device limits the whole process to the device's
    # threads while it lives. In the order of seed 1 the one-thread Embree
    # structure is made after the baseline (of two threads, the sweep's most)
    # and before two repetitions of each two-thread benchmark: kept for its
    # next repetition, it held them all to one thread.
    assert os.cpu_count() >= 2, "two threads need two cores"
    sweep = tmp_path / "threads.toml"
    sweep.write_text(THREADS)
    r = cli("bench", "--config", sweep, "--order-seed", "1", "--out", tmp_path / "r.json", "--cache", tmp_path / "cache")
    order = progress_order(r.stderr)
    one_thread = order.index("ball/2000/random/embree:quality=medium/closest/1")
    assert 0 < one_thread and sorted(name for name in order[one_thread:] if name.endswith("/2")) == [
        f"ball/2000/random/{spec}/closest/2" for spec in ("bvh:split=sah-binned", "embree:quality=medium")
        for _ in range(2)], order
    repetitions = [e for e in json.loads((tmp_path / "r.json").read_text())["benchmarks"] if e["run_type"] == "iteration"]
    assert len(repetitions) == 12
    assert [(e["run_name"], e["trace_threads"]) for e in repetitions] == [
        (e["run_name"], e["threads"]) for e in repetitions]


def test_simplified_meshes_are_scored_against_the_full_mesh(cli, tmp_path):
    sweep = SWEEP.replace('accels = ["brute:kernel=mt", "brute:kernel=wt", "bvh:split=sah-binned", "embree:quality=medium"]',
                          'accels = ["bvh:split=sah-binned"]')
    sweep = sweep.replace('queries = ["closest", "any"]', 'queries = ["closest"]')
    sweep = sweep.replace("tris = [400]", "tris = [4000]\nset = { bumps = 0.1 }\nsimplify = [1, 0.1]")
    sweep = sweep.replace("ray_count = 300", "ray_count = 2000")
    results = run_bench(cli, tmp_path, sweep)
    rows = {b["run_name"]: b for b in results["benchmarks"] if b["run_type"] == "iteration"}
    full = rows["ball/4000/random/bvh:split=sah-binned/closest/1"]
    coarse = rows["ball@0.1/4000/random/bvh:split=sah-binned/closest/1"]
    assert full["simplify"] == 1 and coarse["simplify"] == pytest.approx(0.1)
    assert "p99_hit_distance" not in full
    # A tenth of the triangles moves hit points (relative to the diagonal) and
    # flips some rays near the silhouette, but only a little.
    assert 0 < coarse["p99_hit_distance"] < 0.05
    assert coarse["max_hit_distance"] >= coarse["p99_hit_distance"]
    assert coarse["misses"] + coarse["false_hits"] < 0.1 * coarse["rays"]
    # Counts and memory are those of the structure's own, coarser mesh.
    assert abs(coarse["triangles"] - 0.1 * full["triangles"]) <= 0.05 * 0.1 * full["triangles"]
    assert coarse["memory_bytes"] < 0.2 * full["memory_bytes"]
    assert full["misses"] + full["false_hits"] + full["wrong_prim"] <= 3


def test_accuracy_counters_see_the_leaks_of_a_kernel_that_is_not_watertight(cli, tmp_path):
    # The closed-sphere leak scene: every ray from the centre passes exactly
    # through a vertex or an edge midpoint, so every miss is a leak.
    sweep = SWEEP.replace("tris = [400]", "tris = [2000]").replace('rays = "random"',
                                                                      'rays = "inside"\nray_set = { aim = "features" }')
    sweep = sweep.replace('queries = ["closest", "any"]', 'queries = ["closest"]').replace("ray_count = 300",
                                                                                        "ray_count = 4000")
    results = run_bench(cli, tmp_path, sweep)
    rows = {b["label"]: b for b in results["benchmarks"] if b["run_type"] == "iteration"}
    assert rows["brute:kernel=mt"]["misses"] > 0
    assert rows["brute:kernel=wt"]["misses"] == 0 and rows["brute:kernel=wt"]["false_hits"] == 0
    assert rows["bvh:split=sah-binned,bins=16,leaf=4,kernel=mt,robust=1,width=2,inflight=1"]["misses"] > 0


def google_compare(a, b):
    if not COMPARE.is_file():
        pytest.fail(f"{COMPARE} missing: Debian's libbenchmark-tools provides it (scripts/setup installs it)",
                    pytrace=False)
    return subprocess.run(["python3", str(COMPARE), "benchmarks", str(a), str(b)], capture_output=True, text=True,
                          timeout=120)


def test_google_benchmark_compare_reads_two_result_files(results, tmp_path):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps(results))
    b.write_text(json.dumps(results))
    r = google_compare(a, b)
    assert r.returncode == 0, r.stderr
    assert "ball/400/random/bvh:split=sah-binned/closest/1" in r.stdout


# ---------------------------------------------------------------------------
# Faults: nothing a user had is lost, and one failing scene loses no other result.

LONG = SWEEP.replace("repetitions = 2", "repetitions = 50").replace("min_time = 0.01", "min_time = 0.2")


def old_results(tmp_path):
    out = tmp_path / "results.json"
    out.write_text('{"an": "earlier run"}\n')
    return out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_a_signal_leaves_the_old_results_and_no_temporary_file(raybench_bin, tmp_path, sig):
    out = old_results(tmp_path)
    (tmp_path / "long.toml").write_text(LONG)
    # The signal's default action restored: a shell that starts pytest in the
    # background has the child ignore SIGINT, and raybench leaves an ignored
    # signal ignored (as nohup wants).
    bench = subprocess.Popen([raybench_bin, "bench", "--config", tmp_path / "long.toml", "--out", out,
                              "--cache", tmp_path / "cache"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             text=True, preexec_fn=lambda: signal.signal(sig, signal.SIG_DFL))
    for line in bench.stderr:  # stopped once the scenes are made and the first benchmark has begun
        if line.startswith("[1/"):
            break
    time.sleep(0.5)
    bench.send_signal(sig)
    bench.communicate(timeout=60)
    assert bench.returncode == -sig
    assert out.read_text() == '{"an": "earlier run"}\n'
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cache", "long.toml", "results.json"]


@pytest.mark.parametrize("room", [0, 4096])
def test_a_write_that_fails_is_an_error_naming_the_file_and_keeps_the_old_results(raybench_bin, cli, tmp_path, room):
    # A file-size limit makes the write fail as a full disk does (EFBIG for
    # ENOSPC), with no privileges needed; the scene cache is filled first.
    run_bench(cli, tmp_path, SWEEP, "--filter", "bvh")
    out = old_results(tmp_path)

    def limit_file_size():
        resource.setrlimit(resource.RLIMIT_FSIZE, (room, room))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit fails instead of killing

    r = subprocess.run([raybench_bin, "bench", "--config", tmp_path / "sweep.toml", "--out", out, "--cache",
                        tmp_path / "cache", "--filter", "bvh"], capture_output=True, text=True,
                       preexec_fn=limit_file_size, timeout=300)
    assert r.returncode == 1
    errors = [line for line in r.stderr.splitlines() if "error" in line]
    assert errors == [f"raybench: error: {out}: write failed (File too large)"], r.stderr
    assert out.read_text() == '{"an": "earlier run"}\n'
    assert not [p for p in tmp_path.iterdir() if ".tmp" in p.name]


def test_an_output_folder_that_does_not_exist_fails_before_anything_runs(cli, tmp_path):
    (tmp_path / "s.toml").write_text(LONG)
    r = cli("bench", "--config", tmp_path / "s.toml", "--out", tmp_path / "absent" / "r.json", ok=False)
    assert r.returncode == 1 and "absent/r.json: cannot write (No such file or directory)" in r.stderr
    assert "[1/" not in r.stderr  # refused before the first benchmark


ONE_ACCEL = SWEEP.replace('accels = ["brute:kernel=mt", "brute:kernel=wt", "bvh:split=sah-binned", "embree:quality=medium"]',
                          'accels = ["bvh:split=sah-binned"]')


# A scene that cannot be made: its name in the results, and what its error says.
BAD_SCENES = {
    "missing-mesh-file": ('\n[[scene]]\nname = "gone"\nmesh = "absent.ply"\n', "gone/0", "absent.ply: no such file"),
    # Disjoint triangles: no edge to collapse.
    "cannot-decimate": ('\n[[scene]]\nname = "gone"\ngenerator = "soup"\ntris = 200\nsimplify = 0.5\n', "gone@0.5/200",
                        "the decimater stopped at"),
}


@pytest.mark.parametrize("bad", BAD_SCENES)
def test_a_failing_scene_is_reported_first_and_the_others_are_kept(cli, tmp_path, bad):
    scene, name, why = BAD_SCENES[bad]
    (tmp_path / "s.toml").write_text(ONE_ACCEL + scene)
    out = tmp_path / "r.json"
    r = cli("bench", "--config", tmp_path / "s.toml", "--out", out, "--cache", tmp_path / "cache", ok=False)
    assert r.returncode == 1
    lines = r.stderr.splitlines()
    first = next(i for i, line in enumerate(lines) if "scene 'gone'" in line)
    assert why in lines[first] and first < min(i for i, l in enumerate(lines) if l.startswith("[1/"))
    assert lines[-1] == f"raybench: error: 2 benchmark(s) failed; the others' results are in {out}"
    data = json.loads(out.read_text())
    failed = {e["name"] for e in data["benchmarks"] if e.get("error_occurred")}
    kept = {e["run_name"] for e in data["benchmarks"] if not e.get("error_occurred")}
    assert failed == {f"{name}/random/bvh:split=sah-binned/closest/1", f"{name}/random/bvh:split=sah-binned/any/1"}
    assert kept == {"ball/400/random/bvh:split=sah-binned/closest/1", "ball/400/random/bvh:split=sah-binned/any/1"}
    assert all(why in e["error_message"] for e in data["benchmarks"] if e.get("error_occurred"))
    summary = reports_cli("table", out, "--baseline", "bvh:split=sah-binned", ok=False)
    assert summary.returncode == 0 and f"'{name}/random/bvh:split=sah-binned/closest/1' failed" in summary.stderr


RESUMABLE = SWEEP.replace('"brute:kernel=mt", "brute:kernel=wt", "bvh:split=sah-binned", "embree:quality=medium"',
                          '"bvh:split=sah-binned", "brute"').replace("repetitions = 2", "repetitions = 1")
IN_ORDER = [f"ball/400/random/{spec}/{query}/1" for spec in ("bvh:split=sah-binned", "brute")
            for query in ("closest", "any")]


def test_resume_runs_only_what_the_file_lacks_or_failed(cli, tmp_path):
    (tmp_path / "s.toml").write_text(RESUMABLE)
    out = tmp_path / "r.json"

    def bench(*extra):
        return cli("bench", "--config", tmp_path / "s.toml", "--out", out, "--cache", tmp_path / "cache", *extra,
                   ok=False)

    assert bench("--resume", "--filter", "closest").returncode == 0  # no file yet: a run like any other
    partial = json.loads(out.read_text())
    kept = [e for e in partial["benchmarks"] if e["run_name"] == IN_ORDER[0]]
    for e in partial["benchmarks"]:
        if e["run_name"] == IN_ORDER[2]:
            e.update(error_occurred=True, error_message="the machine went down")
    out.write_text(json.dumps(partial))
    r = bench("--resume")
    assert r.returncode == 0 and f"{out}: 1 of 4 benchmarks measured already, 3 to run" in r.stderr, r.stderr
    data = json.loads(out.read_text())
    assert list(dict.fromkeys(e["run_name"] for e in data["benchmarks"])) == IN_ORDER
    assert [e for e in data["benchmarks"] if e["run_name"] == IN_ORDER[0]] == kept
    assert not any(e.get("error_occurred") for e in data["benchmarks"])
    # Nothing left to run: the file stays as it is.
    before = out.read_bytes()
    r = bench("--resume")
    assert r.returncode == 0 and "4 of 4 benchmarks measured already, 0 to run" in r.stderr and "[1/" not in r.stderr
    assert out.read_bytes() == before

    # Another run's file is refused, one line naming what differs, and left as it was.
    def refused(text, *extra):
        r = bench("--resume", *extra)
        errors = r.stderr.splitlines()
        assert r.returncode == 1 and len(errors) == 1 and errors[0].startswith("raybench: error: "), r.stderr
        assert text in errors[0], r.stderr
        return r

    for key, value in [("sweep_sha256", "0" * 64), ("raybench_commit", "0123456789ab"),
                       ("machine_fingerprint", "00112233aabbccdd"), ("shard", "2/2")]:
        other = json.loads(before)
        other["context"][key] = value
        out.write_text(json.dumps(other))
        refused(f"{out}: cannot resume: {key} '{value}' differs from this run's")
        assert json.loads(out.read_text()) == other
    out.write_bytes(before)
    refused("which this run does not select", "--threads", "2")
    out.write_text("{ half a file")
    refused(f"{out}: cannot resume: not a raybench results file")
    assert out.read_text() == "{ half a file"
    r = cli("bench", "--config", tmp_path / "s.toml", "--resume", ok=False)
    assert r.returncode == 1 and "--resume requires --out" in r.stderr, r.stderr


def test_a_replaced_mesh_file_is_another_scene_to_compare(cli, tmp_path):
    sweep = ('[run]\naccels = ["bvh:split=sah-binned"]\nqueries = ["closest"]\nrepetitions = 2\nmin_time = 0.01\n\n'
             '[[scene]]\nname = "ball"\ngenerator = "sphere"\ntris = 400\nray_count = 300\n\n'
             '[[scene]]\nname = "file"\nmesh = "m.ply"\nray_count = 300\n')
    mesh = tmp_path / "m.ply"
    runs = []
    for i, generator in enumerate(["sphere", "torus"]):
        cli("gen", generator, "--tris", 400, "--out", mesh)
        runs.append(tmp_path / f"run{i}.json")
        data = run_bench(cli, tmp_path, sweep, name=runs[-1].name)
        assert data["raybench"]["scenes"]["file"]["mesh_sha256"] == hashlib.sha256(mesh.read_bytes()).hexdigest()
        assert "mesh_sha256" not in data["raybench"]["scenes"]["ball"]
        triangles = {e["triangles"] for e in data["benchmarks"]
                     if e["name"].startswith("file/0/") and e["run_type"] == "iteration"}
        assert triangles and {data["raybench"]["scenes"]["file"]["mesh_triangles"]} == triangles
    r = reports_cli("compare", *runs, ok=False)
    assert "scene 'file' is another mesh file in the two runs" in r.stdout, r.stdout
    compared = [line for line in r.stdout.splitlines() if line.startswith("| ") and "/random/" in line]
    assert compared and all(line.startswith("| ball/") for line in compared), r.stdout
    # The history keeps each run's mesh files: the torus is judged against
    # no run of the sphere (its memory alone would be a regression).
    db = tmp_path / "history.sqlite"
    reports_cli("history", "add", runs[0], "--db", db)
    r = reports_cli("history", "check", runs[1], "--db", db, ok=False)
    assert "scene 'file' is another mesh file than in 1 of the earlier run(s)" in r.stdout, r.stdout
    assert r.returncode == 0 and "| file/" not in r.stdout, r.stdout
