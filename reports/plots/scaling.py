"""Thread scaling: rays per second against the number of tracing threads,
a panel per family, each point the median of the repetitions with their
inter-quartile range."""

from __future__ import annotations

from .panels import (at_largest_size, by_spec, figure_legend, group_by, mrays, panel_title, plot_with_spread,
                     ray_count, small_multiples)


def thread_scaling(benchmarks, palette):
    bs = [b for b in at_largest_size(benchmarks) if b.counter("rays_per_second")]
    groups = {k: g for k, g in group_by(bs, lambda b: (b.scene, b.rays, b.query)).items()
              if len({b.threads for b in g}) >= 2}
    if not groups:
        return None
    sizes = {k: g[0].triangles for k, g in groups.items()}
    fig, cells = small_multiples(groups, palette,
                                 lambda k: panel_title(*k, f"{sizes[k]:,.0f} triangles", ray_count(groups[k][0])))
    for ax, _, g in cells:
        for spec, sbs in by_spec(g, palette):
            sbs = sorted(sbs, key=lambda b: b.threads)
            plot_with_spread(ax, [b.threads for b in sbs], [mrays(b) for b in sbs], spec,
                             palette(spec))
        ax.set_yscale("log")
        ax.set_xlabel("threads")
        ax.set_ylabel("Mrays/s")
        ax.xaxis.get_major_locator().set_params(integer=True)
    figure_legend(fig, [ax for ax, _, _ in cells], palette)
    return fig
