"""Total time to answer N rays, build included: T(N) = build + N * time per
ray, a panel per family. A SAH build costs more up front and pays back in
cheaper rays; the break-even N against the family's cheapest build is
marked where it falls in the plotted range."""

from __future__ import annotations

import numpy as np

from .panels import (at_base_threads, at_largest_size, by_spec, figure_legend, group_by, panel_title, quartiles,
                     ray_count, small_multiples)

RAYS = np.logspace(1, 9, 60)  # the N axis: ten rays to a billion


def total_seconds(b, n):
    return b.counter("build_seconds") + n * b.seconds_per_ray


def break_even(sah, cheap):
    """The N where sah's total time meets cheap's; None if sah never catches up."""
    build_gap = sah.counter("build_seconds") - cheap.counter("build_seconds")
    ray_gain = cheap.seconds_per_ray - sah.seconds_per_ray
    return build_gap / ray_gain if build_gap > 0 and ray_gain > 0 else None


def is_sah(b):
    return b.params.get("split", "").startswith("sah")


def _measured(benchmarks):
    return [b for b in at_largest_size(at_base_threads(benchmarks))
            if b.counter("build_seconds") is not None and b.seconds_per_ray]


def break_evens(g):
    """[(sah, cheapest, N)] of benchmarks g of one scene, rays and query:
    each SAH build against its family's cheapest other build of the same
    run, where it pays back within the plotted range of N."""
    found = []
    for fbs in group_by(g, lambda b: (b.family, b.run)).values():
        cheaper = [b for b in fbs if not is_sah(b)]
        if not cheaper:
            continue
        cheapest = min(cheaper, key=lambda b: b.counter("build_seconds"))
        for sah in filter(is_sah, fbs):
            at = break_even(sah, cheapest)
            if at is not None and RAYS[0] <= at <= RAYS[-1]:
                found.append((sah, cheapest, at))
    return found


def break_even_note(benchmarks):
    """The caption's word on break-even points: what marks them, or that
    these results have none."""
    if any(break_evens(g) for g in group_by(_measured(benchmarks), lambda b: (b.scene, b.rays, b.query)).values()):
        return "Crosses mark where a SAH build starts to pay against its family's cheapest build."
    return ("No SAH build here pays back against a cheaper build of its family within a billion rays, "
            "so no break-even is marked.")


def total_time(benchmarks, palette):
    groups = group_by(_measured(benchmarks), lambda b: (b.scene, b.rays, b.query))
    if not groups:
        return None
    sizes = {k: g[0].triangles for k, g in groups.items()}
    fig, cells = small_multiples(groups, palette,
                                 lambda k: panel_title(*k, f"{sizes[k]:,.0f} triangles", ray_count(groups[k][0])),
                                 width=4.8, height=3.8)
    for ax, _, g in cells:
        for spec, (b, *_) in by_spec(g, palette):
            style = dict(palette(spec), marker=None)
            if style.pop("fillstyle", "full") != "full":  # no marker to fill: an overlaid later run's line is thinner
                style["linewidth"] = 0.9
            ax.plot(RAYS, total_seconds(b, RAYS), label=spec, **style)
            spread = quartiles([ms / 1e3 / b.counter("rays") for ms in b.real_time_ms])
            if spread:  # the repetitions' inter-quartile range of the time per ray
                build = b.counter("build_seconds")
                ax.fill_between(RAYS, build + RAYS * spread[0], build + RAYS * spread[1], color=style["color"],
                                alpha=0.2, linewidth=0, label=f"_spread {spec}")
        notes = []
        for sah, cheapest, at in break_evens(g):
            ax.plot([at], [total_seconds(sah, at)], marker="X", markersize=14, markeredgecolor="black",
                    color=palette(sah.series)["color"], linestyle="none", label=f"_break-even {sah.series}",
                    fillstyle=palette(sah.series).get("fillstyle", "full"), zorder=5)
            notes.append(f"{sah.series} beats {cheapest.spec} after {at:.2g} rays")
        if notes:
            ax.text(0.02, 0.98, "break-even (crosses):\n" + "\n".join(notes), transform=ax.transAxes,
                    va="top", fontsize="x-small", bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.8"})
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("rays traced N")
        ax.set_ylabel("build + N rays (s)")
    figure_legend(fig, [ax for ax, _, _ in cells], palette)
    return fig
