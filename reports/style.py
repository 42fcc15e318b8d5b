"""One colour per structure family, the same in every plot of a report:
the family's index in the registry's order (the results' `raybench` block,
model.Catalogue) picks it, so the colours never depend on family names.
Variants of a family differ by line style and marker; the runs a report
overlays, by the markers' fill (filled, hollow, half-filled)."""

from __future__ import annotations

import itertools
from typing import Iterable, Mapping

# Indexed by the family's place in the registry; with the registry's order of
# today (brute, grid, kdtree, bvh, embree, cgal) these are grey, green,
# orange, blue, red and purple.
COLORS = ["#7f7f7f", "#2ca02c", "#ff7f0e", "#1f77b4", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#bcbd22",
          "#17becf"]
LINESTYLES = ["-", "--", ":", "-."]
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*", "<", ">"]
RUN_FILLS = ["full", "none", "left", "bottom", "right", "top"]  # the first run's markers filled, the next hollow...


class Palette:
    """Styles for a report's specs, fixed once for all its plots so that a
    spec looks the same everywhere. families: the registry's order (a family
    not in it comes after, by name); spec_families: each spec's family;
    series: each overlaid run's line, by its label (Benchmark.series), as
    (spec, run index)."""

    def __init__(self, families: Iterable[str], spec_families: Mapping[str, str],
                 series: Mapping[str, tuple[str, int]] = {}):
        families = tuple(families)
        self._series = dict(series)
        self.families = families + tuple(sorted(set(spec_families.values()) - set(families)))
        self._spec_families = dict(spec_families)
        self._styles = {}
        by_family: dict[str, list[str]] = {}
        for spec in sorted(spec_families):
            by_family.setdefault(spec_families[spec], []).append(spec)
        for family, members in by_family.items():
            variants = itertools.product(LINESTYLES, MARKERS) if len(members) > len(MARKERS) else zip(
                itertools.cycle(LINESTYLES), MARKERS
            )
            for spec, (ls, marker) in zip(members, variants):
                self._styles[spec] = {"color": self.color(family), "linestyle": ls, "marker": marker}

    @staticmethod
    def of(benchmarks, families: Iterable[str]) -> Palette:
        runs = list(dict.fromkeys(b.run for b in benchmarks))
        return Palette(families, {b.spec: b.family for b in benchmarks},
                       {b.series: (b.spec, runs.index(b.run)) for b in benchmarks if b.run})

    def ordered(self, labels: Iterable[str]) -> list[str]:
        """Labels in the one legend order of every plot: specs by their
        family's place in the registry, within a family as the results list
        them (the sweep's order); other labels (a front, a key) after, as given."""
        labels = list(labels)
        families = {f: i for i, f in enumerate(self.families)}
        rank = {spec: (families[f], i) for i, (spec, f) in enumerate(self._spec_families.items())}

        def key(label):
            spec, run = self._series.get(label, (label, 0))
            return (*rank.get(spec, (len(families), labels.index(label))), run)

        return sorted(labels, key=key)

    def color(self, family: str) -> str:
        i = self.families.index(family) if family in self.families else len(self.families)
        return COLORS[i % len(COLORS)]

    def __call__(self, label: str) -> dict:
        """The style of a spec, or of an overlaid run's line (its spec's,
        with that run's fill). A spec the palette was not made with gets the
        colour after every family's."""
        spec, run = self._series.get(label, (label, 0))
        style = self._styles.get(spec, {"color": self.color(self._spec_families.get(spec, "")), "linestyle": "-",
                                        "marker": "o"})
        return {**style, "fillstyle": RUN_FILLS[run % len(RUN_FILLS)]} if run else style
