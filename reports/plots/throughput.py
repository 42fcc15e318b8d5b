"""Rays per second against scene size, absolute and relative to Embree,
each point the median of the repetitions with their inter-quartile range."""

from __future__ import annotations

from ..model import BASELINE, is_baseline
from .panels import at_base_threads, mrays, panel_title, ray_count, samples, size_figure


def _key(b):
    return (b.scene, b.rays, b.query, b.threads, ray_count(b))


def _title(k):
    return panel_title(k[0], k[1], k[2], f"{k[3]} thread{'s' if k[3] > 1 else ''}", k[4])


def throughput(benchmarks, palette):
    return size_figure(at_base_threads(benchmarks), palette, mrays, _key, _title, "Mrays/s")


def baseline_label(benchmarks):
    """The canonical label of the baseline (the sweep may spell it with its
    defaults), or None if it was not measured."""
    for b in benchmarks:
        if is_baseline(b.spec):
            return b.label
    return None


def throughput_ratio(benchmarks, palette):
    """rays/s over the baseline's median at the same scene, size, query and
    threads, of the same run where a report overlays several: the spread is
    that of the structure's own repetitions."""
    label = baseline_label(benchmarks)
    if label is None:
        return None
    base = {(b.run, b.scene, b.tris, b.rays, b.query, b.threads): b.counter("rays_per_second")
            for b in benchmarks if b.label == label}

    def ratios(b):
        ref = base.get((b.run, b.scene, b.tris, b.rays, b.query, b.threads))
        return [r / ref for r in samples(b, "rays_per_second")] if ref else []

    fig = size_figure(at_base_threads(benchmarks), palette, ratios, _key, _title, f"rays/s relative to {BASELINE}")
    if fig:
        for ax in fig.axes:
            ax.axhline(1.0, color="black", linewidth=0.8, alpha=0.5)
    return fig
