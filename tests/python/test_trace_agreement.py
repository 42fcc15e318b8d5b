"""gen -> rays -> trace through the real CLI, checked against the numpy
double-precision brute force of reference.py, for every kernel, on generated
meshes and on real meshes from libcgal-demo. Both sides read the same files."""

import numpy as np
import pytest

from formats import read_hits, read_mesh, read_rays
from reference import Reference

KERNELS = ["mt", "wt", "mt64"]
RAY_COUNT = 1000
TRIS = 3000

# (id, generator, --set, ray kind, mesh file suffix): both writers Python reads.
GENERATED = [
    ("sphere-random", "sphere", ["bumps=0.05"], "random", ".obj"),
    ("sphere-inside", "sphere", ["bumps=0.05"], "inside", ".off"),
    ("soup-random", "soup", [], "random", ".off"),
    ("terrain-camera", "terrain", [], "camera", ".obj"),
]
REAL = ["pig", "elephant", "mpi"]

# A ray may rightly get a different answer from a float kernel than from the
# double reference only where it passes this close to an edge (relative to the
# scene's diagonal): float rounding moves an edge by about 1e-7 of the scene.
EDGE_TOLERANCE = {"mt": 1e-5, "wt": 1e-5, "mt64": 1e-7}
T_TIE = 1e-4  # different triangles at this relative t are a tie (shared edge)
T_FLOAT = 1e-5  # relative t error allowed to a float kernel
UV_TOLERANCE = 1e-4


class Scene:
    def __init__(self, mesh_path, rays_path, kind):
        self.mesh_path, self.rays_path, self.kind = mesh_path, rays_path, kind
        self.mesh = read_mesh(mesh_path)
        self.rays = read_rays(rays_path)
        self.ref = Reference(self.mesh, self.rays)


@pytest.fixture(scope="module", params=[g[0] for g in GENERATED] + REAL)
def scene(request, cli, cgal_mesh_dir, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param)
    generated = {g[0]: g for g in GENERATED}
    if request.param in generated:
        _, generator, settings, kind, suffix = generated[request.param]
        mesh_path = folder / f"mesh{suffix}"
        sets = [arg for s in settings for arg in ("--set", s)]
        cli("gen", generator, "--tris", TRIS, "--seed", 7, *sets, "--out", mesh_path)
    else:
        mesh_path, kind = cgal_mesh_dir / f"{request.param}.off", "random"
    rays_path = folder / "rays.csv"
    cli("rays", kind, "--mesh", mesh_path, "--count", RAY_COUNT, "--seed", 3, "--out", rays_path)
    s = Scene(mesh_path, rays_path, kind)
    assert len(s.rays) == RAY_COUNT
    # A scene where (nearly) every ray hits or misses would test little.
    assert s.ref.hit.sum() >= RAY_COUNT // 10, f"{request.param}: only {s.ref.hit.sum()} reference hits"
    if kind == "inside":  # the generated sphere is closed: nothing escapes it
        assert s.ref.hit.all(), f"{np.count_nonzero(~s.ref.hit)} inside rays escape the closed mesh"
    return s


def trace(cli, scene, kernel, query, tmp_path):
    out = tmp_path / f"hits-{kernel}-{query}.csv"
    cli("trace", "--mesh", scene.mesh_path, "--rays", scene.rays_path, "--accel", f"brute:kernel={kernel}",
        "--query", query, "--out", out)
    hits = read_hits(out)
    assert len(hits) == len(scene.rays)
    return hits


def report(problems):
    return f"{len(problems)} rays disagree, first ones:\n" + "\n".join(problems[:10])


def t_error_allowed(kernel, t_ref):
    if kernel == "mt64":
        # A double kernel returns float(t): allow float rounding (half an ulp)
        # and 1e-9 beyond it.
        return np.spacing(np.abs(t_ref).astype(np.float32)).astype(np.float64) / 2 + 1e-9 * np.abs(t_ref)
    return T_FLOAT * np.abs(t_ref)


@pytest.mark.parametrize("kernel", KERNELS)
def test_closest_hit_matches_double_reference(cli, scene, kernel, tmp_path):
    ref, got = scene.ref, trace(cli, scene, kernel, "closest", tmp_path)
    edge_tolerance = EDGE_TOLERANCE[kernel] * scene.mesh.diagonal
    problems = []

    def grazes_edge(i, prims):
        return ref.edge_distance(i, [p for p in prims if p >= 0]) <= edge_tolerance

    for i in np.nonzero(got.hit != ref.hit)[0]:
        if not grazes_edge(i, (ref.prim[i], got.prim[i])):
            problems.append(f"ray {i}: reference hit={ref.hit[i]} prim {ref.prim[i]} t {ref.t[i]}, "
                            f"got hit={got.hit[i]} prim {got.prim[i]} t {got.t[i]}")

    both = got.hit & ref.hit
    for i in np.nonzero(both & (got.prim != ref.prim))[0]:
        tie = abs(got.t[i] - ref.t[i]) <= T_TIE * abs(ref.t[i])
        if not tie and not grazes_edge(i, (ref.prim[i], got.prim[i])):
            problems.append(f"ray {i}: reference prim {ref.prim[i]} t {ref.t[i]}, got prim {got.prim[i]} t {got.t[i]}")

    same = both & (got.prim == ref.prim)
    t_bad = same & (np.abs(got.t - ref.t) > t_error_allowed(kernel, ref.t))
    uv_bad = same & ((np.abs(got.u - ref.u) > UV_TOLERANCE) | (np.abs(got.v - ref.v) > UV_TOLERANCE))
    for i in np.nonzero(t_bad | uv_bad)[0]:
        problems.append(f"ray {i} prim {ref.prim[i]}: t {got.t[i]!r} vs {ref.t[i]!r}, "
                        f"u {got.u[i]} vs {ref.u[i]}, v {got.v[i]} vs {ref.v[i]}")

    assert not problems, report(problems)
    # Misses carry no numbers.
    assert np.all(got.prim[~got.hit] == -1) and np.all(np.isnan(got.t[~got.hit]))


@pytest.mark.parametrize("kernel", KERNELS)
def test_any_hit_matches_double_reference(cli, scene, kernel, tmp_path):
    ref, got = scene.ref, trace(cli, scene, kernel, "any", tmp_path)
    edge_tolerance = EDGE_TOLERANCE[kernel] * scene.mesh.diagonal
    problems = []
    for i in np.nonzero(got.hit != ref.any)[0]:
        # Missed: it must graze an edge of every triangle the reference hits;
        # a false hit: it must graze some edge.
        if ref.any[i]:
            prims = np.nonzero(ref.candidates([i])[0][0])[0]
            distance = max(ref.edge_distance(i, [p]) for p in prims)
        else:
            distance = ref.edge_distance(i)
        if distance > edge_tolerance:
            problems.append(f"ray {i}: reference any={ref.any[i]}, got {got.hit[i]}")
    assert not problems, report(problems)

