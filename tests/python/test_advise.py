"""`raybench advise` on a synthetic results file whose best answer is known
by construction, and its refusals."""

import json

import pytest


def entry(scene, spec, rate, build, misses=0, rays=1000, query="closest", tris=1000, rep=0, simplify=1.0,
          distance=None):
    name = f"{scene}/{tris}/random/{spec}/{query}/1"
    e = {"name": name, "run_name": name, "run_type": "iteration", "repetition_index": rep, "repetitions": 3,
         "iterations": 10, "real_time": rays / rate * 1e3, "cpu_time": rays / rate * 1e3, "time_unit": "ms",
         "rays_per_second": rate, "build_seconds": build, "rays": rays, "misses": misses, "false_hits": 0,
         "wrong_prim": 0, "label": spec, "simplify": simplify}
    if distance is not None:
        e["p99_hit_distance"] = distance
    return e


def results_file(tmp_path, entries, context=None):
    path = tmp_path / "results.json"
    path.write_text(json.dumps({"context": {"machine_fingerprint": "x", **(context or {})}, "benchmarks": entries}))
    return path




@pytest.fixture
def results(tmp_path):
    entries = []
    for rep, noise in enumerate([1.0, 0.98, 1.03]):
        entries.append(entry("s", "grid:res=8", 1e6 * noise, 0.001, rep=rep))
        entries.append(entry("s", "bvh:split=sah-binned", 1e7 * noise, 0.5, rep=rep))
        entries.append(entry("s", "kdtree:split=sah", 2e8 * noise, 0.1, misses=10, rep=rep))
        entries.append(entry("s", "bvh:split=sah-binned", 5e6 * noise, 0.5, query="any", rep=rep))
    return results_file(tmp_path, entries)


def chosen(stdout):
    line = next(l for l in stdout.splitlines() if l.strip().startswith("use "))
    return line.split()[1]


def test_few_rays_pick_the_cheap_build_many_rays_the_fast_trace(cli, results):
    # 1e4 rays: grid costs 0.001 + 0.01 s, bvh 0.5 + 0.001 s.
    r = cli("advise", "--results", results, "--scene", "s", "--rays", "1e4")
    assert chosen(r.stdout) == "grid:res=8"
    assert "runner-up" in r.stdout and "bvh:split=sah-binned" in r.stdout
    # 1e8 rays: grid 100 s, bvh 10.5 s.
    r = cli("advise", "--results", results, "--scene", "s", "--rays", "1e8")
    assert chosen(r.stdout) == "bvh:split=sah-binned"


def test_inaccurate_configurations_lose_with_their_reason(cli, results):
    # The kd-tree is the fastest by far but misses 1% of rays.
    r = cli("advise", "--results", results, "--scene", "s", "--rays", "1e9", "--max-error", "0.001")
    assert chosen(r.stdout) == "bvh:split=sah-binned"
    kd = next(l for l in r.stdout.splitlines() if l.startswith("kdtree:split=sah"))
    assert "too inaccurate" in kd
    # Allowing 1% error, it wins.
    r = cli("advise", "--results", results, "--scene", "s", "--rays", "1e9", "--max-error", "0.01")
    assert chosen(r.stdout) == "kdtree:split=sah"
    assert "not measured" in r.stdout and "embree" in r.stdout


def test_the_query_selects_its_own_results(cli, results):
    r = cli("advise", "--results", results, "--scene", "s", "--query", "any")
    assert chosen(r.stdout) == "bvh:split=sah-binned"
    assert "grid:res=8" not in r.stdout  # measured for closest only


def test_impossible_requirements_and_bad_input_are_refused(cli, results, tmp_path):
    only_bad = results_file(tmp_path, [entry("t", "kdtree:split=sah", 1e8, 0.1, misses=5)])
    r = cli("advise", "--results", only_bad, "--scene", "t", "--max-error", "0", ok=False)
    assert r.returncode == 1 and "nothing measured for scene 't' meets --max-error 0" in r.stderr
    r = cli("advise", "--results", results, "--scene", "nosuch", ok=False)
    assert r.returncode == 1 and "no results for scene 'nosuch'" in r.stderr
    garbage = tmp_path / "g.json"
    garbage.write_text("{not json")
    r = cli("advise", "--results", garbage, "--scene", "s", ok=False)
    assert r.returncode == 1 and "g.json" in r.stderr
    two_sizes = results_file(tmp_path, [entry("u", "grid:res=8", 1e6, 0.1, tris=10),
                                        entry("u", "grid:res=8", 1e6, 0.1, tris=20)])
    r = cli("advise", "--results", two_sizes, "--scene", "u", ok=False)
    assert r.returncode == 1 and "--tris" in r.stderr
    assert chosen(cli("advise", "--results", two_sizes, "--scene", "u", "--tris", "20").stdout) == "grid:res=8"


def test_a_scenes_declared_needs_are_its_defaults(cli, tmp_path):
    entries = []
    for rep in range(3):
        entries.append(entry("s", "grid:res=8", 1e6, 0.001, rep=rep))
        entries.append(entry("s", "bvh:split=sah-binned", 1e7, 0.5, rep=rep))
        entries.append(entry("s", "kdtree:split=sah", 2e8, 0.1, misses=10, rep=rep))
    # The sweep said: many rays, a little error is fine -> the kd-tree.
    path = results_file(tmp_path, entries, {"needs:s": "query=closest,max_error=0.05,rays=1e9"})
    r = cli("advise", "--results", path, "--scene", "s")
    assert chosen(r.stdout) == "kdtree:split=sah" and "1e+09 rays" in r.stdout
    # A flag on the command line overrides the declared need.
    assert chosen(cli("advise", "--results", path, "--scene", "s", "--max-error", "0").stdout) == "bvh:split=sah-binned"
    assert chosen(cli("advise", "--results", path, "--scene", "s", "--rays", "1e3").stdout) == "grid:res=8"


def test_simplified_meshes_compete_with_the_full_one(cli, tmp_path):
    # The same structure on the full mesh and on two decimations (named
    # scene@ratio by the sweep): each smaller mesh builds and traces faster but
    # disagrees with the full mesh more.
    entries = []
    for rep in range(3):
        entries.append(entry("s", "bvh:split=sah-binned", 1e6, 1.0, rep=rep))
        entries.append(entry("s@0.5", "bvh:split=sah-binned", 2e6, 0.5, misses=1, distance=2e-5, simplify=0.5,
                             rep=rep))
        entries.append(entry("s@0.1", "bvh:split=sah-binned", 5e6, 0.1, misses=20, distance=3e-3, simplify=0.1,
                             rep=rep))
    path = results_file(tmp_path, entries)
    advise = lambda e: cli("advise", "--results", path, "--scene", "s", "--rays", "1e7", "--max-error", e).stdout
    # No error allowed: only the full mesh (costs 1 + 10 s).
    out = advise("0")
    assert chosen(out) == "bvh:split=sah-binned" and "simplified" not in out.splitlines()[1]
    # 0.1% of rays and of the diagonal: the half mesh (0.5 + 5 s); the tenth
    # errs on 2% of its rays.
    out = advise("0.001")
    assert "simplified to 0.5" in out.splitlines()[1]
    tenth = next(l for l in out.splitlines() if l.startswith("bvh") and " 0.1 " in l)
    assert "too inaccurate" in tenth
    # 2% of rays but the tenth's hits lie 0.3% of the diagonal away: still in.
    assert "simplified to 0.1" in advise("0.03").splitlines()[1]
    # Its hit distance alone rules it out when rays agree within the budget.
    entries = [entry("t", "bvh:split=sah-binned", 1e6, 1.0, rep=r) for r in range(3)] + [
        entry("t@0.1", "bvh:split=sah-binned", 5e6, 0.1, distance=3e-3, simplify=0.1, rep=r) for r in range(3)]
    path = results_file(tmp_path, entries)
    out = cli("advise", "--results", path, "--scene", "t", "--rays", "1e7", "--max-error", "0.001").stdout
    assert "simplified" not in out.splitlines()[1]
    assert "p99 hit distance" in next(l for l in out.splitlines() if l.startswith("bvh") and " 0.1 " in l)
    # Naming the ratio asks for that mesh alone.
    out = cli("advise", "--results", path, "--scene", "t@0.1", "--rays", "1e7", "--max-error", "0.01").stdout
    assert "simplified to 0.1" in out.splitlines()[1] and len([l for l in out.splitlines() if l.startswith("bvh")]) == 1
