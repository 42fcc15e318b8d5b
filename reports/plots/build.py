"""Build time against scene size, with the fitted growth exponent; the
kd-tree's object median by nth_element against median of medians."""

from __future__ import annotations

from .panels import at_base_threads, group_by, loglog_fit, one_query, panels


def _builds(benchmarks):
    """Build time does not depend on the query: one point per (scene, spec, size)."""
    return [b for b in at_base_threads(one_query(benchmarks)) if b.counter("build_seconds")]


def build_time(benchmarks, palette):
    scenes = group_by(_builds(benchmarks), lambda b: b.scene)
    if not scenes:
        return None
    fig, axes = panels(len(scenes), ncols=1, width=8.5, height=4.2, legend_width=0)
    for ax, (scene, bs) in zip(axes, scenes.items()):
        for spec, sbs in group_by(bs, lambda b: b.spec).items():
            pts = sorted((b.triangles, b.counter("build_seconds")) for b in sbs)
            k = loglog_fit(*zip(*pts))
            # Two sizes give a slope through them, not a fit: say which.
            how = "through 2 sizes" if len(pts) == 2 else f"least squares over {len(pts)} sizes"
            label = spec if k is None else f"{spec}  (∝ N^{k:.2f}, {how})"
            ax.plot(*zip(*pts), label=label, **palette(spec))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_title(f"{scene}: build time (the exponent is the log-log slope)", fontsize="medium")
        ax.set_xlabel("triangles N")
        ax.set_ylabel("build time (s)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    return fig


def kdtree_median_vs_mom(benchmarks, palette):
    """Both builders make the same tree (DESIGN.md); only the selection differs."""
    kd = [b for b in _builds(benchmarks) if b.family == "kdtree" and b.params.get("split") in ("median", "mom")]
    scenes = {s: bs for s, bs in group_by(kd, lambda b: b.scene).items()
              if {b.params["split"] for b in bs} == {"median", "mom"}}
    if not scenes:
        return None
    fig, axes = panels(2 * len(scenes), ncols=2, width=5.5)
    for (scene, bs), (ax_t, ax_r) in zip(scenes.items(), zip(axes[::2], axes[1::2])):
        times = {}
        for spec, sbs in group_by(bs, lambda b: b.spec).items():
            pts = sorted((b.triangles, b.counter("build_seconds")) for b in sbs)
            ax_t.plot(*zip(*pts), label=spec, **palette(spec))
            times[sbs[0].params["split"]] = dict(pts)
        common = sorted(set(times["median"]) & set(times["mom"]))
        ax_r.plot(common, [times["mom"][n] / times["median"][n] for n in common], label="mom / median",
                  color=palette.color("kdtree"), marker="o")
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
