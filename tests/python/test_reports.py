"""The reports package: plots carry the series the results imply (checked
against values computed here from the JSON), absent data gives a note, the
report is atomic and opens in headless Chromium without errors."""

import argparse
import contextlib
import copy
import io
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from test_design_doc import first_column, section  # noqa: E402

from reports import plots  # noqa: E402
from reports.__main__ import main, parser  # noqa: E402
from reports.html import build_report  # noqa: E402
from reports.model import COUNTERS, load_all  # noqa: E402
from reports.style import COLORS, Palette  # noqa: E402

# spec -> (canonical label, rays/s at 1k triangles, build exponent k, errors per 1000 rays)
SPECS = {
    "brute:kernel=mt": ("brute:kernel=mt", 3e4, 1.0, 0),
    "grid:res=8": ("grid:res=8,lambda=4,insert=sat,kernel=mt", 4e5, 0.6, 2),
    "grid:res=32": ("grid:res=32,lambda=4,insert=sat,kernel=mt", 9e5, 0.8, 1),
    "grid:res=128": ("grid:res=128,lambda=4,insert=sat,kernel=mt", 7e5, 0.9, 1),
    "grid:res=auto": ("grid:res=auto,lambda=4,insert=sat,kernel=mt", 1e6, 1.0, 1),
    "kdtree:split=median": ("kdtree:split=median,kernel=mt,leaf=8", 6e5, 1.2, 0),
    "kdtree:split=mom": ("kdtree:split=mom,kernel=mt,leaf=8", 6e5, 1.3, 0),
    "kdtree:split=sah": ("kdtree:split=sah,kernel=mt,leaf=8", 1.5e6, 1.1, 0),
    "bvh:split=median": ("bvh:split=median,bins=16,leaf=4,kernel=mt", 1.2e6, 1.05, 0),
    "bvh:split=sah-binned": ("bvh:split=sah-binned,bins=16,leaf=4,kernel=mt", 2e6, 1.15, 0),
    "embree:quality=medium": ("embree:quality=medium,robust=0,api=single", 4e6, 1.1, 3),
    "embree:quality=low": ("embree:quality=low,robust=0,api=single", 3e6, 0.9, 3),
    "cgal": ("cgal:kernel=epick", 5e5, 1.3, 0),
}
TRIS = [1000, 10000, 100000]
RAYS = 10000
CONTEXT = {
    "date": "2026-12-01T02:00:00+00:00", "host_name": "ci", "num_cpus": 2, "mhz_per_cpu": 2600,
    "caches": [{"type": "Data", "level": 1, "size": 49152, "num_sharing": 1}], "load_avg": [0.5, 0.4, 0.3],
    "cpu_model": "Test CPU", "machine_fingerprint": "00112233aabbccdd", "memory_total": "24683612 kB",
    "os": "Debian GNU/Linux 12 (bookworm)", "raybench_commit": "0123abcd", "raybench_compiler": "GNU 12.2.0",
    "raybench_cxx_flags": "-O3", "embree_version": "3.13.5", "cgal_version": "5.5.1", "openmesh_version": "9.0.0",
    "sweep_sha256": "f" * 64,
}


def build_seconds(spec, tris):
    return 1e-6 * tris ** SPECS[spec][2]


def make_results(reps=5, noise=0.02, seed=1, specs=SPECS, tris=TRIS, threads=(1, 2), queries=("closest", "any")):
    """A result file as `raybench bench` writes it, from a known model: rays/s
    falls with log N, scales with threads; build time is exactly 1e-6 N^k."""
    rng = random.Random(seed)
    entries = []
    for n in tris:
        for spec in specs:
            label, rate, _, errors = SPECS[spec]
            for q in queries:
                for t in threads:
                    name = f"sphere/{n}/random/{spec}/{q}/{t}"
                    rps = rate * t * (1.5 if q == "any" else 1.0) / math.log10(n) ** (3 if spec.startswith("brute") else 0.5)
                    common = {"run_name": name, "repetitions": reps, "threads": float(t), "iterations": 1,
                              "time_unit": "ms", "label": label, "rays": float(RAYS), "triangles": float(n - 2),
                              "build_seconds": build_seconds(spec, n),
                              "memory_bytes": 40.0 * n + (1 << 12), "structure_bytes": 20.0 * n,
                              "bytes_per_triangle": (40.0 * n + (1 << 12)) / (n - 2),
                              "misses": float(errors * RAYS // 1000), "false_hits": 0.0, "wrong_prim": 0.0,
                              "max_rel_t_error": 1e-6, "p99_rel_t_error": 1e-7}
                    if not spec.startswith(("embree", "cgal")):  # counted traversal: in-house only
                        common["nodes_per_ray"] = 10.0 * math.log2(n)
                        common["tris_per_ray"] = 5.0 + n ** 0.1
                    for r in range(reps):
                        ms = RAYS / rps * 1e3 * math.exp(rng.gauss(0, noise))
                        entries.append({"name": name, "run_type": "iteration", "repetition_index": r,
                                        "real_time": ms, "cpu_time": ms, **common, "rays_per_second": RAYS / ms * 1e3})
                    entries.append({"name": name + "_median", "run_type": "aggregate", "aggregate_name": "median",
                                    "real_time": RAYS / rps * 1e3, **common})
    return {"context": dict(CONTEXT), "benchmarks": entries}


def write(path, data):
    Path(path).write_text(json.dumps(data))
    return str(path)


def reports_cli(*args, ok=True):
    """`python3 -m reports ARGS` in this process (matplotlib and scipy load
    once): its exit code, stdout and stderr. With ok, a non-zero exit fails
    the test showing stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main([str(a) for a in args])
        except SystemExit as e:  # argparse: --help, a bad flag
            rc = e.code
    r = SimpleNamespace(returncode=rc, stdout=out.getvalue(), stderr=err.getvalue())
    if ok and rc != 0:
        pytest.fail(f"python3 -m reports {' '.join(map(str, args))} exited {rc}:\n{r.stderr}", pytrace=False)
    return r


@pytest.fixture(scope="module")
def results_file(tmp_path_factory):
    return write(tmp_path_factory.mktemp("results") / "results.json", make_results())


@pytest.fixture(scope="module")
def figures(results_file):
    runs, bs = load_all([results_file])
    palette = Palette.of(bs, runs[0].catalogue.families)
    return {p.id: p.make(bs, palette) for p in plots.ALL}


@pytest.fixture(scope="module")
def report(tmp_path_factory, results_file):
    return build_report([results_file], tmp_path_factory.mktemp("html") / "report")


def lines(fig, title_part=None):
    """{label: (x, y, alpha)} of the labelled lines in panels whose title contains title_part."""
    out = {}
    for ax in fig.axes:
        if ax.get_visible() and (title_part is None or title_part in ax.get_title()):
            for ln in ax.get_lines():
                if not ln.get_label().startswith("_"):
                    out[ln.get_label()] = (list(map(float, ln.get_xdata())), list(map(float, ln.get_ydata())),
                                           ln.get_alpha())
    return out


def median_entry(data, name):
    return next(e for e in data["benchmarks"] if e["name"] == name + "_median")


def test_every_plot_is_drawn(figures):
    assert all(figures[p.id] is not None for p in plots.ALL), [p.id for p in plots.ALL if figures[p.id] is None]


def test_throughput_and_ratio_to_embree(figures, results_file):
    data = json.load(open(results_file))
    thr = lines(figures["throughput"], "closest, 1 thread")
    ratio = lines(figures["throughput_ratio"], "closest, 1 thread")
    assert set(thr) == set(SPECS) == set(ratio)
    for spec in SPECS:
        assert thr[spec][0] == [n - 2 for n in TRIS]
        for n, y, r in zip(TRIS, thr[spec][1], ratio[spec][1]):
            rps = [e["rays_per_second"] for e in data["benchmarks"]
                   if e.get("run_name") == f"sphere/{n}/random/{spec}/closest/1" and e["run_type"] == "iteration"]
            base = [e["rays_per_second"] for e in data["benchmarks"] if e.get("run_name") ==
                    f"sphere/{n}/random/embree:quality=medium/closest/1" and e["run_type"] == "iteration"]
            med = sorted(rps)[len(rps) // 2]
            assert y == pytest.approx(med / 1e6)  # Mrays/s
            assert r == pytest.approx(med / sorted(base)[len(base) // 2])


def test_build_exponent_in_legend(figures):
    fig = figures["build_time"]
    for label in lines(fig):
        spec, k, low, high = re.fullmatch(r"(.*)  \(∝ N\^(-?[\d.]+), fit over ([\d,]+)–([\d,]+) triangles\)",
                                          label).groups()
        assert (int(low.replace(",", "")) + 2, int(high.replace(",", "")) + 2) == (min(TRIS), max(TRIS))
        # 1e-6 N^k exactly, measured against the actual count N - 2: the slope is k within rounding.
        assert float(k) == pytest.approx(SPECS[spec][2], abs=0.011), label


def test_no_exponent_is_fitted_through_two_sizes(tmp_path):
    path = write(tmp_path / "two.json", make_results(reps=1, noise=0.0, tris=[1000, 100000], threads=(1,)))
    runs, bs = load_all([path])
    fig = next(p for p in plots.ALL if p.id == "build_time").make(bs, Palette.of(bs, runs[0].catalogue.families))
    labels = list(lines(fig))
    assert labels and all("∝" not in label for label in labels), labels


def test_kdtree_median_vs_mom(figures):
    got = lines(figures["kdtree_median_vs_mom"])
    ratio = got["mom / median"][1]
    expected = [build_seconds("kdtree:split=mom", n) / build_seconds("kdtree:split=median", n) for n in TRIS]
    assert ratio == pytest.approx(expected)


def test_grid_resolution_curve(figures):
    got = lines(figures["grid_resolution"])
    fixed = next(v for k, v in got.items() if k.startswith("grid res=N"))
    assert fixed[0] == [8, 32, 128]
    assert any(k.startswith("grid:res=auto") for k in got)


def test_pareto_front(figures, results_file):
    got = lines(figures["speed_accuracy_front"], "closest")
    points = {k: (v[0][0], v[1][0]) for k, v in got.items() if k != "Pareto front"}
    # Brute force: a point is on the front unless another is as good on both and better on one.
    on_front = {k for k, (e, s) in points.items()
                if not any(e2 <= e and s2 >= s and (e2, s2) != (e, s) for e2, s2 in points.values())}
    front = sorted(zip(*got["Pareto front"][:2]))
    assert front == sorted(points[k] for k in on_front)
    for k in points:
        assert (got[k][2] == 1.0) == (k in on_front), k


def test_total_time_is_build_plus_rays(figures):
    got = lines(figures["total_time"], "closest")
    x, y, _ = got["bvh:split=sah-binned"]
    n = 100000
    seconds_per_ray = math.sqrt(math.log10(n)) / 2e6  # the model's, to within its 2% noise
    for xi, yi in zip(x, y):
        assert yi == pytest.approx(build_seconds("bvh:split=sah-binned", n) + xi * seconds_per_ray, rel=0.05)


def test_thread_scaling(figures):
    got = lines(figures["thread_scaling"], "closest")
    for spec, (x, y, _) in got.items():
        assert x == [1, 2]
        assert y[1] / y[0] == pytest.approx(2.0, rel=0.15), spec


def test_absent_data_gives_a_note(tmp_path):
    data = make_results(reps=2, specs=["bvh:split=median", "cgal"], tris=[1000], threads=(1,), queries=("closest",))
    out = build_report([write(tmp_path / "r.json", data)], tmp_path / "report")
    page = (out / "index.html").read_text()
    for pid in ("grid_resolution", "kdtree_median_vs_mom", "thread_scaling", "throughput_ratio"):
        assert not (out / f"{pid}.png").exists()
    assert page.count("class=\"note\"") >= 4
    assert "scripts/sweeps/full.toml" in page
    assert (out / "throughput.png").exists()


def test_data_file_beside_each_png(report):
    out = report
    for p in plots.ALL:
        panels = json.loads((out / f"{p.id}.json").read_text())["panels"]
        assert panels and all(panel["series"] and panel["xlabel"] and panel["ylabel"] for panel in panels), p.id


def test_report_is_atomic(report, results_file, tmp_path):
    before = {f: (report / f).stat().st_mtime_ns for f in os.listdir(report)}
    garbage = write(tmp_path / "bad.json", {"context": {}, "benchmarks": [{"name": "x", "real_time": "slow"}]})
    with pytest.raises(Exception, match="bad.json"):
        build_report([results_file, garbage], report)
    assert {f: (report / f).stat().st_mtime_ns for f in os.listdir(report)} == before  # the old report untouched
    assert not [f for f in os.listdir(report.parent) if f.startswith(".report")]  # no temporary folder left


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_leaves_the_old_report_and_no_temporary_folder(report, results_file, tmp_path, sig):
    out = tmp_path / "report"
    shutil.copytree(report, out)
    before = sorted(os.listdir(out))
    build = subprocess.Popen([sys.executable, "-m", "reports", "build", results_file, "--out", out], cwd=REPO,
                             stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(sig, signal.SIG_DFL))
    while not [f for f in os.listdir(tmp_path) if f.startswith(".report.tmp-")]:  # the plots have begun
        assert build.poll() is None, build.stderr.read()
        time.sleep(0.05)
    build.send_signal(sig)
    _, stderr = build.communicate(timeout=60)
    assert build.returncode == -sig and "Traceback" not in stderr, stderr
    assert sorted(os.listdir(tmp_path)) == ["report"] and sorted(os.listdir(out)) == before


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_whose_exception_python_dropped_still_stops_the_write(tmp_path, sig):
    # The signal arrives in a finaliser, where Python prints "Exception
    # ignored in" and drops what the handler raised (as it once did in
    # logging's lock release, with the report then put in place): the write
    # after it must still not replace the file, and the process ends by it.
    target = tmp_path / "table.md"
    target.write_text("old")
    script = f"""
import os, signal
from reports.__main__ import run_command
from reports import __main__, model

class SignalInFinaliser:
    def __del__(self):
        os.kill(os.getpid(), {int(sig)})

def main():
    SignalInFinaliser()
    model.write_atomically({str(target)!r}, "new")
    return 0

__main__.main = main
raise SystemExit(run_command())
"""
    r = subprocess.run([sys.executable, "-c", script], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert "Exception ignored" in r.stderr, r.stderr  # the case is the one meant: the exception was dropped
    assert r.returncode == -sig, r.stderr
    assert target.read_text() == "old" and sorted(os.listdir(tmp_path)) == ["table.md"]


def test_output_into_a_closed_pipe_ends_the_command_silently(results_file):
    # `reports table ... | head -1` where head has already left.
    read, write = os.pipe()
    os.close(read)
    table = subprocess.Popen([sys.executable, "-m", "reports", "table", results_file], cwd=REPO, stdout=write,
                             stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGPIPE, signal.SIG_DFL))
    os.close(write)
    _, stderr = table.communicate(timeout=60)
    assert table.returncode == -signal.SIGPIPE and stderr == "", stderr


CHROMIUM = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
            "--disable-component-update", "--disable-sync", "--no-first-run", "--enable-logging=stderr", "--v=0"]


def chromium(*args):
    if not shutil.which("chromium"):
        pytest.fail("chromium missing: bash scripts/setup installs it", pytrace=False)
    with tempfile.TemporaryDirectory() as profile:
        return subprocess.run([*CHROMIUM, f"--user-data-dir={profile}", *args], capture_output=True, text=True,
                              timeout=120)


def console_errors(stderr):
    return [ln for ln in stderr.splitlines() if "Uncaught" in ln or ("CONSOLE" in ln and "ERROR" in ln)]


def test_html_opens_without_console_errors(report, tmp_path):
    shot = tmp_path / "shot.png"
    r = chromium(f"--screenshot={shot}", "--window-size=1280,2000", (report / "index.html").as_uri())
    assert shot.stat().st_size > 10000
    assert console_errors(r.stderr) == []
    # The check sees errors when there are some.
    broken = report / "broken.html"
    broken.write_text((report / "index.html").read_text().replace("</body>", "<script>nosuch();</script></body>"))
    r = chromium("--dump-dom", broken.as_uri())
    assert console_errors(r.stderr), r.stderr[-2000:]


def column_of(report, title):
    """The place (from 1) of the benchmark table's column headed `title`."""
    heads = re.findall(r"<th class=\"sort\">([^<]*)</th>",
                       (report / "index.html").read_text().split("id=\"all-benchmarks\"")[1].split("</thead>")[0])
    return heads.index(title) + 1


def sorted_column(report, title, clicks):
    """The column headed `title` of the benchmark table after `clicks` clicks on its header, as shown and as data-v."""
    col = column_of(report, title)
    page = report / "sorted.html"
    click = f"document.querySelector('#all-benchmarks th:nth-child({col})').click();"
    page.write_text((report / "index.html").read_text().replace("</body>", f"<script>{click * clicks}</script></body>"))
    dom = chromium("--dump-dom", page.as_uri()).stdout
    rows = re.findall(r"<tr>(.*?)</tr>", dom.split("id=\"all-benchmarks\"")[1].split("<tbody>")[1])
    cells = [re.findall(r"<td[^>]*?(?:data-v=\"([^\"]*)\")?>([^<]*)</td>", row)[col - 1] for row in rows]
    return [float(v) for v, _ in cells], [shown for _, shown in cells]


def test_table_sorts_on_click(report):
    values, shown = sorted_column(report, "Mrays/s", 1)
    assert len(values) == len(SPECS) * len(TRIS) * 4
    assert values == sorted(values)
    assert all(float(s) == pytest.approx(v, rel=1e-3) and v < 1e3 for s, v in zip(shown, values))  # in millions


def test_blank_cells_sort_last_both_ways_and_counts_show_in_full(report):
    for clicks, descending in ((1, False), (2, True)):
        values, shown = sorted_column(report, "nodes/ray", clicks)  # blank for the engines
        known = [v for v in values if not math.isnan(v)]
        assert 0 < len(known) < len(values) and values[:len(known)] == sorted(known, reverse=descending)
        assert all(s == "" for s in shown[len(known):])
    _, triangles = sorted_column(report, "triangles", 1)
    assert all(re.fullmatch(r"\d{1,3}(,\d{3})*", t) for t in triangles), triangles


def test_every_flag_of_every_reports_command_is_documented():
    """As test_design_doc does for raybench: each `python3 -m reports COMMAND`
    has its section, and its table lists exactly the command's flags."""
    commands = next(a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)).choices
    assert {"build", "compare", "history", "table", "advise", "merge"} <= set(commands)
    for command, sub in commands.items():
        flags = {o for a in sub._actions for o in a.option_strings if o.startswith("--")} - {"--help"}
        heading = f"#### `python3 -m reports {command}`"
        section(heading)
        listed = {n for n in first_column(heading) if n.startswith("--")}
        assert sorted(flags - listed) == [], f"python3 -m reports {command} has flags DESIGN.md does not list"
        assert sorted(listed - flags) == [], f"DESIGN.md lists flags python3 -m reports {command} does not have"


def test_the_models_counters_are_the_documented_ones():
    assert sorted(COUNTERS) == sorted(first_column("### Counters"))


def test_colours_and_captions_follow_the_raybench_block(tmp_path, report):
    specs = ["bvh:split=median", "grid:res=8", "cgal", "brute:kernel=mt"]
    data = make_results(reps=2, specs=specs, tris=[1000, 10000], threads=(1,), queries=("closest",))
    families = ["cgal", "octree", "bvh", "grid", "brute", "kdtree", "embree"]  # not the order of old files
    data["raybench"] = {"families": families, "scenes": {}, "accelerators": {
        spec: {"canonical": SPECS[spec][0], "family": spec.split(":")[0], "in_house": spec != "cgal",
               "watertight": spec == "cgal", "kernel": None if spec == "cgal" else "mt",
               "robust": None if spec.startswith(("cgal", "brute")) else True} for spec in specs}}
    path = write(tmp_path / "r.json", data)
    runs, bs = load_all([path])
    palette = Palette.of(bs, runs[0].catalogue.families)
    for spec in specs:  # a family's colour is its index in the block's families
        assert palette(spec)["color"] == COLORS[families.index(spec.split(":")[0])]
    page = (build_report([path], tmp_path / "report") / "index.html").read_text()
    swatches = re.findall(r'style="background:(#\w+)"></span>(\w+)', page)
    assert swatches == [(COLORS[families.index(f)], f) for f in ("cgal", "bvh", "grid", "brute")]
    assert "cgal cannot count theirs." in page
    assert "Watertight by construction (no leaks through shared edges and vertices): cgal." in page
    # Old files: in-house where the counting traversal's counters are; watertightness unknown.
    old = (report / "index.html").read_text()
    assert "Here: brute, grid, kdtree, bvh; embree, cgal cannot count theirs." in old
    assert "Watertight by construction" not in old
