"""Build time against scene size, a panel per family, with the fitted growth
exponent; the kd-tree's object median by nth_element against median of
medians. A point is a benchmark's `build_seconds`, the median of its
builds: the results keep no single build, so build time has no spread."""

from __future__ import annotations

from .panels import at_base_threads, by_spec, group_by, loglog_fit, one_query, panels, small_multiples


def _builds(benchmarks):
    """Build time does not depend on the query: one point per (scene, spec, size)."""
    return [b for b in at_base_threads(one_query(benchmarks)) if b.counter("build_seconds")]


def build_time(benchmarks, palette):
    scenes = group_by(_builds(benchmarks), lambda b: b.scene)
    if not scenes:
        return None
    fig, cells = small_multiples(scenes, palette, lambda scene: f"{scene}, build time", width=4.8, height=3.6,
                                 legend_width=0)
    for ax, _, bs in cells:
        for spec, sbs in by_spec(bs, palette):
            sbs = sorted(sbs, key=lambda b: b.triangles)
            k = loglog_fit([b.triangles for b in sbs], [b.counter("build_seconds") for b in sbs])
            # Two sizes give a slope through them, not a fit: say which.
            how = "through 2 sizes" if len(sbs) == 2 else f"least squares over {len(sbs)} sizes"
            label = spec if k is None else f"{spec}  (∝ N^{k:.2f}, {how})"
            ax.plot([b.triangles for b in sbs], [b.counter("build_seconds") for b in sbs], label=label,
                    **palette(spec))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("triangles N")
        ax.set_ylabel("build time (s)")
        ax.legend(loc="upper left", fontsize="x-small")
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
            sbs = sorted(sbs, key=lambda b: b.triangles)
            ax_t.plot([b.triangles for b in sbs], [b.counter("build_seconds") for b in sbs], label=spec,
                      **palette(spec))
            times[sbs[0].params["split"]] = {b.triangles: b.counter("build_seconds") for b in sbs}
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
