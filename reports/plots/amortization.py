"""Total time to answer N rays, build included: T(N) = build + N * time per
ray. A SAH build costs more up front and pays back in cheaper rays; the
break-even N against the family's cheapest build is marked."""

from __future__ import annotations

import numpy as np

from .panels import at_base_threads, at_largest_size, figure_legend, group_by, panel_title, panels


def total_seconds(b, n):
    return b.counter("build_seconds") + n * b.seconds_per_ray


def break_even(sah, cheap):
    """The N where sah's total time meets cheap's; None if sah never catches up."""
    build_gap = sah.counter("build_seconds") - cheap.counter("build_seconds")
    ray_gain = cheap.seconds_per_ray - sah.seconds_per_ray
    return build_gap / ray_gain if build_gap > 0 and ray_gain > 0 else None


def is_sah(b):
    return b.params.get("split", "").startswith("sah")


def total_time(benchmarks, palette):
    bs = [b for b in at_largest_size(at_base_threads(benchmarks))
          if b.counter("build_seconds") is not None and b.seconds_per_ray]
    groups = group_by(bs, lambda b: (b.scene, b.rays, b.query))
    if not groups:
        return None
    n = np.logspace(1, 9, 60)
    fig, axes = panels(len(groups), ncols=2, width=6.0, height=4.5, legend_width=3.0)
    for ax, ((scene, rays, query), g) in zip(axes, groups.items()):
        for b in sorted(g, key=lambda b: b.spec):
            ax.plot(n, total_seconds(b, n), label=b.spec, **dict(palette(b.spec), marker=None))
        notes = []
        for family, fbs in group_by(g, lambda b: b.family).items():
            cheaper = [b for b in fbs if not is_sah(b)]
            if not cheaper:
                continue
            cheapest = min(cheaper, key=lambda b: b.counter("build_seconds"))
            for sah in filter(is_sah, fbs):
                at = break_even(sah, cheapest)
                if at is not None:
                    ax.plot([at], [total_seconds(sah, at)], marker="o", markersize=9, markerfacecolor="none",
                            color=palette.color(family), linestyle="none", label=f"_break-even {sah.spec}")
                    notes.append(f"{sah.spec} beats {cheapest.spec} after {at:.2g} rays")
        if notes:
            ax.text(0.02, 0.98, "break-even (circles):\n" + "\n".join(notes), transform=ax.transAxes,
                    va="top", fontsize="x-small", bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.8"})
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("rays traced N")
        ax.set_ylabel("build + N rays (s)")
        ax.set_title(panel_title(scene, rays, query, f"{g[0].triangles:.0f} triangles"), fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
    figure_legend(fig, axes)
    return fig
