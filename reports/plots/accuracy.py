"""The speed-accuracy front: rays per second against the error rate on the
same rays, the Pareto frontier drawn and dominated configurations faded."""

from __future__ import annotations

from .panels import at_base_threads, at_largest_size, figure_legend, group_by, panel_title, panels


def pareto_front(points):
    """The (error, speed) points no other point beats on both (lower error,
    higher speed), by increasing error."""
    front = []
    for err, speed in sorted(points, key=lambda p: (p[0], -p[1])):
        if not front or speed > front[-1][1]:
            front.append((err, speed))
    return front


def speed_accuracy_front(benchmarks, palette):
    bs = [b for b in at_largest_size(at_base_threads(benchmarks))
          if b.error_rate is not None and b.counter("rays_per_second")]
    groups = {k: g for k, g in group_by(bs, lambda b: (b.scene, b.rays, b.query)).items() if len(g) >= 2}
    if not groups:
        return None
    fig, axes = panels(len(groups), ncols=2, width=6.0, height=4.5, legend_width=3.0)
    for ax, ((scene, rays, query), g) in zip(axes, groups.items()):
        front = pareto_front([(b.error_rate, b.counter("rays_per_second")) for b in g])
        for b in g:
            style = dict(palette(b.spec), linestyle="none", markersize=8)
            on_front = (b.error_rate, b.counter("rays_per_second")) in front
            ax.plot([b.error_rate], [b.counter("rays_per_second")], label=b.spec, alpha=1.0 if on_front else 0.25,
                    **style)
        ax.plot(*zip(*front), label="Pareto front", color="black", linewidth=1.0, drawstyle="steps-post",
                zorder=0)
        # Zero errors are common: a linear stretch below one error in all the rays.
        ax.set_xscale("symlog", linthresh=1.0 / max(b.counter("rays") for b in g))
        ax.set_xlim(left=0)
        ax.set_yscale("log")
        ax.set_xlabel("error rate: wrong answers / rays (simplified mesh: or p99 hit distance / diagonal)")
        ax.set_ylabel("rays per second")
        ax.set_title(panel_title(scene, rays, query, f"{g[0].triangles:.0f} triangles"), fontsize="medium")
        ax.grid(True, which="both", alpha=0.3)
    figure_legend(fig, axes)
    return fig
