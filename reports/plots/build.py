"""Build time against scene size, a panel per family, with the fitted growth
exponent; the kd-tree's object median by nth_element against median of
medians. A point is a benchmark's `build_seconds`, the median of its
builds: the results keep no single build, so build time has no spread."""

from __future__ import annotations

from .panels import at_base_threads, by_spec, group_by, log_size_axis, loglog_fit, one_query, panels, small_multiples


def _builds(benchmarks):
    """Build time does not depend on the query: one point per (scene, spec, size)."""
    return [b for b in at_base_threads(one_query(benchmarks)) if b.counter("build_seconds")]


MIN_FIT_SIZES = 3  # two sizes give a slope through them, which no other size checks


def fit_label(triangles, seconds) -> str:
    """`  (∝ N^k, 1,000–100,000 triangles)`: the least-squares exponent over
    the sizes measured, named with their range; "" for fewer than
    MIN_FIT_SIZES sizes."""
    k = loglog_fit(triangles, seconds) if len(set(triangles)) >= MIN_FIT_SIZES else None
    return "" if k is None else f"  (∝ N^{k:.2f}, fit over {min(triangles):,.0f}–{max(triangles):,.0f} triangles)"


def build_time(benchmarks, palette):
    scenes = group_by(_builds(benchmarks), lambda b: b.scene)
    if not scenes:
        return None
    fig, cells = small_multiples(scenes, palette, lambda scene: f"{scene}, build time", width=4.8, height=3.6,
                                 legend_width=0)
    for ax, scene, bs in cells:
        for series, sbs in by_spec(bs, palette):
            sbs = sorted(sbs, key=lambda b: b.triangles)
            xs, ys = [b.triangles for b in sbs], [b.counter("build_seconds") for b in sbs]
            ax.plot(xs, ys, label=f"{series}{fit_label(xs, ys)}", **palette(series))
        log_size_axis(ax, [b.triangles for b in scenes[scene]])
        ax.set_yscale("log")
        ax.set_xlabel("triangles N")
        ax.set_ylabel("build time (s)")
        ax.legend(loc="upper left", fontsize="x-small")
    return fig


def kdtree_median_vs_mom(benchmarks, palette):
    """Both builders make the same tree (DESIGN.md); only the selection differs."""
    kd = [b for b in _builds(benchmarks) if b.family == "kdtree" and b.params.get("split") in ("median", "mom")]
    scenes = {s: bs for s, bs in group_by(kd, lambda b: b.scene).items()
              if {b.params["split"] for b in bs} == {"median", "mom"}}  # in some run, if several
    if not scenes:
        return None
    fig, axes = panels(2 * len(scenes), ncols=2, width=5.5)
    for (scene, bs), (ax_t, ax_r) in zip(scenes.items(), zip(axes[::2], axes[1::2])):
        times = {}  # (run, split): {triangles: build seconds}
        for series, sbs in group_by(bs, lambda b: b.series).items():
            sbs = sorted(sbs, key=lambda b: b.triangles)
            ax_t.plot([b.triangles for b in sbs], [b.counter("build_seconds") for b in sbs], label=series,
                      **palette(series))
            times[(sbs[0].run, sbs[0].params["split"])] = {b.triangles: b.counter("build_seconds") for b in sbs}
        for run, one in {b.run: b for b in bs}.items():
            median, mom = times.get((run, "median"), {}), times.get((run, "mom"), {})
            common = sorted(set(median) & set(mom))
            if common:  # the run's markers, in the family's colour
                label = "mom / median" + (f" [{run}]" if run else "")
                ax_r.plot(common, [mom[n] / median[n] for n in common], label=label,
                          **dict(palette(one.series), color=palette.color("kdtree"), marker="o", linestyle="-"))
        ax_r.axhline(1.0, color="black", linewidth=0.8, alpha=0.5)
        ax_t.set_yscale("log")
        ax_t.set_ylabel("build time (s)")
        ax_t.legend(fontsize="small")
        ax_r.set_ylabel("build time ratio mom / median")
        ax_r.legend(fontsize="small")
        for ax, what in ((ax_t, "build time"), (ax_r, "ratio")):
            ax.set_xscale("log")
            ax.set_xlabel("triangles")
            ax.set_title(f"{scene}: kd-tree median split, {what}", fontsize="medium")
            ax.grid(True, which="both", alpha=0.3)
    return fig
