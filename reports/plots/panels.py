"""What the plot modules share: picking a slice of the results, laying out
one panel per group (or per group and family), drawing a median with the
spread of its repetitions, and the series a figure shows (for its data file)."""

from __future__ import annotations

import math
import statistics
from collections import defaultdict

import numpy as np
from matplotlib.container import ErrorbarContainer
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter


def group_by(benchmarks, key):
    """{key(b): [b, ...]} in a stable order (sorted keys)."""
    groups = defaultdict(list)
    for b in benchmarks:
        groups[key(b)].append(b)
    return {k: groups[k] for k in sorted(groups)}


def by_spec(benchmarks, palette):
    """[(series, its benchmarks)] in the palette's legend order: a line per
    spec, and per run where a report overlays several (Benchmark.series)."""
    groups = group_by(benchmarks, lambda b: b.series)
    return [(spec, groups[spec]) for spec in palette.ordered(groups)]


def at_base_threads(benchmarks):
    """Each (scene, rays, query) at its smallest thread count: curves over
    size or parameters compare like with like."""
    lowest = {}
    for b in benchmarks:
        k = (b.scene, b.rays, b.query)
        lowest[k] = min(lowest.get(k, b.threads), b.threads)
    return [b for b in benchmarks if b.threads == lowest[(b.scene, b.rays, b.query)]]


def at_largest_size(benchmarks):
    """Each scene at its largest triangle count."""
    largest = {}
    for b in benchmarks:
        largest[b.scene] = max(largest.get(b.scene, b.tris), b.tris)
    return [b for b in benchmarks if b.tris == largest[b.scene]]


def one_query(benchmarks):
    """For what does not depend on the query (build, memory): closest if
    measured, else any."""
    queries = {}
    for b in benchmarks:
        if queries.get(b.scene) != "closest":
            queries[b.scene] = b.query
    return [b for b in benchmarks if b.query == queries[b.scene]]


def ray_count(b) -> int:
    """The rays of b's ray set, which a panel's title gives with their kind."""
    return int(b.counter("rays") or 0)


def panel_title(scene, rays=None, query=None, extra=None, count=None):
    """`scene, 10,000 random rays, closest, extra`: rays is the ray kind,
    count how many."""
    bits = [scene]
    if rays:
        bits.append(f"{count:,} {rays} rays" if count else f"{rays} rays")
    if query:
        bits.append(query)
    if extra:
        bits.append(extra)
    return ", ".join(bits)


def panels(n, ncols=3, width=5.2, height=3.8, legend_width=0.0):
    """A figure with n panels in a grid, extra room on the right for a legend."""
    ncols = min(n, ncols)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(width * ncols + legend_width, height * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
    for ax in axes[n:]:
        ax.set_visible(False)
    return fig, list(axes[:n])


def figure_legend(fig, axes, palette=None):
    """One legend for the figure, right of the panels, each label once; with
    a palette, its specs in the palette's order (the registry's families,
    then the sweep's order of specs), whatever the panels' order."""
    seen = {}
    for ax in axes:
        for h, l in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(l, h)
    labels = palette.ordered(seen) if palette else list(seen)
    if labels:
        # Constrained layout makes room outside the panels; fixed margins keep it (small_multiples).
        loc = "outside right upper" if fig.get_layout_engine() else "upper right"
        legend = fig.legend([seen[l] for l in labels], labels, loc=loc, fontsize="small")
        for handle in legend.legend_handles:
            handle.set_alpha(1.0)  # a point faded in a panel is still its spec's key


# --- spread over the repetitions -----------------------------------------------


def samples(b, key):
    """A counter's value in each repetition of b where it was written: what
    a point's median and spread are taken over."""
    return [r[key] for r in b.repetition_counters if key in r and math.isfinite(r[key])]


def mrays(b):
    """Each repetition's speed in Mrays/s, the unit of every rate plot."""
    return [r / 1e6 for r in samples(b, "rays_per_second")]


def quartiles(values):
    """The first and third quartiles (numpy's linear interpolation between
    order statistics); None for fewer than two values."""
    if len(values) < 2:
        return None
    q1, q3 = np.percentile(values, [25, 75])
    return float(q1), float(q3)


def plot_with_spread(ax, xs, repetitions, label, style):
    """A line through the medians of `repetitions` (one list of values per
    x), with an error bar over each point's inter-quartile range (style may
    set its capsize); a plain line where no point varies (a count, a single
    repetition)."""
    ys = [statistics.median(r) for r in repetitions]
    spread = [quartiles(r) or (y, y) for r, y in zip(repetitions, ys)]
    if all(lo == hi for lo, hi in spread):
        return ax.plot(xs, ys, label=label, **style)
    yerr = [[y - lo for y, (lo, _) in zip(ys, spread)], [hi - y for y, (_, hi) in zip(ys, spread)]]
    bars = ax.errorbar(xs, ys, yerr=yerr, label=f"_{label}", **{"capsize": 3, "elinewidth": 1.0, **style})
    bars.lines[0].set_label(label)  # the line through the medians is the series, and its legend key
    return bars


def _spreads(ax):
    """{data line: (lows, highs)} of the axes' error bars."""
    out = {}
    for c in ax.containers:
        if isinstance(c, ErrorbarContainer) and c.has_yerr:
            line, _, (bars, *_) = c.lines
            segments = bars.get_segments()
            out[line] = ([float(s[0][1]) for s in segments], [float(s[1][1]) for s in segments])
    return out


def series(fig) -> list[dict]:
    """The labelled lines of each visible panel: what the figure shows, as
    data; a line with error bars also has the quartiles they span (y_q1,
    y_q3)."""
    out = []
    for ax in fig.axes:
        if not ax.get_visible() or not ax.get_lines():
            continue
        spreads = _spreads(ax)
        lines = []
        for ln in ax.get_lines():
            if ln.get_label().startswith("_"):
                continue
            line = {"label": ln.get_label(), "x": [float(v) for v in ln.get_xdata()],
                    "y": [float(v) for v in ln.get_ydata()], "alpha": ln.get_alpha()}
            if ln in spreads:
                line["y_q1"], line["y_q3"] = spreads[ln]
            lines.append(line)
        out.append({"title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(), "series": lines})
    return out


def loglog_fit(xs, ys):
    """Least-squares slope of log y against log x: the exponent k of y ~ x^k."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y > 0]
    if len({p[0] for p in pts}) < 2:
        return None
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    return sum((px - mx) * (py - my) for px, py in pts) / sum((px - mx) ** 2 for px, _ in pts)


# --- small multiples: a panel per structure family -----------------------------

MAX_LINES = 6  # per panel: a family with more specs continues in the next panel
MAX_COLUMNS = 3  # a group's panels wrap onto further rows beyond these


# Room around each panel, in inches: its y tick labels and label on the
# left, its x tick labels and label below, its title above.
PANEL_LEFT, PANEL_RIGHT, PANEL_BOTTOM, PANEL_TOP = 0.85, 0.15, 0.6, 0.35


def panel_margins(fig_width, fig_height, ncols, nrows, width, height, legend_width):
    """GridSpec keywords for panels of width x height inches each, whatever
    the figure's size, with legend_width inches on the right for the legend."""
    axes_w, axes_h = width - PANEL_LEFT - PANEL_RIGHT, height - PANEL_BOTTOM - PANEL_TOP
    return {"left": PANEL_LEFT / fig_width, "right": 1 - (PANEL_RIGHT + legend_width) / fig_width,
            "bottom": PANEL_BOTTOM / fig_height, "top": 1 - PANEL_TOP / fig_height,
            "wspace": (PANEL_LEFT + PANEL_RIGHT) / axes_w, "hspace": (PANEL_BOTTOM + PANEL_TOP) / axes_h}


def small_multiples(groups, palette, title, width=4.6, height=3.4, legend_width=3.2):
    """A block of panels per group ({key: benchmarks}), one panel per family
    in the registry's order, MAX_COLUMNS to a row (a family with more than
    MAX_LINES lines, one per spec and overlaid run, takes several panels), the same family in the same place
    in every block; x and y shared within a block, so a block compares one
    group across families on one scale. A family a group
    lacks leaves its place blank. Returns the figure and [(axes, key,
    benchmarks)]."""
    places = []  # (family, its specs in this panel), the same for every group
    runs = len({b.run for bs in groups.values() for b in bs})
    per_panel = max(1, MAX_LINES // runs)  # each spec a line per overlaid run
    for family in palette.families:
        specs = palette.ordered({b.spec for bs in groups.values() for b in bs if b.family == family})
        places += [(family, set(specs[i:i + per_panel])) for i in range(0, len(specs), per_panel)]
    ncols = min(len(places), MAX_COLUMNS)
    rows_per_group = math.ceil(len(places) / ncols)
    fig_width, fig_height = width * ncols + legend_width, height * rows_per_group * len(groups)
    fig = Figure(figsize=(fig_width, fig_height))
    # Fixed margins, not constrained layout: every panel has the same ticks,
    # labels and title, and measuring them took most of the report's time.
    rows = rows_per_group * len(groups)
    grid = fig.subplots(rows, ncols, squeeze=False, gridspec_kw=panel_margins(fig_width, fig_height, ncols, rows, width,
                                                                             height, legend_width))
    cells = []
    for g, (key, bs) in enumerate(groups.items()):
        block = grid[g * rows_per_group:(g + 1) * rows_per_group].ravel()
        for ax in block[len(places):]:
            fig.delaxes(ax)  # removed, not hidden: the layout measures every axes it holds
        shared = None
        for ax, (family, specs) in zip(block, places):
            members = [b for b in bs if b.spec in specs]
            if not members:
                fig.delaxes(ax)
                continue
            if shared is None:
                shared = ax
            else:  # within a block only: matplotlib lays out shared axes' ticks in time quadratic in their number
                ax.sharex(shared)
                ax.sharey(shared)
            ax.set_title(f"{family}: {title(key)}", fontsize="small")
            ax.tick_params(labelbottom=True, labelleft=True)  # shared, yet each panel reads alone
            ax.grid(True, which="both", alpha=0.3)
            cells.append((ax, key, members))
    return fig, cells


def log_size_axis(ax, sizes):
    """A log x axis of triangle counts; a decade around a block's one size,
    where matplotlib would otherwise squeeze the axis onto the point and
    leave its shared panels without a frame."""
    ax.set_xscale("log")
    if len(set(sizes)) == 1:
        ax.set_xlim(sizes[0] / 10**0.5, sizes[0] * 10**0.5)
        ax.set_xticks([sizes[0]], [f"{sizes[0]:,.0f}"])  # the count itself, in full
        ax.xaxis.set_minor_formatter(NullFormatter())  # within a decade matplotlib labels every minor tick


def size_figure(benchmarks, palette, value, key, title, ylabel, logy=True):
    """Small multiples (a block per key(b) group, a panel per family) of one
    line per spec: value(b), a list of its repetitions' values, against the
    triangle count, a median with the repetitions' inter-quartile range;
    None when no benchmark has a value (an empty list)."""
    groups = group_by([b for b in benchmarks if value(b)], key)  # no panel for a family without values
    if not groups:
        return None
    fig, cells = small_multiples(groups, palette, title)
    for ax, key, bs in cells:
        for spec, sbs in by_spec(bs, palette):
            sbs = sorted(sbs, key=lambda b: b.triangles)
            plot_with_spread(ax, [b.triangles for b in sbs], [value(b) for b in sbs], spec, palette(spec))
        log_size_axis(ax, [b.triangles for b in groups[key]])
        if logy:
            ax.set_yscale("log")
        ax.set_xlabel("triangles")
        ax.set_ylabel(ylabel)
    figure_legend(fig, [ax for ax, _, _ in cells], palette)
    return fig
