"""The uniform grid's resolution curve: speed and memory against cells along
the longest axis, with `res=auto` (Cleary's lambda * N cells) marked. The
results do not record the resolution auto chose, so auto is a level line
(at its median). Speeds are medians with the repetitions' inter-quartile
range."""

from __future__ import annotations

import statistics

from .panels import at_base_threads, at_largest_size, group_by, mrays, one_query, panels, plot_with_spread, samples


def _variant(b):
    """What besides the resolution makes a grid (lambda only matters for
    auto), and its run where a report overlays several."""
    params = ",".join(f"{k}={v}" for k, v in sorted(b.params.items()) if k not in ("res", "lambda"))
    return f"{params} [{b.run}]" if b.run else params


def grid_resolution(benchmarks, palette):
    grids = [b for b in at_largest_size(at_base_threads(one_query(benchmarks))) if b.family == "grid"]
    scenes = {s: bs for s, bs in group_by(grids, lambda b: b.scene).items()
              if len({b.params.get("res") for b in bs if b.params.get("res", "auto") != "auto"}) >= 2}
    if not scenes:
        return None
    color = palette.color("grid")
    fig, axes = panels(2 * len(scenes), ncols=2, width=5.8)
    for (scene, bs), (ax_s, ax_m) in zip(scenes.items(), zip(axes[::2], axes[1::2])):
        fixed = [b for b in bs if b.params.get("res") != "auto"]
        autos = [b for b in bs if b.params.get("res") == "auto"]
        for ax, values, ylabel in ((ax_s, mrays, "Mrays/s"),
                                   (ax_m, lambda b: [m / 2**20 for m in samples(b, "memory_bytes")], "memory (MiB)")):
            for i, (variant, vbs) in enumerate(group_by(fixed, _variant).items()):
                vbs = sorted(vbs, key=lambda b: int(b.params["res"]))
                plot_with_spread(ax, [int(b.params["res"]) for b in vbs], [values(b) for b in vbs],
                                 f"grid res=N ({variant})",
                                 {"color": color, "marker": "o", "linestyle": ["-", "--", ":", "-."][i % 4]})
            for i, a in enumerate(autos):
                ax.axhline(statistics.median(values(a)), color="black", linestyle=[":", "--", "-."][i % 3],
                           linewidth=1.2, label=f"{a.series} (λ={a.params.get('lambda')}, {_variant(a)})")
            ax.set_xscale("log", base=2)
            resolutions = sorted({int(b.params["res"]) for b in fixed})
            ax.set_xticks(resolutions, [str(r) for r in resolutions])
            ax.minorticks_off()
            ax.set_yscale("log")
            ax.set_xlabel("grid resolution (cells along the longest axis)")
            ax.set_ylabel(ylabel)
            ax.set_title(f"{scene}, {bs[0].triangles:,.0f} triangles, {bs[0].query}", fontsize="medium")
            ax.grid(True, which="both", alpha=0.3)
        ax_m.legend(fontsize="x-small", loc="upper left")
    return fig
