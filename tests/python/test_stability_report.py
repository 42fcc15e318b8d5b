"""reports build --stability: stability.html is written from a JSON the real
`raybench stability --size small` produced, linked from index.html, with
every case and configuration, each cell the JSON's leaks + false hits +
wrong primitives, coloured by that count."""

import html
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from test_reports import make_results, write  # noqa: E402

SPECS = ["bvh:split=sah-binned", "embree:quality=medium"]  # a small results file: the plots are not tested here
CONFIGS = ["brute:kernel=mt", "bvh:split=sah-binned,robust=0,kernel=wt", "embree:quality=medium,robust=0"]


@pytest.fixture(scope="module")
def stability_json(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("stability") / "stability.json"
    args = ["stability", "--size", "small", "--out", out]
    for c in CONFIGS:
        args += ["--accel", c]
    cli(*args)
    return out


@pytest.fixture(scope="module")
def report_dir(stability_json, tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    results = folder / "results.json"
    write(results, make_results(reps=2, specs=SPECS, tris=[1000], threads=(1,), queries=("closest",)))
    out = folder / "out"
    subprocess.run([sys.executable, "-m", "reports", "build", str(results), "--stability", str(stability_json),
                    "--out", str(out)], cwd=REPO, check=True, capture_output=True, text=True)
    return out


def test_page_is_linked_and_lists_every_case_and_configuration(stability_json, report_dir):
    data = json.loads(stability_json.read_text())
    assert data["configurations"] == CONFIGS
    assert "href=\"stability.html\"" in (report_dir / "index.html").read_text()
    page = html.unescape((report_dir / "stability.html").read_text())
    assert len(data["cases"]) >= 14
    for case in data["cases"]:
        assert f"{case['id']} {case['name']}" in page
        assert case["description"] in page and case["property"] in page
    for config in CONFIGS:
        assert f"<th class=\"config\">{config}</th>" in page


def test_cells_are_the_wrong_answers_of_the_json(stability_json, report_dir):
    data = json.loads(stability_json.read_text())
    page = (report_dir / "stability.html").read_text()
    cells = re.findall(r"<td class=\"cell (\w+)\"[^>]*>(\w+)</td>", page)
    expected = [(r, case["rays"]) for case in data["cases"] for r in case["results"]]
    assert len(cells) == len(expected)
    for (level, shown), (r, rays) in zip(cells, expected):
        assert r["error"] is None, r
        # A float kernel's hit lies a few ulps of the coordinates from the exact one; in ulps of t a ray
        # starting on its triangle (t = 0) or a tiny one far away read as 1e28 or 1e6 ulps.
        assert 0 <= r["max_t_error_ulps"] < 100, r
        n = r["misses"] + r["false_hits"] + r["wrong_prim"]
        assert shown == str(n)
        assert level == ("ok" if n == 0 else "few" if n <= 0.01 * rays else "many")


def test_a_bad_stability_file_is_refused_by_name(report_dir, tmp_path):
    results = tmp_path / "results.json"
    write(results, make_results(reps=2, specs=SPECS, tris=[1000], threads=(1,), queries=("closest",)))
    bad = tmp_path / "broken-stability.json"
    bad.write_text(json.dumps({"configurations": ["brute"], "cases": [{"id": "1"}]}))
    r = subprocess.run([sys.executable, "-m", "reports", "build", str(results), "--stability", str(bad), "--out",
                        str(tmp_path / "out")], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 2
    assert "broken-stability.json" in r.stderr and "case 0" in r.stderr
    assert not (tmp_path / "out").exists()
