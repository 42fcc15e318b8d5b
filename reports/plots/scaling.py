"""Thread scaling: rays per second against the number of tracing threads."""

from __future__ import annotations

from .panels import at_largest_size, figure_legend, group_by, panel_title, panels


def thread_scaling(benchmarks, palette):
    bs = [b for b in at_largest_size(benchmarks) if b.counter("rays_per_second")]
    groups = {k: g for k, g in group_by(bs, lambda b: (b.scene, b.rays, b.query)).items()
              if len({b.threads for b in g}) >= 2}
    if not groups:
        return None
    fig, axes = panels(len(groups), legend_width=3.0)
    for ax, ((scene, rays, query), g) in zip(axes, groups.items()):
        for spec, sbs in group_by(g, lambda b: b.spec).items():
            pts = sorted((b.threads, b.counter("rays_per_second")) for b in sbs)
            ax.plot(*zip(*pts), label=spec, **palette(spec))
        ax.set_yscale("log")
        ax.set_xlabel("threads")
        ax.set_ylabel("rays per second")
        ax.xaxis.get_major_locator().set_params(integer=True)
        ax.set_title(panel_title(scene, rays, query, f"{g[0].triangles:.0f} triangles"), fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
    figure_legend(fig, axes)
    return fig
