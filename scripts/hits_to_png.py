#!/usr/bin/env python3
"""Pictures from raybench's own traces (used by scripts/render_scenes).

`shade`: for each scene NAME, reads WORK/NAME.obj, WORK/NAME-rays.csv and
WORK/NAME-hits.csv (one camera ray per pixel, row-major, square image) and
writes OUT/NAME.png: each hit is lit by a headlight (|cos| between the ray
and its triangle's normal, since triangles are two-sided) and tinted by the
normal's axis, so faces of different orientation read apart; misses are
white. Also writes OUT/index.png, a contact sheet of all scenes.

`camera`: writes a pinhole camera's rays (the RAYS format) from a given eye
towards a target, for a scene that `raybench rays camera`, which always looks
from outside the bounds, cannot show.
"""
import argparse
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_obj(path):
    """Vertices and triangles of an OBJ (polygons fan-triangulated, as raybench does)."""
    vertices, triangles = [], []
    for line in open(path):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            vertices.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            corners = [int(p.split("/")[0]) - 1 for p in parts[1:]]
            triangles.extend([corners[0], corners[k], corners[k + 1]] for k in range(1, len(corners) - 1))
    return np.array(vertices, dtype=np.float64), np.array(triangles, dtype=np.int64).reshape(-1, 3)


def read_csv(path):
    """A CSV with a header as a dict of float columns (empty fields are NaN)."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [[float(x) if x else math.nan for x in line.strip().split(",")] for line in f if line.strip()]
    table = np.array(rows, dtype=np.float64).reshape(-1, len(header))
    return {name: table[:, i] for i, name in enumerate(header)}


def shade(work, name):
    vertices, triangles = read_obj(work / f"{name}.obj")
    rays = read_csv(work / f"{name}-rays.csv")
    hits = read_csv(work / f"{name}-hits.csv")
    count = len(hits["ray"])
    size = math.isqrt(count)
    if size * size != count:
        sys.exit(f"{name}: {count} rays is not a square image")

    image = np.ones((count, 3))
    hit = hits["hit"] == 1
    prim = hits["prim"][hit].astype(np.int64)
    p0, p1, p2 = (vertices[triangles[prim, k]] for k in range(3))
    normal = np.cross(p1 - p0, p2 - p0)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    direction = np.stack([rays["dx"], rays["dy"], rays["dz"]], axis=1)[hit]
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    light = np.abs(np.sum(normal * direction, axis=1))[:, None]
    tint = 0.55 + 0.45 * np.abs(normal)
    image[hit] = (0.15 + 0.85 * light) * tint
    return image.reshape(size, size, 3)


def camera(args):
    eye, target = np.array(args.eye), np.array(args.target)
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    tan_half = math.tan(math.radians(args.fov / 2))
    s = (2 * (np.arange(args.size) + 0.5) / args.size - 1) * tan_half
    sx, sy = np.meshgrid(s, -s)  # row-major, top row first
    d = forward + sx.reshape(-1, 1) * right + sy.reshape(-1, 1) * up
    rows = np.hstack([np.tile(eye, (len(d), 1)), d])
    np.savetxt(args.out, rows, delimiter=",", fmt="%.17g", header="ox,oy,oz,dx,dy,dz", comments="")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    s = sub.add_parser("shade")
    s.add_argument("--work", type=Path, required=True)
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("names", nargs="+")
    c = sub.add_parser("camera")
    c.add_argument("--eye", type=float, nargs=3, required=True)
    c.add_argument("--target", type=float, nargs=3, required=True)
    c.add_argument("--fov", type=float, default=50.0, help="full field of view in degrees")
    c.add_argument("--size", type=int, default=256)
    c.add_argument("--out", required=True)
    args = parser.parse_args()

    if args.command == "camera":
        camera(args)
        return
    images = {name: shade(args.work, name) for name in args.names}
    for name, image in images.items():
        plt.imsave(args.out / f"{name}.png", image)
    columns = 4
    rows = -(-len(images) // columns)
    figure, axes = plt.subplots(rows, columns, figsize=(3 * columns, 3.2 * rows))
    for ax in axes.flat:
        ax.axis("off")
    for ax, (name, image) in zip(axes.flat, images.items()):
        ax.imshow(image)
        ax.set_title(name)
    figure.tight_layout()
    figure.savefig(args.out / "index.png", dpi=100)


if __name__ == "__main__":
    main()
