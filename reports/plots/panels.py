"""What the plot modules share: picking a slice of the results, laying out
one panel per group, and the series a figure shows (for its data file)."""

from __future__ import annotations

import math
from collections import defaultdict

from matplotlib.figure import Figure


def group_by(benchmarks, key):
    """{key(b): [b, ...]} in a stable order (sorted keys)."""
    groups = defaultdict(list)
    for b in benchmarks:
        groups[key(b)].append(b)
    return {k: groups[k] for k in sorted(groups)}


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


def panel_title(scene, rays=None, query=None, extra=None):
    bits = [scene]
    if rays:
        bits.append(f"{rays} rays")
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


def figure_legend(fig, axes):
    """One legend for the figure, right of the panels, each label once."""
    seen = {}
    for ax in axes:
        for h, l in zip(*ax.get_legend_handles_labels()):
            seen.setdefault(l, h)
    if seen:
        legend = fig.legend(seen.values(), seen.keys(), loc="outside right upper", fontsize="small")
        for handle in legend.legend_handles:
            handle.set_alpha(1.0)  # a point faded in a panel is still its spec's key


def _plain(v):
    """A plotted value as JSON: dates as ISO 8601 text, numbers as floats."""
    return v.isoformat() if hasattr(v, "isoformat") else float(v)


def series(fig) -> list[dict]:
    """The labelled lines of each visible panel: what the figure shows, as data."""
    out = []
    for ax in fig.axes:
        if not ax.get_visible() or not ax.get_lines():
            continue
        lines = [
            {"label": ln.get_label(), "x": [_plain(v) for v in ln.get_xdata()], "y": [_plain(v) for v in ln.get_ydata()],
             "alpha": ln.get_alpha()}
            for ln in ax.get_lines()
            if not ln.get_label().startswith("_")
        ]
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


def draw_by_size(ax, benchmarks, palette, value):
    """One line per spec of value(b) against the triangle count; points where
    value is None are left out."""
    for spec, bs in group_by(benchmarks, lambda b: b.spec).items():
        pts = sorted((b.triangles, value(b)) for b in bs if value(b) is not None)
        if pts:
            ax.plot(*zip(*pts), label=spec, **palette(spec))


def size_figure(benchmarks, palette, value, key, title, ylabel, logy=True):
    """Panels of draw_by_size, one per key(b) group, a shared legend on the
    right; None when no benchmark has a value."""
    groups = {k: bs for k, bs in group_by(benchmarks, key).items() if any(value(b) is not None for b in bs)}
    if not groups:
        return None
    fig, axes = panels(len(groups), legend_width=3.0)
    for ax, (k, bs) in zip(axes, groups.items()):
        draw_by_size(ax, bs, palette, value)
        ax.set_xscale("log")
        if logy:
            ax.set_yscale("log")
        ax.set_title(title(k), fontsize="medium")
        ax.set_xlabel("triangles")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    figure_legend(fig, axes)
    return fig
