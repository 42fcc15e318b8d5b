"""The CLI's file formats (DESIGN.md, "File formats"), read here
independently of the C++ code so the tests compare against the files
themselves, not against what raybench thinks it wrote."""

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class Mesh:
    """Triangles as float32 coordinates promoted to float64: exactly the
    numbers raybench traces, in exact arithmetic's reach."""

    vertices: np.ndarray  # (V, 3) float64 holding float32 values
    triangles: np.ndarray  # (T, 3) int64 vertex indices, fan order

    @property
    def corners(self):
        """(T, 3, 3): the three corners of every triangle."""
        return self.vertices[self.triangles]

    @property
    def diagonal(self):
        return float(np.linalg.norm(self.vertices.max(axis=0) - self.vertices.min(axis=0)))

    @property
    def center(self):
        return (self.vertices.max(axis=0) + self.vertices.min(axis=0)) / 2


def _as_float32(values):
    return np.asarray(values, dtype=np.float64).astype(np.float32).astype(np.float64)


def _fan(polygons):
    """Polygon (v0, v1, ..., vk) -> triangles (v0, vi, vi+1) in file order."""
    return [(p[0], p[i], p[i + 1]) for p in polygons for i in range(1, len(p) - 1)]


def _content_lines(path):
    for number, line in enumerate(Path(path).read_text().splitlines(), start=1):
        tokens = line.split("#", 1)[0].split()
        if tokens:
            yield number, tokens


def read_obj(path):
    vertices, polygons = [], []
    for _, tokens in _content_lines(path):
        if tokens[0] == "v":
            vertices.append([float(x) for x in tokens[1:4]])
        elif tokens[0] == "f":
            # "i", "i/t", "i/t/n" or "i//n"; negative indices count from the end.
            refs = [int(tok.split("/")[0]) for tok in tokens[1:]]
            polygons.append([r - 1 if r > 0 else len(vertices) + r for r in refs])
    return Mesh(_as_float32(vertices), np.array(_fan(polygons), dtype=np.int64).reshape(-1, 3))


def read_off(path):
    lines = list(_content_lines(path))
    header = lines[0][1]
    assert header[0].endswith("OFF"), f"{path}: not an OFF file"
    if len(header) > 1:  # counts on the header line
        counts, body = header[1:], lines[1:]
    else:
        counts, body = lines[1][1], lines[2:]
    n_vertices, n_faces = int(counts[0]), int(counts[1])
    vertices = [[float(x) for x in tokens[:3]] for _, tokens in body[:n_vertices]]
    # A face line is "k i0 ... i(k-1)" and may carry a colour after the indices.
    polygons = [[int(x) for x in tokens[1 : 1 + int(tokens[0])]] for _, tokens in body[n_vertices : n_vertices + n_faces]]
    return Mesh(_as_float32(vertices), np.array(_fan(polygons), dtype=np.int64).reshape(-1, 3))


def read_mesh(path):
    readers = {".obj": read_obj, ".off": read_off}
    return readers[Path(path).suffix.lower()](path)


@dataclass
class Rays:
    org: np.ndarray  # (R, 3) float64 holding float32 values
    dir: np.ndarray
    tmin: np.ndarray  # (R,)
    tmax: np.ndarray

    def __len__(self):
        return len(self.org)


def read_rays(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert header[:6] == ["ox", "oy", "oz", "dx", "dy", "dz"], f"{path}: header {header}"
    data = _as_float32([[float(x) for x in row] for row in body])
    n = len(data)
    tmin = data[:, header.index("tmin")] if "tmin" in header else np.zeros(n)
    tmax = data[:, header.index("tmax")] if "tmax" in header else np.full(n, np.inf)
    return Rays(data[:, 0:3], data[:, 3:6], tmin, tmax)


HITS_HEADER = ["ray", "hit", "t", "prim", "u", "v"]


@dataclass
class Hits:
    rows: list  # the raw CSV rows (strings), header excluded
    hit: np.ndarray  # (R,) bool
    t: np.ndarray  # (R,) float64, NaN on a miss
    prim: np.ndarray  # (R,) int64, -1 on a miss
    u: np.ndarray
    v: np.ndarray

    def __len__(self):
        return len(self.rows)


def read_hits(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert rows and rows[0] == HITS_HEADER, f"{path}: header {rows[:1]}, expected {HITS_HEADER}"
    body = rows[1:]

    def column(index, convert, empty):
        return np.array([convert(r[index]) if r[index] != "" else empty for r in body])

    return Hits(
        rows=body,
        hit=column(1, int, 0).astype(bool),
        t=column(2, float, np.nan),
        prim=column(3, int, -1).astype(np.int64),
        u=column(4, float, np.nan),
        v=column(5, float, np.nan),
    )
