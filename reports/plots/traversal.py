"""Work per ray from the counting traversal (in-house structures only):
nodes visited and triangles tested."""

from __future__ import annotations

from .panels import at_base_threads, panel_title, ray_count, samples, size_figure


def _figure(benchmarks, palette, counter, ylabel):
    return size_figure(at_base_threads(benchmarks), palette, lambda b: samples(b, counter),
                       lambda b: (b.scene, b.rays, b.query, ray_count(b)),
                       lambda k: panel_title(*k[:3], count=k[3]), ylabel)


def nodes_per_ray(benchmarks, palette):
    return _figure(benchmarks, palette, "nodes_per_ray", "nodes visited per ray")


def tris_per_ray(benchmarks, palette):
    return _figure(benchmarks, palette, "tris_per_ray", "triangles tested per ray")
