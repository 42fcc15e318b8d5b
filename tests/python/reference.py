"""Brute-force ray/triangle intersection in float64 with numpy: the reference
the CLI's answers are checked against, written independently of the C++.

Möller & Trumbore 1997 over every triangle for every ray, on the float32
coordinates promoted to double. Conventions of DESIGN.md: two-sided, a hit
counts for tmin <= t <= tmax, zero-area triangles are never hit, a ray with
tmin > tmax or a non-finite component hits nothing, and the closest hit
breaks a tie in t by the lower primitive index."""

import numpy as np

RAYS_PER_CHUNK = 64  # bounds the (rays, triangles, 3) temporaries


class Reference:
    def __init__(self, mesh, rays):
        self.mesh, self.rays = mesh, rays
        corners = mesh.corners
        self.p0 = corners[:, 0]
        self.e1 = corners[:, 1] - self.p0
        self.e2 = corners[:, 2] - self.p0
        self.ng = np.cross(self.e1, self.e2)
        self.hit, self.t, self.prim, self.u, self.v = self._closest_all()
        self.any = self._any_all()

    def candidates(self, ray_ids):
        """For the given rays, (valid, t, u, v), each (len(ray_ids), T):
        whether each triangle is hit inside [tmin, tmax], and where."""
        r = self.rays
        o, d = r.org[ray_ids], r.dir[ray_ids]
        tmin, tmax = r.tmin[ray_ids, None], r.tmax[ray_ids, None]
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            den = d @ self.ng.T
            c = self.p0[None, :, :] - o[:, None, :]
            rr = np.cross(c, d[:, None, :])
            u = np.einsum("rtk,tk->rt", rr, self.e2) / den
            v = -np.einsum("rtk,tk->rt", rr, self.e1) / den
            t = np.einsum("rtk,tk->rt", c, self.ng) / den
            traceable = (
                np.isfinite(o).all(axis=1)
                & np.isfinite(d).all(axis=1)
                & (d != 0).any(axis=1)
                & ~np.isnan(r.tmin[ray_ids])
                & ~np.isnan(r.tmax[ray_ids])
                & (r.tmin[ray_ids] <= r.tmax[ray_ids])
            )
            # den == 0 covers zero-area triangles (ng == 0) and parallel rays.
            valid = (den != 0) & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= tmin) & (t <= tmax)
        return valid & traceable[:, None], t, u, v

    def _chunks(self):
        n = len(self.rays)
        for start in range(0, n, RAYS_PER_CHUNK):
            yield np.arange(start, min(start + RAYS_PER_CHUNK, n))

    def _closest_all(self):
        n = len(self.rays)
        hit = np.zeros(n, bool)
        t_out, u_out, v_out = (np.full(n, np.nan) for _ in range(3))
        prim = np.full(n, -1, np.int64)
        for ids in self._chunks():
            valid, t, u, v = self.candidates(ids)
            tt = np.where(valid, t, np.inf)
            best = tt.min(axis=1)
            found = valid.any(axis=1)
            # argmax returns the first maximum: the lowest index at the best t.
            p = np.argmax(valid & (tt == best[:, None]), axis=1)
            rows = np.arange(len(ids))
            hit[ids] = found
            prim[ids] = np.where(found, p, -1)
            t_out[ids] = np.where(found, best, np.nan)
            u_out[ids] = np.where(found, u[rows, p], np.nan)
            v_out[ids] = np.where(found, v[rows, p], np.nan)
        return hit, t_out, prim, u_out, v_out

    def _any_all(self):
        out = np.zeros(len(self.rays), bool)
        for ids in self._chunks():
            out[ids] = self.candidates(ids)[0].any(axis=1)
        return out

    def edge_distance(self, ray, prims=None):
        """Distance from the traced part of ray `ray` (t in [tmin, tmax],
        clipped to the scene) to the nearest edge of the given triangles (all
        when None). Small means the ray grazes an edge, where a float kernel
        may rightly disagree with a double one."""
        r = self.rays
        length = np.linalg.norm(r.dir[ray])
        o, d = r.org[ray], r.dir[ray] / length
        # s measures distance along the ray; past `far` the scene is behind it.
        far = np.linalg.norm(o - self.mesh.center) + self.mesh.diagonal
        s0 = max(r.tmin[ray] * length, 0.0) if np.isfinite(r.tmin[ray]) else 0.0
        s1 = min(r.tmax[ray] * length, far)
        corners = self.mesh.corners if prims is None else self.mesh.corners[np.atleast_1d(prims)]
        a = corners.reshape(-1, 3)
        b = np.roll(corners, -1, axis=1).reshape(-1, 3)
        return float(_segment_distance(o, d, s0, max(s1, s0), a, b - a).min())


def _point_to_edges(p, a, ab):
    ee = np.einsum("ek,ek->e", ab, ab)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(ee > 0, np.clip(np.einsum("ek,ek->e", p - a, ab) / ee, 0, 1), 0)
    return np.linalg.norm(p - (a + w[:, None] * ab), axis=1)


def _segment_distance(o, d, s0, s1, a, ab):
    """Distance from the segment {o + s d : s in [s0, s1]} (|d| = 1) to each
    edge {a + w ab : w in [0, 1]}. The squared distance is a convex quadratic
    on the (s, w) rectangle: its minimum is the stationary point if that lies
    inside, else on the rectangle's border, i.e. an end point of one segment
    against the other segment."""
    ends = [_point_to_edges(o + s0 * d, a, ab), _point_to_edges(o + s1 * d, a, ab)]
    for q in (a, a + ab):
        s = np.clip((q - o) @ d, s0, s1)
        ends.append(np.linalg.norm(q - (o + s[:, None] * d), axis=1))
    best = np.minimum.reduce(ends)
    f = o - a
    de = ab @ d
    ee = np.einsum("ek,ek->e", ab, ab)
    fd, fab = f @ d, np.einsum("ek,ek->e", f, ab)
    den = ee - de * de
    with np.errstate(divide="ignore", invalid="ignore"):
        w = (fab - fd * de) / den
        s = w * de - fd
        inside = (den > 1e-12 * ee) & (w >= 0) & (w <= 1) & (s >= s0) & (s <= s1)
        interior = np.linalg.norm(f + s[:, None] * d - w[:, None] * ab, axis=1)
    return np.where(inside, np.minimum(best, interior), best)
