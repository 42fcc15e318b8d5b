"""What the report's plots must show honestly (issue 16), each property
checked against values computed here from the result JSON: the spread of
the repetitions, a panel per family in one legend order, the speed-accuracy
front, the total time's break-even points, the table's noisy entries, the
CSV and the filters of `reports build`."""

import copy
import csv
import io
import json
import re
import statistics

import pytest
from matplotlib.colors import to_hex

from test_reports import RAYS, REPO, chromium, make_results, reports_cli, write

from reports import plots
from reports.html import NOISY_CV, build_report, index_page
from reports.model import LEGACY_FAMILIES, load_all
from reports.plots.accuracy import RATIO_MARKERS
from reports.plots.panels import MAX_LINES, series
from reports.style import COLORS, Palette

# Two families with a SAH build and a cheaper one (break-even), engines, a grid.
SOME = ["grid:res=8", "grid:res=auto", "kdtree:split=median", "kdtree:split=sah", "bvh:split=median",
        "bvh:split=sah-binned", "embree:quality=medium", "embree:quality=low", "cgal"]
# family: scene, ray count and kind, query, extra
TITLE = re.compile(r"(\w+): (\w+), ([\d,]+) (\w+) rays, (\w+), (.*)")

# Where the suite leaves the screenshots a person can look at (out/ is not tracked).
SCREENSHOTS = REPO / "out" / "test-screenshots"


def figures_of(path, ids):
    runs, bs = load_all([path])
    palette = Palette.of(bs, runs[0].catalogue.families)
    return {p.id: p.make(bs, palette) for p in plots.ALL if p.id in ids}, bs


@pytest.fixture(scope="module")
def noisy(tmp_path_factory):
    """Results with 8% noise over 5 repetitions: spreads wide enough to see."""
    data = make_results(reps=5, noise=0.08, seed=3, specs=SOME, tris=[1000, 10000], threads=(1, 2))
    return data, write(tmp_path_factory.mktemp("noisy") / "r.json", data)


@pytest.fixture(scope="module")
def drawn(noisy):
    ids = {"throughput", "throughput_ratio", "bytes_per_triangle", "nodes_per_ray", "tris_per_ray", "build_time",
           "thread_scaling", "total_time"}
    return figures_of(noisy[1], ids)[0]


def repetitions(data, name, key):
    return [e[key] for e in data["benchmarks"] if e.get("run_name") == name and e["run_type"] == "iteration"]


def iqr(values):
    q1, _, q3 = statistics.quantiles(values, n=4, method="inclusive")
    return q1, q3


def panels_of(fig):
    """[(family, scene, ray kind, query, extra, panel series)] of the figure's visible panels."""
    out = []
    for panel in series(fig):
        family, scene, count, rays, query, extra = TITLE.fullmatch(panel["title"]).groups()
        assert int(count.replace(",", "")) == RAYS  # the ray count with the ray kind
        out.append((family, scene, rays, query, extra, panel["series"]))
    return out


def test_error_bars_span_the_repetitions_interquartile_range(noisy, drawn):
    data, _ = noisy
    widths = []
    for plot in ("throughput", "throughput_ratio", "thread_scaling"):
        for _, scene, rays, query, extra, lines_ in panels_of(drawn[plot]):
            for line in lines_:
                for x, y, low, high in zip(line["x"], line["y"], line["y_q1"], line["y_q3"]):
                    if plot == "thread_scaling":  # x: threads, at the largest size
                        n, threads = 10000, int(x)
                    else:  # x: the actual triangle count, 2 fewer than the size asked for
                        n, threads = int(x) + 2, int(extra.split()[0])
                    rps = repetitions(data, f"{scene}/{n}/{rays}/{line['label']}/{query}/{threads}",
                                      "rays_per_second")
                    scale = 1e6  # Mrays/s
                    if plot == "throughput_ratio":
                        scale = statistics.median(repetitions(
                            data, f"{scene}/{n}/{rays}/embree:quality=medium/{query}/{threads}", "rays_per_second"))
                    q1, q3 = iqr([r / scale for r in rps])
                    assert (low, y, high) == pytest.approx((q1, statistics.median(rps) / scale, q3), rel=1e-9)
                    widths.append((high - low) / y)
    assert statistics.median(widths) > 0.04  # 8% noise: bars one can see
    assert len(widths) == 2 * len(SOME) * 2 * 2 + len(SOME) * 2 * 2  # two plots by size and query, one by threads


def test_counts_have_no_error_bars(drawn):
    for plot in ("bytes_per_triangle", "nodes_per_ray", "tris_per_ray"):
        panels = series(drawn[plot])
        assert panels and all("y_q1" not in line for panel in panels for line in panel["series"]), plot


def family_of(label):
    """The family of a line's spec: `cgal`, `bvh:split=median @0.5`, `grid:res=8  (∝ N^0.60, ...)`."""
    return re.split(r"[: ]", label)[0]


def legend_order(specs):
    """The one order of every legend: the registry's families, then the sweep's order of specs."""
    return sorted(specs, key=lambda s: (LEGACY_FAMILIES.index(s.split(":")[0]), SOME.index(s)))


def test_a_panel_per_family_with_a_shared_y_axis_and_one_legend_order(drawn):
    for plot, fig in drawn.items():
        by_group = {}
        for ax in fig.axes:
            if not ax.get_visible():
                continue
            family, group = ax.get_title().split(": ", 1)
            labelled = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
            assert 0 < len(labelled) <= MAX_LINES, (plot, ax.get_title())
            for ln in labelled:
                assert family_of(ln.get_label()) == family, (plot, ln.get_label())
                assert to_hex(ln.get_color()) == COLORS[LEGACY_FAMILIES.index(family)]
            by_group.setdefault(group, []).append(ax)
            assert ax.get_xscale() == ("linear" if plot == "thread_scaling" else "log")
        for group, axes in by_group.items():  # one scale for a scene's panels
            assert len({ax.get_ylim() for ax in axes}) == 1, (plot, group)
            assert [ax.get_title().split(":")[0] for ax in axes] == sorted(
                (ax.get_title().split(":")[0] for ax in axes), key=LEGACY_FAMILIES.index)
        if plot != "build_time":  # its legends are per panel, with the exponents
            shown = [t.get_text() for t in fig.legends[0].get_texts()]
            assert shown == legend_order(SOME if plot not in ("nodes_per_ray", "tris_per_ray") else
                                         [s for s in SOME if not s.startswith(("embree", "cgal"))]), plot


def renamed(data, old, new):
    """The benchmarks of spec `old` again as spec `new`."""
    out = copy.deepcopy(data)
    for e in data["benchmarks"]:
        if f"/{old}/" in e["name"]:
            e = copy.deepcopy(e)
            e["name"] = e["name"].replace(f"/{old}/", f"/{new}/")
            e["run_name"] = e["run_name"].replace(f"/{old}/", f"/{new}/")
            out["benchmarks"].append(e)
    return out


def test_a_family_with_more_specs_than_a_panel_holds_continues_in_the_next(tmp_path):
    data = make_results(reps=2, specs=["grid:res=8", "bvh:split=median"], tris=[1000, 10000], threads=(1,),
                        queries=("closest",))
    grids = ["grid:res=8"] + [f"grid:res={r}" for r in (12, 16, 20, 24, 28, 36)]
    for spec in grids[1:]:
        data = renamed(data, "grid:res=8", spec)
    figs, _ = figures_of(write(tmp_path / "r.json", data), {"throughput"})
    panels = [(family, [ln["label"] for ln in lines_]) for family, *_, lines_ in panels_of(figs["throughput"])]
    assert [f for f, _ in panels] == ["grid", "grid", "bvh"]
    assert [len(labels) for _, labels in panels] == [MAX_LINES, 1, 1]
    assert panels[0][1] + panels[1][1] == grids  # the sweep's order, split


def simplified(data, ratio, speedup, distance):
    """Every benchmark again on the scene's mesh simplified to `ratio`:
    `speedup` times faster, hit points `distance` (relative) off."""
    out = copy.deepcopy(data)
    for e in data["benchmarks"]:
        if not e["name"].startswith("sphere/"):
            continue
        e = copy.deepcopy(e)
        e["name"] = e["name"].replace("sphere/", f"sphere@{ratio:g}/", 1)
        e["run_name"] = e["run_name"].replace("sphere/", f"sphere@{ratio:g}/", 1)
        e["real_time"] /= speedup
        if "rays_per_second" in e:
            e["rays_per_second"] *= speedup
        e.update(simplify=ratio, p99_hit_distance=distance, max_hit_distance=2 * distance)
        out["benchmarks"].append(e)
    return out


@pytest.mark.parametrize("specs", [SOME, ["kdtree:split=sah", "bvh:split=median", "cgal"]],
                         ids=["some-wrong-answers", "every-answer-exact"])
def test_speed_accuracy_front(tmp_path, specs):
    data = make_results(reps=3, noise=0.05, specs=specs, tris=[1000], threads=(1,), queries=("closest",))
    data = simplified(simplified(data, 0.5, 3.0, 0.002), 0.1, 10.0, 0.03)
    figs, _ = figures_of(write(tmp_path / "r.json", data), {"speed_accuracy_front"})
    fig = figs["speed_accuracy_front"]
    fig.savefig(io.BytesIO(), dpi=60)  # lays the figure out: the transforms below are the drawn ones
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 1  # the simplified meshes share their scene's panel
    ax = axes[0]
    got = {ln.get_label(): ln for ln in ax.get_lines() if not ln.get_label().startswith("_")}
    front_line = got.pop("Pareto front")
    expected = {spec: "o" for spec in specs} | {f"{s} @0.5": "s" for s in specs} | {f"{s} @0.1": "^" for s in specs}
    assert {label: ln.get_marker() for label, ln in got.items()} == expected
    assert RATIO_MARKERS[:3] == ["o", "s", "^"]

    points = {label: (ln.get_xdata()[0], ln.get_ydata()[0]) for label, ln in got.items()}
    # Brute force: on the front unless another point is as good on both and better on one.
    on_front = {k for k, (e, s) in points.items()
                if not any(e2 <= e and s2 >= s and (e2, s2) != (e, s) for e2, s2 in points.values())}
    assert sorted(zip(front_line.get_xdata(), front_line.get_ydata())) == sorted({points[k] for k in on_front})
    assert any(label.endswith("@0.1") for label in on_front)  # ten times faster beats every exact full mesh

    for label, ln in got.items():
        colour = COLORS[LEGACY_FAMILIES.index(family_of(label))]
        assert to_hex(ln.get_markeredgecolor()) == (colour if label not in on_front else "#000000"), label
        assert ln.get_markerfacecolor() == (colour if label in on_front else "none"), label  # faded, not greyed
    assert_whole_markers_inside(fig, ax, got.values())
    assert [label for label, (e, _) in points.items() if e == 0]  # the exact points were among those checked


def assert_whole_markers_inside(fig, ax, points):
    """Each point's whole marker lies inside the axes (drawn figure), none half clipped at an edge."""
    box = ax.get_window_extent()
    for ln in points:
        x, y = ax.transData.transform((ln.get_xdata()[0], ln.get_ydata()[0]))
        r = ln.get_markersize() / 2 * fig.dpi / 72
        assert box.x0 + r < x < box.x1 - r and box.y0 + r < y < box.y1 - r, (ln.get_label(), ln.get_xydata())


# A small trade-off sweep (scripts/sweeps/tradeoff.toml's kinds of scene, a
# few seconds): leaks through features from inside a closed sphere, and a
# bumpy sphere traced through its decimated meshes.
TRADEOFF = """
[run]
accels = ["brute:kernel=mt", "bvh:split=sah-binned,kernel=mt", "bvh:split=sah-binned,kernel=wt",
          "grid:res=8", "embree:quality=medium"]
queries = ["closest"]
threads = [1]
repetitions = 3
build_repetitions = 1
min_time = 0.01

[[scene]]
name = "sphere-inside"
generator = "sphere"
tris = [2_000]
rays = "inside"
ray_set = { aim = "features" }
ray_count = 2_000
seed = 1

[[scene]]
name = "bumpy"
generator = "sphere"
tris = [4_000]
set = { bumps = 0.1 }
simplify = [1.0, 0.5, 0.1]
rays = "random"
ray_count = 2_000
seed = 1
"""


def test_a_real_tradeoff_sweep_shows_a_front_for_every_scene(cli, tmp_path):
    (tmp_path / "tradeoff.toml").write_text(TRADEOFF)
    results = tmp_path / "tradeoff.json"
    cli("bench", "--config", tmp_path / "tradeoff.toml", "--out", results, "--cache", tmp_path / "cache")
    figs, _ = figures_of(results, {"speed_accuracy_front", "throughput"})
    for ax in figs["throughput"].axes:  # one size per scene: its point inside a decade, not a collapsed axis
        (x,), (low, high) = {float(x) for ln in ax.get_lines() for x in ln.get_xdata()}, ax.get_xlim()
        assert low < x < high and high / low > 9, ax.get_title()
    fig = figs["speed_accuracy_front"]
    fig.savefig(io.BytesIO(), dpi=60)
    panels = {ax.get_title().split(",")[0]: ax for ax in fig.axes if ax.get_visible()}
    assert sorted(panels) == ["bumpy", "sphere-inside"]  # bumpy@0.5 and bumpy@0.1 in bumpy's panel
    on_front = set()  # the colours of the configurations on a front: which they are depends on the timings
    for scene, ax in panels.items():
        got = {ln.get_label(): ln for ln in ax.get_lines() if not ln.get_label().startswith("_")}
        front = got.pop("Pareto front")
        assert len(front.get_xdata()) >= 1 and len(got) == (15 if scene == "bumpy" else 5), sorted(got)
        assert_whole_markers_inside(fig, ax, got.values())
        corners = set(zip(front.get_xdata(), front.get_ydata()))
        on_front |= {to_hex(ln.get_color()) for ln in got.values()
                     if corners & set(zip(ln.get_xdata(), ln.get_ydata()))}
    assert on_front
    report = build_report([results], tmp_path / "report")
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    chromium(f"--screenshot={SCREENSHOTS / 'tradeoff-report.png'}", "--window-size=1280,3000",
             (report / "index.html").as_uri())
    # The front alone, as the report shows it (a screenshot of the page scrolled to it comes out blank).
    alone = report / "front-alone.html"
    alone.write_text("<!DOCTYPE html><body style=\"margin:0\"><img src=\"speed_accuracy_front.png\" "
                     "style=\"width:1280px\"></body>")
    shot = SCREENSHOTS / "tradeoff-front.png"
    chromium(f"--screenshot={shot}", "--window-size=1280,1000", alone.as_uri())
    for colour in on_front:  # filled on the front, not faded: a legend's dot is about 35 pixels, a marker 50
        assert colour_pixels(shot, colour) > 60, colour


def test_break_even_crosses_only_where_a_sah_build_pays(noisy, drawn, tmp_path):
    data, path = noisy
    _, bs = figures_of(path, set())
    total = next(p for p in plots.ALL if p.id == "total_time")

    def median_of(spec, query, key):
        return statistics.median(repetitions(data, f"sphere/10000/random/{spec}/{query}/1", key))

    expected = {}
    for query in ("closest", "any"):
        for sah, others in (("bvh:split=sah-binned", ["bvh:split=median"]),
                            ("kdtree:split=sah", ["kdtree:split=median"])):
            cheap = min(others, key=lambda s: median_of(s, query, "build_seconds"))
            gap = median_of(sah, query, "build_seconds") - median_of(cheap, query, "build_seconds")
            gain = (median_of(cheap, query, "real_time") - median_of(sah, query, "real_time")) / 1e3 / RAYS
            if gap > 0 and gain > 0 and 10 <= gap / gain <= 1e9:
                expected[(query, sah)] = gap / gain
    assert expected  # the model's bvh SAH build pays; its kd-tree SAH build is cheaper outright
    crosses = {}
    for ax in drawn["total_time"].axes:
        for ln in ax.get_lines():
            if ln.get_marker() == "X":
                assert ln.get_markersize() >= 12 and ln.get_label().startswith("_break-even ")
                crosses[(ax.get_title().split(", ")[2], ln.get_label().split(" ", 1)[1])] = ln.get_xdata()[0]
    assert crosses == pytest.approx(expected, rel=1e-9)
    assert "Crosses mark where a SAH build starts to pay" in total.caption_for(bs)

    grids = make_results(reps=2, specs=["grid:res=8", "grid:res=auto"], tris=[1000], threads=(1,))
    figs, bs = figures_of(write(tmp_path / "grids.json", grids), {"total_time"})
    assert not [ln for ax in figs["total_time"].axes for ln in ax.get_lines() if ln.get_marker() == "X"]
    caption = total.caption_for(bs)
    assert "no break-even is marked" in caption and "Crosses" not in caption and "circle" not in caption


def test_total_time_band_spans_the_per_ray_times_quartiles(noisy, drawn):
    data, _ = noisy
    ax = next(ax for ax in drawn["total_time"].axes
              if ax.get_title().startswith("bvh:") and "closest" in ax.get_title())
    band = next(c for c in ax.collections if c.get_label() == "_spread bvh:split=median")
    ys = band.get_paths()[0].vertices[:, 1]
    times = [ms / 1e3 / RAYS for ms in repetitions(data, "sphere/10000/random/bvh:split=median/closest/1",
                                                   "real_time")]
    build = statistics.median(repetitions(data, "sphere/10000/random/bvh:split=median/closest/1", "build_seconds"))
    q1, q3 = iqr(times)
    assert min(ys) == pytest.approx(build + 10 * q1) and max(ys) == pytest.approx(build + 1e9 * q3)


def table_rows(page):
    """{benchmark name: (CV cell's data-v, whether it is flagged)} of the report's benchmark table."""
    table = page.split("id=\"all-benchmarks\"")[1]
    heads = re.findall(r"<th class=\"sort\">([^<]*)</th>", table.split("</thead>")[0])
    out = {}
    for row in re.findall(r"<tr>(.*?)</tr>", table.split("<tbody>")[1]):
        cells = re.findall(r"<td( class=\"([^\"]*)\" data-v=\"([^\"]*)\")?>([^<]*)</td>", row)
        value = dict(zip(heads, cells))
        tris = int(value["triangles"][3].replace(",", "")) + 2
        name = "/".join((value["scene"][3], str(tris), value["ray kind"][3], value["spec"][3], value["query"][3],
                         value["threads"][3]))
        cv = value["CV (%)"]
        out[name] = (float(cv[2]), "flagged" in cv[1], cv[3])
    return out


def test_table_gives_each_benchmarks_cv_and_flags_the_noisy(tmp_path):
    data = make_results(reps=4, noise=0.05, seed=7, specs=SOME[:4], tris=[1000], threads=(1,))
    out = build_report([write(tmp_path / "r.json", data)], tmp_path / "report")
    page = (out / "index.html").read_text()
    rows = table_rows(page)
    assert len(rows) == 4 * 2
    for name, (cv, flagged, shown) in rows.items():
        ms = repetitions(data, name, "real_time")
        expected = statistics.stdev(ms) / statistics.fmean(ms) * 100
        assert cv == pytest.approx(expected)
        assert flagged == (expected > 5.0) == shown.endswith(" noisy"), (name, shown)
    assert {flagged for _, flagged, _ in rows.values()} == {True, False}  # the data has both
    assert NOISY_CV == 0.05 and "Above 5% an entry is flagged noisy" in page


def colour_pixels(png, colour, tolerance=0.08):
    """How many pixels of the image are within `tolerance` of `colour` in every channel."""
    import matplotlib.image

    image = matplotlib.image.imread(png)[..., :3]
    rgb = [int(colour[i:i + 2], 16) / 255 for i in (1, 3, 5)]
    return int((abs(image - rgb) <= tolerance).all(axis=-1).sum())


def test_report_screenshot_shows_drawn_plots(tmp_path, noisy):
    """Headless Chromium renders the page, and the plots in the screenshot
    carry their families' colours: lines, not empty frames."""
    report = build_report([noisy[1]], tmp_path / "report")
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    shot = SCREENSHOTS / "report.png"
    chromium(f"--screenshot={shot}", "--window-size=1280,2600", (report / "index.html").as_uri())
    families = {s.split(":")[0] for s in SOME}
    for family in families:  # a swatch of the header is 15x15 pixels: the first plots' lines make three times more
        assert colour_pixels(shot, COLORS[LEGACY_FAMILIES.index(family)]) > 600, family
    blank = tmp_path / "blank.html"
    blank.write_text(re.sub(r"<img [^>]*>", "", (report / "index.html").read_text()))
    chromium(f"--screenshot={tmp_path / 'blank.png'}", "--window-size=1280,2600", blank.as_uri())
    assert all(colour_pixels(tmp_path / "blank.png", COLORS[LEGACY_FAMILIES.index(f)]) < 400 for f in families)
    for png in report.glob("*.png"):  # every plot, whether or not the window shows it
        assert sum(colour_pixels(png, COLORS[LEGACY_FAMILIES.index(f)]) for f in families) > 300, png.name


def test_csv_rows_are_the_results_medians(tmp_path):
    data = make_results(reps=4, noise=0.05, specs=SOME[:5], tris=[1000, 10000], threads=(1,))
    path = write(tmp_path / "r.json", data)
    reports_cli("build", path, "--out", tmp_path / "report", "--csv", tmp_path / "csv")
    rows = list(csv.DictReader(open(tmp_path / "csv" / "benchmarks.csv")))
    names = {e["run_name"] for e in data["benchmarks"]}
    assert sorted(r["benchmark"] for r in rows) == sorted(names)
    for r in rows:
        ms = repetitions(data, r["benchmark"], "real_time")
        assert float(r["median_ms"]) == pytest.approx(statistics.median(ms), rel=1e-12)
        assert (float(r["q1_ms"]), float(r["q3_ms"])) == pytest.approx(iqr(ms), rel=1e-12)
        assert float(r["cv_percent"]) == pytest.approx(statistics.stdev(ms) / statistics.fmean(ms) * 100)
        assert float(r["rays_per_second"]) == pytest.approx(
            statistics.median(repetitions(data, r["benchmark"], "rays_per_second")), rel=1e-12)
        median = next(e for e in data["benchmarks"] if e["name"] == r["benchmark"] + "_median")
        assert int(r["triangles"]) == median["triangles"] and r["file"] == "r.json"
        assert float(r["build_seconds"]) == pytest.approx(median["build_seconds"], rel=1e-12)
        assert r["error_rate"] and float(r["error_rate"]) == median["misses"] / RAYS
        assert (r["nodes_per_ray"] == "") == r["spec"].startswith(("embree", "cgal"))  # blank: not written


@pytest.mark.parametrize("flags, keep", [
    (["--scene", "sphere"], lambda n: n.split("/")[0] in ("sphere", "sphere@0.5")),
    (["--scene", "sphere@0.5", "--query", "any"], lambda n: n.startswith("sphere@0.5/") and n.endswith("/any/1")),
    (["--spec", "bvh", "--spec", "grid:res=8"], lambda n: n.split("/")[3] in ("bvh:split=median", "grid:res=8")),
    (["--spec", "kdtree:split=sah,kernel=mt,leaf=8"], lambda n: n.split("/")[3] == "kdtree:split=sah"),
])
def test_filters_keep_exactly_the_matching_benchmarks(tmp_path, flags, keep):
    data = make_results(reps=2, specs=SOME[:5], tris=[1000], threads=(1,))
    data = simplified(data, 0.5, 2.0, 0.01)
    data["benchmarks"] += [dict(e, name=e["name"].replace("sphere", "torus", 1),
                                run_name=e["run_name"].replace("sphere", "torus", 1))
                           for e in make_results(reps=2, specs=SOME[:5], tris=[1000], threads=(1,))["benchmarks"]]
    path = write(tmp_path / "r.json", data)
    reports_cli("build", path, "--out", tmp_path / "report", "--csv", tmp_path / "csv", *flags)
    expected = sorted(n for n in {e["run_name"] for e in data["benchmarks"]} if keep(n))
    assert expected
    assert sorted(table_rows((tmp_path / "report" / "index.html").read_text())) == expected
    assert sorted(r["benchmark"] for r in csv.DictReader(open(tmp_path / "csv" / "benchmarks.csv"))) == expected
    specs = {n.split("/")[3] for n in expected}
    plotted = {ln["label"] for p in json.loads((tmp_path / "report" / "throughput.json").read_text())["panels"]
               for ln in p["series"]}
    assert plotted == specs


def test_a_filter_that_keeps_nothing_is_an_error(tmp_path):
    path = write(tmp_path / "r.json", make_results(reps=2, specs=SOME[:2], tris=[1000], threads=(1,)))
    r = reports_cli("build", path, "--out", tmp_path / "report", "--scene", "teapot", ok=False)
    assert r.returncode == 2 and "matches --scene teapot" in r.stderr
    assert not (tmp_path / "report").exists()


def test_two_runs_overlay_with_each_run_labelled(tmp_path):
    """The same sweep run twice, the second 25% slower: every benchmark is
    drawn once per run, in its family's colour with the run's fill, and the
    table has a row per run."""
    specs = ["grid:res=8", "bvh:split=median", "bvh:split=sah-binned", "embree:quality=medium"]
    first = make_results(reps=3, noise=0.05, specs=specs, tris=[1000, 10000], threads=(1,), queries=("closest",))
    second = copy.deepcopy(first)
    for e in second["benchmarks"]:
        e["real_time"] *= 1.25
        if "rays_per_second" in e:
            e["rays_per_second"] /= 1.25
    second["context"]["date"] = "2026-12-18T00:00:00+00:00"
    paths = [write(tmp_path / "monday.json", first), write(tmp_path / "tuesday.json", second)]
    warnings = []
    runs, bs = load_all(paths, warn=warnings.append)
    assert warnings == [] and [r.run for r in runs] == ["monday", "tuesday"] and len(bs) == 2 * len(specs) * 2
    palette = Palette.of(bs, runs[0].catalogue.families)
    figs = {p.id: p.make(bs, palette) for p in plots.ALL if p.id in ("throughput", "throughput_ratio")}
    for plot, fig in figs.items():
        for ax in fig.axes:
            lines_ = {ln.get_label(): ln for ln in ax.get_lines() if not ln.get_label().startswith("_")}
            assert 0 < len(lines_) <= MAX_LINES
            for label, ln in lines_.items():
                spec, run = re.fullmatch(r"(.*) \[(monday|tuesday)\]", label).groups()
                assert f"{spec} [{'tuesday' if run == 'monday' else 'monday'}]" in lines_  # side by side
                assert to_hex(ln.get_color()) == COLORS[LEGACY_FAMILIES.index(family_of(spec))]
                assert ln.get_fillstyle() == ("full" if run == "monday" else "none")
                data = first if run == "monday" else second
                medians = [statistics.median(repetitions(data, f"sphere/{int(x) + 2}/random/{spec}/closest/1",
                                                         "rays_per_second")) for x in ln.get_xdata()]
                if plot == "throughput":  # Mrays/s
                    assert list(ln.get_ydata()) == pytest.approx([m / 1e6 for m in medians], rel=1e-9)
                else:  # to the same run's baseline, so the slowdown cancels
                    base = [statistics.median(repetitions(
                        data, f"sphere/{int(x) + 2}/random/embree:quality=medium/closest/1", "rays_per_second"))
                        for x in ln.get_xdata()]
                    assert list(ln.get_ydata()) == pytest.approx([m / b for m, b in zip(medians, base)], rel=1e-9)
        shown = [t.get_text() for t in fig.legends[0].get_texts()]
        assert shown == [f"{s} [{r}]" for s in legend_order(specs) for r in ("monday", "tuesday")]
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)  # for a person to look at
    figs["throughput"].savefig(SCREENSHOTS / "overlay-throughput.png", dpi=60)
    page = index_page(runs, bs, [], palette, False)
    assert "2 runs overlaid: monday, tuesday" in page
    table = page.split("id=\"all-benchmarks\"")[1]
    assert re.findall(r"<th class=\"sort\">([^<]*)</th>", table)[:2] == ["run", "scene"]
    assert sorted(re.findall(r"<tr><td>(monday|tuesday)</td>", table)) == ["monday"] * 8 + ["tuesday"] * 8


def test_a_sweeps_shards_are_one_run_and_runs_with_one_name_get_their_commit(tmp_path):
    data = make_results(reps=2, specs=SOME[:4], tris=[1000], threads=(1,), queries=("closest",))
    half = len(data["benchmarks"]) // 2
    shards = [write(tmp_path / f"shard{i}.json", dict(data, benchmarks=part))
              for i, part in enumerate((data["benchmarks"][:half], data["benchmarks"][half:]))]
    runs, bs = load_all(shards)
    assert {r.run for r in runs} == {""} and {b.run for b in bs} == {""}  # one run: nothing to tell apart
    (tmp_path / "a").mkdir(), (tmp_path / "b").mkdir()
    again = dict(data, context=dict(data["context"], raybench_commit="0123456789abcdef"))
    runs, _ = load_all([write(tmp_path / "a" / "r.json", data), write(tmp_path / "b" / "r.json", again)])
    assert [r.run for r in runs] == ["r 0123abcd", "r 01234567"]
