"""Memory per triangle (structure and geometry) against scene size."""

from __future__ import annotations

from .panels import at_base_threads, one_query, panel_title, samples, size_figure


def bytes_per_triangle(benchmarks, palette):
    return size_figure(at_base_threads(one_query(benchmarks)), palette, lambda b: samples(b, "bytes_per_triangle"),
                       lambda b: b.scene, panel_title, "bytes per triangle (structure + geometry)", logy=False)
