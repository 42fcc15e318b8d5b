"""`python3 -m reports table`: the speed table against a baseline, checked
against the model the synthetic result file was made from."""

import math

import pytest

from test_reports import RAYS, SPECS, build_seconds, make_results, reports_cli, write


def table(*args):
    r = reports_cli("table", *args, ok=False)
    return r.returncode, r.stdout, r.stderr


def rows(text):
    """spec -> cells of its row, for every Markdown row of the text."""
    out = {}
    for line in text.splitlines():
        if line.startswith("| `"):
            cells = [c.strip() for c in line.strip("|").split("|")]
            out.setdefault(cells[0].strip("`"), []).append(cells)
    return out


@pytest.fixture(scope="module")
def results_file(tmp_path_factory):
    data = make_results(reps=5, noise=0.0, tris=[10000], threads=(1,),
                        specs=["bvh:split=sah-binned", "kdtree:split=sah", "embree:quality=medium"])
    return write(tmp_path_factory.mktemp("table") / "results.json", data)


def test_rates_and_ratios_follow_the_model(results_file):
    code, text, _ = table(results_file)
    assert code == 0
    assert "Test CPU" in text  # the context is stated with the numbers
    got = rows(text)  # three significant digits: within half a unit of the last
    assert set(got) == {"bvh:split=sah-binned", "kdtree:split=sah", "embree:quality=medium"}
    n = 10000
    for spec, [cells] in got.items():
        rate = SPECS[spec][1] / math.log10(n) ** 0.5  # make_results' model, closest query, 1 thread
        base = SPECS["embree:quality=medium"][1] / math.log10(n) ** 0.5
        assert float(cells[1]) == pytest.approx(rate / 1e6, rel=5e-3)
        assert cells[2] == f"{rate / base:.2f}×"
        assert float(cells[3]) == pytest.approx(1.5 * rate / 1e6, rel=5e-3)  # any is 1.5x in the model
        assert cells[4] == f"{rate / base:.2f}×"
        assert float(cells[5]) == pytest.approx(build_seconds(spec, n), rel=5e-3)
        assert cells[6] == f"{build_seconds('embree:quality=medium', n) / build_seconds(spec, n):.2f}×"
    assert got["embree:quality=medium"][0][7 + 1] == "–"  # no counted traversal for Embree


def test_another_baseline_and_a_missing_one(results_file):
    code, text, _ = table(results_file, "--baseline", "kdtree:split=sah")
    assert code == 0
    assert rows(text)["kdtree:split=sah"][0][2] == "1.00×"
    code, text, err = table(results_file, "--baseline", "grid:res=auto")
    assert code == 2 and text == ""
    assert "results.json" in err and "grid:res=auto" in err


def test_the_baseline_is_named_by_its_parameters_not_its_spelling(results_file):
    # `embree` and `kdtree` name the only Embree and kd-tree of the file by
    # their canonical parameters; a name that fits two is refused.
    for spelling, spec in [("embree", "embree:quality=medium"), ("embree:robust=0", "embree:quality=medium"),
                           ("kdtree", "kdtree:split=sah")]:
        code, text, _ = table(results_file, "--baseline", spelling)
        assert code == 0 and rows(text)[spec][0][2] == "1.00×", (spelling, text)
        assert f"ratios to `{spec}`" in text
    code, text, err = table(results_file, "--baseline", "embree:quality=low")
    assert code == 2 and "embree:quality=low" in err


def test_the_spelled_spec_wins_over_one_it_also_fits(tmp_path):
    # `embree:quality=medium` fits the robust variant's parameters too: the
    # spec spelled so is the baseline, and the bare family fits both.
    data = make_results(reps=3, noise=0.0, tris=[10000], threads=(1,),
                        specs=["bvh:split=sah-binned", "embree:quality=medium"])
    robust = "embree:quality=medium,robust=1"
    data["benchmarks"] += [{**e, "name": e["name"].replace("embree:quality=medium", robust),
                            "run_name": e["run_name"].replace("embree:quality=medium", robust),
                            "label": "embree:quality=medium,robust=1,api=single"}
                           for e in data["benchmarks"] if "embree" in e["name"]]
    path = write(tmp_path / "r.json", data)
    code, text, err = table(path)
    assert code == 0 and "ratios to `embree:quality=medium`" in text, err
    assert rows(text)["embree:quality=medium"][0][2] == "1.00×"
    code, _, err = table(path, "--baseline", "embree")
    assert code == 2 and "names 2 structures" in err and robust in err


def test_a_scene_without_the_baseline_has_no_ratios_and_the_others_do(tmp_path):
    data = make_results(reps=3, noise=0.0, tris=[10000], threads=(1,),
                        specs=["bvh:split=sah-binned", "embree:quality=medium"])
    data["benchmarks"] += [{**e, "name": e["name"].replace("sphere/", "lonely/", 1),
                            "run_name": e["run_name"].replace("sphere/", "lonely/", 1)}
                           for e in data["benchmarks"] if "bvh:" in e["name"]]
    code, text, err = table(write(tmp_path / "r.json", data))
    assert code == 0, err
    assert "**lonely**" in text and "no `embree:quality=medium` measured here, so no ratios" in text
    lonely = text[text.index("**lonely**"):]
    assert rows(lonely)["bvh:split=sah-binned"][0][2] == "–"
    assert "ratios to `embree:quality=medium`" in text[:text.index("**lonely**")]


def test_not_a_result_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{")
    code, _, err = table(str(bad))
    assert code == 2 and "bad.json" in err


@pytest.mark.parametrize("commit, shown", [("0123456789abcdef0123", "commit 0123456789ab;"),
                                           ("0123456789abcdef0123-dirty", "commit 0123456789ab-dirty;")])
def test_the_context_names_the_commit_and_whether_it_was_dirty(tmp_path, commit, shown):
    data = make_results(reps=1, noise=0.0, tris=[1000], threads=(1,), specs=["embree:quality=medium"])
    data["context"]["raybench_commit"] = commit
    code, text, _ = table(write(tmp_path / "results.json", data))
    assert code == 0 and shown in text.splitlines()[0], text
