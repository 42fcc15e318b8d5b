"""The speed-accuracy front: rays per second against the error rate on the
same rays, one panel per scene with every structure and every simplified
mesh of it (marker by simplification ratio, colour by family), the Pareto
frontier drawn and dominated configurations faded."""

from __future__ import annotations

import math

from matplotlib.lines import Line2D

from .panels import at_base_threads, at_largest_size, group_by, mrays, panel_title, panels, plot_with_spread, ray_count

# The full mesh is a circle; coarser meshes take these in order of ratio.
RATIO_MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*"]
DOMINATED_ALPHA = 0.6  # hollow, in the family's colour


def pareto_front(points):
    """The (error, speed) points no other point beats on both (lower error,
    higher speed), by increasing error."""
    front = []
    for err, speed in sorted(points, key=lambda p: (p[0], -p[1])):
        if not front or speed > front[-1][1]:
            front.append((err, speed))
    return front


def _label(b):
    return b.spec if b.simplify == 1.0 else f"{b.spec} @{b.simplify:g}"


def _key(b):
    """A panel: a scene with its simplified meshes, its rays and query, and
    its run where a report overlays several (side by side: the front is
    each run's own, and fill marks it)."""
    return (b.base_scene, b.rays, b.query, b.run)


def speed_accuracy_front(benchmarks, palette):
    bs = [b for b in at_largest_size(at_base_threads(benchmarks))
          if b.error_rate is not None and b.counter("rays_per_second")]
    groups = {k: g for k, g in group_by(bs, _key).items() if len(g) >= 2}
    if not groups:
        return None
    ratios = sorted({b.simplify for b in bs}, reverse=True)
    marker = {r: RATIO_MARKERS[i % len(RATIO_MARKERS)] for i, r in enumerate(ratios)}
    fig, axes = panels(len(groups), ncols=2, width=6.5, height=4.8, legend_width=2.4)
    for ax, ((scene, rays, query, run), g) in zip(axes, groups.items()):
        front = pareto_front([(b.error_rate, b.counter("rays_per_second") / 1e6) for b in g])
        for b in g:
            color = palette(b.spec)["color"]
            point = (b.error_rate, b.counter("rays_per_second") / 1e6)
            on_front = point in front
            style = dict(color=color, marker=marker[b.simplify], linestyle="none", markersize=9,
                         markeredgecolor="black" if on_front else color,
                         markerfacecolor=color if on_front else "none", alpha=1.0 if on_front else DOMINATED_ALPHA,
                         zorder=3 if on_front else 2, capsize=0)  # caps would cross a hollow marker
            plot_with_spread(ax, [b.error_rate], [mrays(b)], _label(b), style)
            if on_front:  # named left of the point in the front's right half, up and down by turns
                i = front.index(point)
                right_half = i >= len(front) / 2
                ax.annotate(_label(b), point, xytext=(-6 if right_half else 6, 5 if i % 2 == 0 else -11),
                            textcoords="offset points", ha="right" if right_half else "left", fontsize="x-small")
        # Zero errors are common: a linear stretch below one wrong answer in
        # all the rays, and room left of 0 so an exact point shows whole.
        one_wrong = 1.0 / max(b.counter("rays") for b in g)
        worst = max(b.error_rate for b in g)
        right = max(worst * 4, one_wrong * 10)
        ax.set_xscale("symlog", linthresh=one_wrong, linscale=0.5)
        ax.set_xlim(-one_wrong * 0.6, right)
        # 0, then the decades of the log part only: ticks inside the linear stretch crowd the 0.
        decades = range(math.ceil(math.log10(one_wrong)), math.ceil(math.log10(right)))
        ax.set_xticks([0.0] + [10.0 ** k for k in decades])
        ax.plot(*zip(*front), label="Pareto front", color="black", linewidth=1.0, drawstyle="steps-post", zorder=1)
        # Beyond the last front point nothing is faster, at any larger error.
        ax.plot([front[-1][0], right], [front[-1][1]] * 2, color="black", linewidth=1.0, linestyle=":",
                label="_front beyond", zorder=1)
        speeds = [b.counter("rays_per_second") / 1e6 for b in g]
        ax.set_yscale("log")
        ax.set_ylim(min(speeds) / 1.6, max(speeds) * 1.6)
        ax.set_xlabel("error rate (0: exact): wrong answers / rays; simplified mesh: or p99 hit distance / diagonal")
        ax.set_ylabel("Mrays/s")
        title = panel_title(scene, rays, query, f"{max(b.triangles for b in g):,.0f} triangles"
                            + (f", run {run}" if run else ""), max(ray_count(b) for b in g))
        ax.set_title(title, fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
    families = [f for f in palette.families if any(b.family == f for b in bs)]
    key = [Line2D([], [], color=palette.color(f), marker="o", linestyle="none", label=f) for f in families]
    if len(ratios) > 1:
        key += [Line2D([], [], color="0.4", marker=marker[r], linestyle="none",
                       label="full mesh" if r == 1.0 else f"mesh simplified @{r:g}") for r in ratios]
    key += [Line2D([], [], color="0.4", marker="o", markerfacecolor="none", linestyle="none", label="dominated"),
            Line2D([], [], color="black", linewidth=1.0, label="Pareto front")]
    fig.legend(handles=key, loc="outside right upper", fontsize="small")
    return fig
