"""Every plot of the report: a function (benchmarks, palette) -> Figure, or
None when the results hold no data for it, and the sweep that provides it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..model import BASELINE
from . import accuracy, amortization, build, grid_resolution, memory, scaling, throughput, traversal


@dataclass(frozen=True)
class Plot:
    id: str  # file name stem
    title: str
    make: Callable
    caption: str
    provided_by: str  # shown instead of the plot when its data is absent
    note: Callable | None = None  # benchmarks -> what the caption adds about them (from their traits)

    def caption_for(self, benchmarks) -> str:
        note = self.note(benchmarks) if self.note else ""
        return f"{self.caption} {note}" if note else self.caption


def _families(benchmarks, keep):
    """The families of the benchmarks whose traits pass `keep`, in order of appearance."""
    return ", ".join(dict.fromkeys(b.family for b in benchmarks if keep(b.traits)))


def counting_note(benchmarks):
    counting = _families(benchmarks, lambda t: t.in_house)
    others = _families(benchmarks, lambda t: t.in_house is False)
    if not counting:
        return ""
    return f"Here: {counting}" + (f"; {others} cannot count theirs." if others else ".")


def watertight_note(benchmarks):
    specs = ", ".join(dict.fromkeys(b.spec for b in benchmarks if b.traits.watertight))
    return f"Watertight by construction (no leaks through shared edges and vertices): {specs}." if specs else ""


SMALL_MULTIPLES = ("A panel per structure family (in the registry's order), the panels of one scene sharing "
                   "their axes.")
SPREAD = "Points are medians of the repetitions; bars span their inter-quartile range."

ALL = [
    Plot("throughput", "Rays per second", throughput.throughput,
         f"Speed against scene size (log-log), each structure at its lowest thread count. {SMALL_MULTIPLES} "
         f"{SPREAD}",
         "any sweep, e.g. scripts/sweeps/quick.toml"),
    Plot("throughput_ratio", f"Rays per second relative to {BASELINE}", throughput.throughput_ratio,
         f"Speed divided by {BASELINE}'s median on the same scene, size, query and threads; above 1 is faster. "
         f"{SMALL_MULTIPLES} Points are medians of the repetitions; bars span the inter-quartile range of the "
         "structure's own repetitions, over the baseline's median.",
         f"a sweep that includes {BASELINE} (scripts/sweeps/quick.toml, nightly.toml, full.toml)"),
    Plot("build_time", "Build time", build.build_time,
         "Build time against triangle count (log-log); where three or more sizes were measured, the legend gives "
         "the least-squares exponent k of N^k and the range of sizes it is fitted over (two sizes would give a "
         f"slope that nothing checks). {SMALL_MULTIPLES} No spread: a result keeps only the median of its builds "
         "(build_repetitions), not each build.",
         "any sweep; the exponent needs three or more sizes (scripts/sweeps/nightly.toml, full.toml)"),
    Plot("bytes_per_triangle", "Memory", memory.bytes_per_triangle,
         f"Bytes per triangle: the structure plus the triangles it keeps. {SMALL_MULTIPLES}",
         "any sweep, e.g. scripts/sweeps/quick.toml"),
    Plot("nodes_per_ray", "Nodes visited per ray", traversal.nodes_per_ray,
         f"From the counting traversal, which raybench's own structures have. {SMALL_MULTIPLES}",
         "a sweep with one of raybench's own structures (`raybench list`)", counting_note),
    Plot("tris_per_ray", "Triangles tested per ray", traversal.tris_per_ray,
         f"From the counting traversal, which raybench's own structures have. {SMALL_MULTIPLES}",
         "a sweep with one of raybench's own structures (`raybench list`)", counting_note),
    Plot("grid_resolution", "Grid resolution", grid_resolution.grid_resolution,
         f"Uniform grid speed and memory against resolution at the largest size; res=auto as level lines (its "
         f"median). {SPREAD}",
         "a sweep with two or more fixed grid resolutions (scripts/sweeps/full.toml)"),
    Plot("kdtree_median_vs_mom", "kd-tree: nth_element against median of medians", build.kdtree_median_vs_mom,
         "The same tree built by two selection algorithms: only the build time differs.",
         "a sweep with kdtree:split=median and kdtree:split=mom (scripts/sweeps/nightly.toml, full.toml)"),
    Plot("speed_accuracy_front", "Speed against accuracy", accuracy.speed_accuracy_front,
         "Each configuration at the largest size, one panel per scene with its simplified meshes (marker by "
         "simplification ratio, colour by family); error 0 (exact) at the left, inside the axes, with a linear "
         "stretch up to one wrong answer in all the rays and a log scale above. The black line is the Pareto "
         "front (dotted beyond its last point), its points filled and named; dominated points are hollow. "
         f"{SPREAD}",
         "scripts/sweeps/tradeoff.toml", watertight_note),
    Plot("total_time", "Total time: build plus N rays", amortization.total_time,
         f"Build time plus N times the measured time per ray. {SMALL_MULTIPLES} Bands span the repetitions' "
         "inter-quartile range of the time per ray.",
         "any sweep, e.g. scripts/sweeps/quick.toml", amortization.break_even_note),
    Plot("thread_scaling", "Thread scaling", scaling.thread_scaling,
         f"Rays per second against tracing threads at the largest size. {SMALL_MULTIPLES} {SPREAD}",
         "a sweep with two or more thread counts (scripts/sweeps/full.toml)"),
]
