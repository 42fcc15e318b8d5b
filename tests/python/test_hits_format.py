"""The HITS file contract of DESIGN.md and the ray conventions behind it,
on a scene whose answers are known in closed form."""

import numpy as np

from formats import HITS_HEADER, read_hits, read_mesh

# One triangle in the z = 0 plane: (0,0,0), (1,0,0), (0,1,0); weights u, v
# belong to the second and third vertices, so a hit at (x, y) has u = x, v = y.
TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"


def write_rays(path, rows):
    path.write_text("ox,oy,oz,dx,dy,dz,tmin,tmax\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))


def test_closed_form_hits_and_conventions(cli, tmp_path):
    mesh, rays, out = tmp_path / "tri.obj", tmp_path / "rays.csv", tmp_path / "hits.csv"
    mesh.write_text(TRIANGLE_OBJ)
    # Directions are not normalised: t is in units of the direction.
    write_rays(rays, [
        (0.25, 0.5, 1, 0, 0, -2, 0, "inf"),  # hits at t = 0.5, (u, v) = (0.25, 0.5)
        (0.25, 0.5, -3, 0, 0, 1, 0, "inf"),  # from behind (two-sided): t = 3
        (0.25, 0.5, 1, 0, 0, -2, 0, 0.5),  # tmax == t: included
        (0.25, 0.5, 1, 0, 0, -2, 0.5, 1),  # tmin == t: included
        (0.25, 0.5, 1, 0, 0, -2, 0, 0.49),  # ends before the triangle
        (0.25, 0.5, 1, 0, 0, -2, 0.6, 0.4),  # tmin > tmax: hits nothing
        (0.75, 0.75, 1, 0, 0, -1, 0, "inf"),  # outside the triangle (u + v > 1)
    ])
    for kernel in ("mt", "wt", "mt64", "wt64"):
        cli("trace", "--mesh", mesh, "--rays", rays, "--accel", f"brute:kernel={kernel}", "--out", out)
        hits = read_hits(out)
        assert hits.hit.tolist() == [True, True, True, True, False, False, False], kernel
        np.testing.assert_allclose(hits.t[:4], [0.5, 3, 0.5, 0.5], rtol=1e-6)
        np.testing.assert_allclose(hits.u[:4], 0.25, atol=1e-6)
        np.testing.assert_allclose(hits.v[:4], 0.5, atol=1e-6)
        assert (hits.prim[:4] == 0).all()


def test_a_zero_weight_is_written_0_not_minus_0(cli, tmp_path):
    # On the edges x = 0 (u = 0) and y = 0 (v = 0) and at the corner, from
    # both sides: the kernels' arithmetic can round such a weight to -0.
    mesh, rays, out = tmp_path / "tri.obj", tmp_path / "rays.csv", tmp_path / "hits.csv"
    mesh.write_text(TRIANGLE_OBJ)
    write_rays(rays, [(x, y, z, 0, 0, -z, 0, "inf") for x, y in [(0, 0.5), (0.5, 0), (0, 0), (0, 1), (1, 0)]
                      for z in (1, -1)])
    for kernel in ("mt", "wt", "mt64", "wt64"):
        cli("trace", "--mesh", mesh, "--rays", rays, "--accel", f"brute:kernel={kernel}", "--out", out)
        hits = read_hits(out)
        assert hits.hit.all(), kernel
        assert not [f for row in hits.rows for f in row if f.startswith("-0")], (kernel, out.read_text())


def test_ties_go_to_the_lower_primitive_index(cli, tmp_path):
    # Triangles 0 and 1 share the edge x + y = 1 of the unit square (z = 0);
    # triangles 2 and 3 are one triangle at z = 0.5 listed twice. Every kernel
    # computes exactly equal t for each pair, so only the tie rule decides.
    mesh, rays, out = tmp_path / "ties.obj", tmp_path / "rays.csv", tmp_path / "hits.csv"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 0.5\nv 4 0 0.5\nv 0 4 0.5\n"
                    "f 2 4 3\nf 1 2 3\nf 5 6 7\nf 5 6 7\n")
    write_rays(rays, [
        (0.5, 0.5, -1, 0, 0, 1, 0, "inf"),  # from below: the shared edge, t = 1
        (0.5, 0.5, -1, 0, 0, 1, 1.2, "inf"),  # past the edge: the duplicates, t = 1.5
        (3, 0.5, 1, 0, 0, -1, 0, "inf"),  # from above, outside the square: duplicates, t = 0.5
    ])
    for kernel in ("mt", "wt", "mt64", "wt64"):
        cli("trace", "--mesh", mesh, "--rays", rays, "--accel", f"brute:kernel={kernel}", "--out", out)
        hits = read_hits(out)
        assert hits.prim.tolist() == [0, 2, 2], kernel
        np.testing.assert_allclose(hits.t, [1, 1.5, 0.5], rtol=1e-6)


def test_hits_file_layout(cli, tmp_path):
    mesh, rays, out = tmp_path / "sphere.obj", tmp_path / "rays.csv", tmp_path / "hits.csv"
    cli("gen", "sphere", "--tris", 2000, "--out", mesh)
    cli("rays", "random", "--mesh", mesh, "--count", 500, "--out", rays)
    n_rays = len(rays.read_text().splitlines()) - 1
    cli("trace", "--mesh", mesh, "--rays", rays, "--accel", "brute", "--out", out)

    n_tris = len(read_mesh(mesh).triangles)
    lines = out.read_text().splitlines()
    assert lines[0] == ",".join(HITS_HEADER)
    hits = read_hits(out)
    assert len(hits) == n_rays == 500
    assert [r[0] for r in hits.rows] == [str(i) for i in range(n_rays)], "one row per ray, in input order"
    assert all(len(r) == 6 for r in hits.rows)
    assert 0 < hits.hit.sum() < n_rays, "a test scene with both hits and misses"
    for row in hits.rows:
        ray, hit, t, prim, u, v = row
        assert hit in ("0", "1"), row
        if hit == "0":
            assert (t, prim, u, v) == ("", "-1", "", ""), row
        else:
            assert 0 <= int(prim) < n_tris, row
            # 9 significant digits: the text is exactly %.9g of the float it
            # reads back to (fewer digits would not survive this round trip).
            assert t == "%.9g" % np.float32(float(t)), row
