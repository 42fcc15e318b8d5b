"""Writes the fuzzers' seed inputs: small meshes and rays made by the
generators (`raybench gen`, `raybench rays`), each mesh also in the encodings
`gen` does not write (ASCII PLY, binary OFF, ASCII and binary STL), and the
shipped sweep files. Deterministic (fixed seeds), so the seeds are not kept
in the repository: scripts/fuzz makes them afresh.

    python3 tests/fuzz/seeds.py RAYBENCH_BINARY OUT_DIR   # OUT_DIR/<target>/...
"""

import shutil
import struct
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

# Small and varied: a closed sphere, a fan of shared-vertex slivers, a soup
# with zero-area triangles (repeated corners) mixed in.
MESHES = {
    "sphere": ["sphere", "--tris", "40"],
    "fan": ["fan", "--tris", "12"],
    "soup": ["soup", "--tris", "8", "--set", "degenerate=0.25"],
}
RAY_KINDS = {"random": [], "camera": [], "axis": []}


def read_obj(path):
    """The vertices and triangles of an OBJ file that `raybench gen` wrote."""
    vertices, faces = [], []
    for line in path.read_text().splitlines():
        tok = line.split()
        if tok and tok[0] == "v":
            vertices.append(tuple(float(x) for x in tok[1:4]))
        elif tok and tok[0] == "f":
            faces.append(tuple(int(i.split("/")[0]) - 1 for i in tok[1:]))
    return vertices, faces


def ascii_ply(vertices, faces):
    head = (f"ply\nformat ascii 1.0\nelement vertex {len(vertices)}\nproperty float x\nproperty float y\n"
            f"property float z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    return (head + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in vertices)
            + "".join(f"{len(f)} {' '.join(map(str, f))}\n" for f in faces)).encode()


def binary_off(vertices, faces):
    """Geomview's binary OFF: big-endian counts, coordinates and faces (each
    with its colour count, 0)."""
    out = b"OFF BINARY\n" + struct.pack(">3i", len(vertices), len(faces), 0)
    out += b"".join(struct.pack(">3f", *v) for v in vertices)
    out += b"".join(struct.pack(f">{len(f) + 2}i", len(f), *f, 0) for f in faces)
    return out


def ascii_stl(vertices, faces):
    facet = "facet normal 0 0 0\nouter loop\n{}endloop\nendfacet\n"
    return ("solid fuzz\n" + "".join(facet.format("".join(f"vertex {x!r} {y!r} {z!r}\n" for x, y, z in
                                                          (vertices[i] for i in f))) for f in faces)
            + "endsolid fuzz\n").encode()


def binary_stl(vertices, faces):
    out = b"\0" * 80 + struct.pack("<I", len(faces))
    for f in faces:
        out += struct.pack("<12fH", 0, 0, 0, *(c for i in f for c in vertices[i]), 0)
    return out


def main(raybench, out):
    out = Path(out)
    shutil.rmtree(out, ignore_errors=True)
    dirs = {t: out / t for t in ("obj", "off", "ply", "stl", "rays", "sweep")}
    for d in dirs.values():
        d.mkdir(parents=True)

    def run(*args):
        done = subprocess.run([raybench, *args], capture_output=True, text=True)
        if done.returncode:
            sys.exit(f"seeds: error: raybench {' '.join(args)}: {done.stderr.strip()}")

    for name, args in MESHES.items():
        for ext in ("obj", "off", "ply"):
            run("gen", *args, "--out", str(dirs[ext] / f"{name}.{ext}"))
        vertices, faces = read_obj(dirs["obj"] / f"{name}.obj")
        (dirs["ply"] / f"{name}-ascii.ply").write_bytes(ascii_ply(vertices, faces))
        (dirs["off"] / f"{name}-binary.off").write_bytes(binary_off(vertices, faces))
        (dirs["stl"] / f"{name}-ascii.stl").write_bytes(ascii_stl(vertices, faces))
        (dirs["stl"] / f"{name}-binary.stl").write_bytes(binary_stl(vertices, faces))
    for kind, args in RAY_KINDS.items():
        rays = dirs["rays"] / f"{kind}.csv"
        run("rays", kind, "--mesh", str(dirs["obj"] / "sphere.obj"), "--count", "6", *args, "--out", str(rays))
        # The header without the optional tmin,tmax columns.
        rows = [",".join(line.split(",")[:6]) for line in rays.read_text().splitlines()]
        (dirs["rays"] / f"{kind}-6.csv").write_text("\n".join(rows) + "\n")
    for sweep in sorted((ROOT / "scripts" / "sweeps").glob("*.toml")):
        shutil.copy(sweep, dirs["sweep"] / sweep.name)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(*sys.argv[1:])
