"""gen -> rays -> trace through the real CLI, checked against the numpy
double-precision brute force of reference.py, for every kernel, on generated
meshes and on real meshes from libcgal-demo. Both sides read the same files."""

import numpy as np
import pytest

from formats import read_hits, read_mesh, read_rays
from reference import Reference

KERNELS = ["mt", "wt", "mt64", "wt64"]
DOUBLE_KERNELS = {"mt64", "wt64"}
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
# Rays made here, from inside the closed sphere (it is star-shaped about its
# centre) aimed at points on its edges and vertices: the cases where float
# kernels and double disagree, and where a watertight kernel must not leak.
EDGE_AIMED = "sphere-edge-aimed"

# A ray may rightly get a different answer from a float kernel than from the
# double reference only where it passes this close to an edge (relative to the
# scene's diagonal). Measured: up to 1e-8 for the float kernels and 1e-16 for
# mt64 on the edge-aimed rays; these leave a margin of 100 and more.
EDGE_TOLERANCE = {"mt": 1e-6, "wt": 1e-6, "mt64": 1e-12, "wt64": 1e-12}
T_TIE = 1e-4  # relative t within which two triangles a ray hits tie
# Errors allowed to a float kernel at normal incidence. Möller-Trumbore's
# t = (c . Ng) / (d . Ng) with c = p0 - o carries a rounding error proportional
# to |c| (not to t: a ray may start near the surface it hits), and t, u and v
# all divide by d . Ng, so the errors grow as 1 / cos(angle to the normal).
T_FLOAT = 1e-5  # relative to max(t, |c| / |d|)
UV_TOLERANCE = 1e-4


class Scene:
    def __init__(self, mesh_path, rays_path, kind):
        self.mesh_path, self.rays_path, self.kind = mesh_path, rays_path, kind
        self.mesh = read_mesh(mesh_path)
        self.rays = read_rays(rays_path)
        self.ref = Reference(self.mesh, self.rays)


def write_edge_aimed_rays(mesh, path, count, seed=5):
    rng = np.random.default_rng(seed)
    corners = mesh.corners[rng.integers(len(mesh.triangles), size=count)]
    edge = rng.integers(3, size=count)
    a, b = corners[np.arange(count), edge], corners[np.arange(count), (edge + 1) % 3]
    # A third of the targets are vertices (w = 0), the rest interior edge points.
    w = np.where(rng.random(count) < 1 / 3, 0.0, rng.random(count))
    target = a + w[:, None] * (b - a)
    origin = mesh.center + rng.uniform(-0.05, 0.05, size=(count, 3)) * mesh.diagonal
    rows = np.hstack([origin, target - origin]).astype(np.float32)
    path.write_text("ox,oy,oz,dx,dy,dz\n" + "".join(",".join("%.9g" % x for x in row) + "\n" for row in rows))


@pytest.fixture(scope="module", params=[g[0] for g in GENERATED] + REAL + [EDGE_AIMED])
def scene(request, cli, cgal_mesh_dir, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param)
    generated = {g[0]: g for g in GENERATED}
    if request.param in generated:
        _, generator, settings, kind, suffix = generated[request.param]
        mesh_path = folder / f"mesh{suffix}"
        sets = [arg for s in settings for arg in ("--set", s)]
        cli("gen", generator, "--tris", TRIS, "--seed", 7, *sets, "--out", mesh_path)
    elif request.param == EDGE_AIMED:
        mesh_path, kind = folder / "mesh.obj", "edge-aimed"
        cli("gen", "sphere", "--tris", TRIS, "--seed", 7, "--out", mesh_path)
    else:
        mesh_path, kind = cgal_mesh_dir / f"{request.param}.off", "random"
    rays_path = folder / "rays.csv"
    if kind == "edge-aimed":
        write_edge_aimed_rays(read_mesh(mesh_path), rays_path, RAY_COUNT)
    else:
        cli("rays", kind, "--mesh", mesh_path, "--count", RAY_COUNT, "--seed", 3, "--out", rays_path)
    s = Scene(mesh_path, rays_path, kind)
    assert len(s.rays) == RAY_COUNT
    # A scene where (nearly) every ray hits or misses would test little.
    assert s.ref.hit.sum() >= RAY_COUNT // 20, f"{request.param}: only {s.ref.hit.sum()} reference hits"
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


def conditioning(scene, prim):
    """Per ray, 1 / |cos| of the angle between the ray and the normal of `prim`."""
    ref, d = scene.ref, scene.rays.dir
    p = np.maximum(prim, 0)
    cos = np.abs(np.einsum("rk,rk->r", d, ref.ng[p])) / (np.linalg.norm(d, axis=1) * np.linalg.norm(ref.ng[p], axis=1))
    return 1 / cos


def t_errors(kernel, scene, got):
    """|t - t_ref| over the error allowed to the kernel, per ray (> 1 fails)."""
    ref, rays = scene.ref, scene.rays
    # Nine significant digits read back to exactly the float that was printed.
    t = got.t.astype(np.float32).astype(np.float64)
    error = np.abs(t - ref.t)
    if kernel in DOUBLE_KERNELS:
        # A double kernel returns float(t): float rounding (half an ulp) and
        # 1e-9 beyond it.
        return error / (np.spacing(np.abs(ref.t).astype(np.float32)) / 2 + 1e-9 * np.abs(ref.t))
    p = np.maximum(ref.prim, 0)
    origin_to_triangle = np.linalg.norm(ref.p0[p] - rays.org, axis=1) / np.linalg.norm(rays.dir, axis=1)
    return error / (T_FLOAT * np.maximum(np.abs(ref.t), origin_to_triangle) * conditioning(scene, ref.prim))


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
        # Another triangle is right if the ray grazes an edge (a float kernel
        # may see either side of it), or if the reference hits that triangle
        # too at a tying t (coplanar overlapping triangles).
        valid, t, _, _ = ref.candidates([i])
        tie = valid[0, got.prim[i]] and abs(t[0, got.prim[i]] - ref.t[i]) <= T_TIE * abs(ref.t[i])
        if not tie and not grazes_edge(i, (ref.prim[i], got.prim[i])):
            problems.append(f"ray {i}: reference prim {ref.prim[i]} t {ref.t[i]}, got prim {got.prim[i]} t {got.t[i]}")

    same = both & (got.prim == ref.prim)
    with np.errstate(invalid="ignore"):
        t_bad = same & (t_errors(kernel, scene, got) > 1)
    uv_allowed = UV_TOLERANCE * conditioning(scene, ref.prim)
    uv_bad = same & ((np.abs(got.u - ref.u) > uv_allowed) | (np.abs(got.v - ref.v) > uv_allowed))
    for i in np.nonzero(t_bad | uv_bad)[0]:
        problems.append(f"ray {i} prim {ref.prim[i]}: t {got.t[i]!r} vs {ref.t[i]!r}, "
                        f"u {got.u[i]} vs {ref.u[i]}, v {got.v[i]} vs {ref.v[i]}")

    if kernel in ("wt", "wt64") and scene.kind == "edge-aimed":
        # Watertight: a ray between two triangles of a closed mesh hits one.
        for i in np.nonzero(ref.hit & ~got.hit)[0]:
            problems.append(f"ray {i} leaks through the closed mesh near prim {ref.prim[i]}")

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

