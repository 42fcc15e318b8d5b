"""`python3 -m reports advise` on a synthetic results file whose best answer
is known by construction, and its refusals."""

import json

import pytest

from test_reports import reports_cli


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


def results_file(tmp_path, entries, context=None, block=None, name="results.json"):
    path = tmp_path / name
    data = {"context": {"machine_fingerprint": "x", **(context or {})}, "benchmarks": entries}
    if block is not None:
        data["raybench"] = block
    path.write_text(json.dumps(data))
    return path


def advise(*args, ok=True):
    return reports_cli("advise", *args, ok=ok)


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


def test_few_rays_pick_the_cheap_build_many_rays_the_fast_trace(results):
    # 1e4 rays: grid costs 0.001 + 0.01 s, bvh 0.5 + 0.001 s.
    r = advise("--results", results, "--scene", "s", "--rays", "1e4")
    assert chosen(r.stdout) == "grid:res=8"
    assert "runner-up" in r.stdout and "bvh:split=sah-binned" in r.stdout
    # 1e8 rays: grid 100 s, bvh 10.5 s.
    r = advise("--results", results, "--scene", "s", "--rays", "1e8")
    assert chosen(r.stdout) == "bvh:split=sah-binned"


def test_inaccurate_configurations_lose_with_their_reason(results):
    # The kd-tree is the fastest by far but misses 1% of rays.
    r = advise("--results", results, "--scene", "s", "--rays", "1e9", "--max-error", "0.001")
    assert chosen(r.stdout) == "bvh:split=sah-binned"
    kd = next(l for l in r.stdout.splitlines() if l.startswith("kdtree:split=sah"))
    assert "too inaccurate" in kd
    # Allowing 1% error, it wins.
    r = advise("--results", results, "--scene", "s", "--rays", "1e9", "--max-error", "0.01")
    assert chosen(r.stdout) == "kdtree:split=sah"
    assert "not measured" in r.stdout and "embree" in r.stdout


def test_the_query_selects_its_own_results(results):
    r = advise("--results", results, "--scene", "s", "--query", "any")
    assert chosen(r.stdout) == "bvh:split=sah-binned"
    assert "grid:res=8" not in r.stdout  # measured for closest only


def test_impossible_requirements_and_bad_input_are_refused(results, tmp_path):
    only_bad = results_file(tmp_path, [entry("t", "kdtree:split=sah", 1e8, 0.1, misses=5)])
    r = advise("--results", only_bad, "--scene", "t", "--max-error", "0", ok=False)
    assert r.returncode == 1 and "nothing measured for scene 't' meets --max-error 0" in r.stderr
    r = advise("--results", results, "--scene", "nosuch", ok=False)
    assert r.returncode == 1 and "no results for scene 'nosuch'" in r.stderr
    garbage = tmp_path / "g.json"
    garbage.write_text("{not json")
    r = advise("--results", garbage, "--scene", "s", ok=False)
    assert r.returncode == 1 and "g.json" in r.stderr
    two_sizes = results_file(tmp_path, [entry("u", "grid:res=8", 1e6, 0.1, tris=10),
                                        entry("u", "grid:res=8", 1e6, 0.1, tris=20)])
    r = advise("--results", two_sizes, "--scene", "u", ok=False)
    assert r.returncode == 1 and "--tris" in r.stderr
    assert chosen(advise("--results", two_sizes, "--scene", "u", "--tris", "20").stdout) == "grid:res=8"


def test_a_scenes_declared_needs_are_its_defaults(tmp_path):
    entries = []
    for rep in range(3):
        entries.append(entry("s", "grid:res=8", 1e6, 0.001, rep=rep))
        entries.append(entry("s", "bvh:split=sah-binned", 1e7, 0.5, rep=rep))
        entries.append(entry("s", "kdtree:split=sah", 2e8, 0.1, misses=10, rep=rep))
    # The sweep said: many rays, a little error is fine -> the kd-tree.
    path = results_file(tmp_path, entries, {"needs:s": "query=closest,max_error=0.05,rays=1e9"})
    r = advise("--results", path, "--scene", "s")
    assert chosen(r.stdout) == "kdtree:split=sah" and "1e+09 rays" in r.stdout
    # A flag on the command line overrides the declared need.
    assert chosen(advise("--results", path, "--scene", "s", "--max-error", "0").stdout) == "bvh:split=sah-binned"
    assert chosen(advise("--results", path, "--scene", "s", "--rays", "1e3").stdout) == "grid:res=8"


def test_simplified_meshes_compete_with_the_full_one(tmp_path):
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
    at = lambda e: advise("--results", path, "--scene", "s", "--rays", "1e7", "--max-error", e).stdout
    # No error allowed: only the full mesh (costs 1 + 10 s).
    out = at("0")
    assert chosen(out) == "bvh:split=sah-binned" and "simplified" not in out.splitlines()[1]
    # 0.1% of rays and of the diagonal: the half mesh (0.5 + 5 s); the tenth
    # errs on 2% of its rays.
    out = at("0.001")
    assert "simplified to 0.5" in out.splitlines()[1]
    tenth = next(l for l in out.splitlines() if l.startswith("bvh") and " 0.1 " in l)
    assert "too inaccurate" in tenth
    # 2% of rays but the tenth's hits lie 0.3% of the diagonal away: still in.
    assert "simplified to 0.1" in at("0.03").splitlines()[1]
    # Its hit distance alone rules it out when rays agree within the budget.
    entries = [entry("t", "bvh:split=sah-binned", 1e6, 1.0, rep=r) for r in range(3)] + [
        entry("t@0.1", "bvh:split=sah-binned", 5e6, 0.1, distance=3e-3, simplify=0.1, rep=r) for r in range(3)]
    path = results_file(tmp_path, entries)
    out = advise("--results", path, "--scene", "t", "--rays", "1e7", "--max-error", "0.001").stdout
    assert "simplified" not in out.splitlines()[1]
    assert "p99 hit distance" in next(l for l in out.splitlines() if l.startswith("bvh") and " 0.1 " in l)
    # Naming the ratio asks for that mesh alone.
    out = advise("--results", path, "--scene", "t@0.1", "--rays", "1e7", "--max-error", "0.01").stdout
    assert "simplified to 0.1" in out.splitlines()[1] and len([l for l in out.splitlines() if l.startswith("bvh")]) == 1


def test_refusals_name_the_query_threads_or_size_that_has_no_results(results, tmp_path):
    r = advise("--results", results, "--scene", "s", "--threads", "2", ok=False)
    assert r.returncode == 1 and "scene 's' has no closest results with 2 thread(s)" in r.stderr
    only_closest = results_file(tmp_path, [entry("v", "grid:res=8", 1e6, 0.1)], name="v.json")
    r = advise("--results", only_closest, "--scene", "v", "--query", "any", ok=False)
    assert r.returncode == 1 and "scene 'v' has no any results with 1 thread(s)" in r.stderr
    r = advise("--results", results, "--scene", "s", "--tris", "5", ok=False)
    assert r.returncode == 1 and "scene 's' has no results at 5 triangles (measured: 1000)" in r.stderr
    r = advise("--results", tmp_path / "nosuch.json", "--scene", "s", ok=False)
    assert r.returncode == 1 and "nosuch.json: cannot read" in r.stderr
    # Bad flags are argparse's usage errors.
    for flags in (["--max-error", "2"], ["--rays", "0"], ["--query", "some"], ["--threads", "0"], ["--tris", "-1"]):
        r = advise("--results", results, "--scene", "s", *flags, ok=False)
        assert r.returncode == 2 and flags[0] in r.stderr, flags
    r = reports_cli("advise", "--scene", "s", ok=False)
    assert r.returncode == 2 and "--results" in r.stderr


def traits(spec, family, kernel="mt", watertight=False):
    return {"canonical": spec, "family": family, "in_house": True, "watertight": watertight, "kernel": kernel,
            "robust": True}


def test_the_raybench_block_gives_needs_and_families(tmp_path):
    """Results that carry the `raybench` block: the scene's needs and the
    registry's families come from it, not from the context or the names."""
    entries = []
    for rep in range(3):
        entries.append(entry("s", "grid:res=8", 1e6, 0.001, rep=rep))
        entries.append(entry("s", "bvh:split=sah-binned", 1e7, 0.5, rep=rep))
        entries.append(entry("s", "kdtree:split=sah", 2e8, 0.1, misses=10, rep=rep))
        entries.append(entry("s@0.5", "kdtree:split=sah", 3e8, 0.05, misses=10, distance=0.2, simplify=0.5, rep=rep))
    block = {"families": ["brute", "grid", "kdtree", "bvh", "octree", "embree", "cgal"],
             "accelerators": {"grid:res=8": traits("grid:res=8,lambda=4,insert=sat,kernel=mt", "grid"),
                              "bvh:split=sah-binned": traits("bvh:split=sah-binned,bins=16", "bvh"),
                              "kdtree:split=sah": traits("kdtree:split=sah,kernel=mt", "kdtree")},
             "scenes": {"s": {"needs": {"max_error": 0.05, "rays": 1e9}}}}
    # The context's needs:<scene> strings are the old files' stand-in for the block, which wins.
    path = results_file(tmp_path, entries, {"needs:s": "query=any,max_error=0,rays=1e3"}, block)
    out = advise("--results", path, "--scene", "s").stdout
    assert chosen(out) == "kdtree:split=sah" and "1e+09 rays" in out and "closest hits" in out
    assert "error at most 0.05" in out
    not_measured = [l.split()[0] for l in out.splitlines() if "not measured" in l]
    assert not_measured == ["brute", "octree", "embree", "cgal"]  # the block's families, in its order
    # scene@ratio has its scene's needs: the half mesh errs by 0.2 of the diagonal.
    out = advise("--results", path, "--scene", "s@0.5", ok=False)
    assert out.returncode == 1 and "meets --max-error 0.05" in out.stderr and "errs by 0.2" in out.stderr
    # An old file without the block: the registry's families of then.
    old = results_file(tmp_path, entries[:3])
    not_measured = [l.split()[0] for l in advise("--results", old, "--scene", "s").stdout.splitlines()
                    if "not measured" in l]
    assert not_measured == ["brute", "embree", "cgal"]


def test_the_margin_is_judged_against_the_repetitions_spread(tmp_path):
    def file(gap):
        """Two configurations whose rates differ by `gap`, each repetition within 3% of its median."""
        entries = [entry("s", spec, rate * noise, 0.0, rep=rep)
                   for rep, noise in enumerate([1.0, 0.97, 1.03])
                   for spec, rate in (("bvh:split=sah-binned", 1e7), ("bvh:split=median", 1e7 / (1 + gap)))]
        return results_file(tmp_path, entries, name=f"gap{gap}.json")

    close = advise("--results", file(0.02), "--scene", "s", "--rays", "1e6").stdout
    margin = next(l for l in close.splitlines() if "margin over the runner-up" in l)
    assert "+2.0%" in margin and "WITHIN the spread" in margin and "another run may choose" in margin
    far = advise("--results", file(0.5), "--scene", "s", "--rays", "1e6").stdout
    margin = next(l for l in far.splitlines() if "margin over the runner-up" in l)
    assert "+50.0%" in margin and "beyond the spread" in margin
