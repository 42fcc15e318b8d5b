"""One colour per structure family, the same in every plot of a report;
variants of a family differ by line style and marker."""

from __future__ import annotations

import itertools

FAMILY_COLORS = {
    "brute": "#7f7f7f",
    "grid": "#2ca02c",
    "kdtree": "#ff7f0e",
    "bvh": "#1f77b4",
    "embree": "#d62728",
    "cgal": "#9467bd",
}
OTHER_COLOR = "#17becf"
LINESTYLES = ["-", "--", ":", "-."]
MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*", "<", ">"]


def family_of(spec: str) -> str:
    return spec.split(":")[0]


class Palette:
    """Styles for a report's specs, fixed once for all its plots so that a
    spec looks the same everywhere."""

    def __init__(self, specs):
        self._styles = {}
        by_family: dict[str, list[str]] = {}
        for spec in sorted(set(specs)):
            by_family.setdefault(family_of(spec), []).append(spec)
        for family, members in by_family.items():
            variants = itertools.product(LINESTYLES, MARKERS) if len(members) > len(MARKERS) else zip(
                itertools.cycle(LINESTYLES), MARKERS
            )
            for spec, (ls, marker) in zip(members, variants):
                self._styles[spec] = {"color": self.color(family), "linestyle": ls, "marker": marker}

    @staticmethod
    def color(family: str) -> str:
        return FAMILY_COLORS.get(family, OTHER_COLOR)

    def __call__(self, spec: str) -> dict:
        return self._styles.get(spec, {"color": self.color(family_of(spec)), "linestyle": "-", "marker": "o"})
