"""Packer for the blood scene: N biconcave cells (a mesh tool molecule file, any resolution) at
random positions and orientations, without overlap, in a periodic orthogonal box (the start of a
Lees-Edwards run), up to phi = 0.45, plus nanoparticles outside every cell; written as a LAMMPS
data file for atom_style bloodlb/membrane.

Method (shrink and grow of rigid bodies): every cell is the Evans-Fung solid of revolution of the
mesh's radius. Cells start at a fraction of their size at random places and orientations and
grow in steps; after each step overlaps are relaxed by moving and turning the cells along the
penalty forces of their vertices inside (or closer than the clearance to) another cell. The
distance of a point to a cell is exact for the smooth shape: for a solid of revolution it is the
distance, in the meridian half-plane (r, |z|), to the generating curve, tabulated once on a fine
(r, |z|) grid and interpolated bilinearly. Growth starts with a subset of the vertices and ends
with all of them; the clearance kept from the smooth surface is the requested one plus the largest
deviation of the mesh's triangles from it, so the mesh itself keeps the requested clearance.

The cell's size is set so that phi = N V_mesh / V_box holds exactly (the mesh scaled by
(phi V_box / (N V_mesh))^(1/3), reported as `scale`); doc/blood_scene.rst describes the tool,
tools/blood_pack.py is its command line."""
import math
import time

import numpy as np

# Evans & Fung (1972), as the mesh tool (src/USER-BLOODLB/core/rbc_mesh.*)
R0, C0, C2, C4 = 3.91, 0.207161, 2.002558, -1.122762


class PackError(RuntimeError):
    """The packing could not be done as asked (message names the input)."""


def read_molecule(path):
    """A LAMMPS molecule file's Coords (N,3) and its Bonds, Angles, Dihedrals (type and
    zero-based atom indices per row, int arrays)."""
    lines = open(path).read().splitlines()
    out = {}
    for name, ncol in (("Coords", 4), ("Bonds", 4), ("Angles", 5), ("Dihedrals", 6)):
        if name not in [l.strip() for l in lines]:
            out[name] = np.zeros((0, ncol - 1))
            continue
        i = [l.strip() for l in lines].index(name) + 1
        while not lines[i].strip():
            i += 1
        rows = []
        while i < len(lines) and lines[i].strip():
            rows.append([float(v) for v in lines[i].split()[:ncol]])
            i += 1
        out[name] = np.array(rows)[:, 1:]
    X = out["Coords"]
    topo = {k.lower(): out[k].astype(int) - np.r_[0, np.ones(out[k].shape[1] - 1, int)]
            for k in ("Bonds", "Angles", "Dihedrals")}
    return X, topo


def mesh_volume(X, tri):
    p = X[tri]
    return np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0


def _profile(n=1200):
    """The generating curve (r, z >= 0) of the unit-scale cell, eta from 0 (axis) to pi/2 (rim)."""
    eta = np.linspace(0.0, np.pi / 2, n)
    s = np.sin(eta)
    return np.stack([R0 * s, 0.5 * R0 * np.cos(eta) * (C0 + C2 * s ** 2 + C4 * s ** 4)], axis=1)


def _half_thickness(r):
    s = np.clip(r / R0, 0.0, 1.0)
    return 0.5 * R0 * np.sqrt(1.0 - s ** 2) * (C0 + C2 * s ** 2 + C4 * s ** 4)


class Shape:
    """Signed distance (negative inside) to the unit-scale smooth cell, axis z, from a table in
    the meridian half-plane; `reach` is how far outside the table extends."""

    def __init__(self, reach=1.5, h=0.02):
        prof = _profile(600)
        self.h, self.reach = h, reach
        self.rmax = R0 + reach
        self.zmax = prof[:, 1].max() + reach
        r = np.arange(0.0, self.rmax + 2 * h, h)
        z = np.arange(0.0, self.zmax + 2 * h, h)
        rr, zz = np.meshgrid(r, z, indexing="ij")
        P = np.stack([rr.ravel(), zz.ravel()], axis=1)
        A, AB = prof[:-1], prof[1:] - prof[:-1]
        L2 = (AB ** 2).sum(1)
        d = np.empty(len(P))
        for k in range(0, len(P), 2000):       # exact distance to the polyline, in chunks
            Q = P[k:k + 2000, None, :] - A
            t = np.clip((Q[..., 0] * AB[:, 0] + Q[..., 1] * AB[:, 1]) / L2, 0.0, 1.0)
            d[k:k + 2000] = np.sqrt(((Q[..., 0] - t * AB[:, 0]) ** 2 +
                                     (Q[..., 1] - t * AB[:, 1]) ** 2).min(axis=1))
        inside = (rr < R0) & (zz < _half_thickness(rr))
        self.table = np.where(inside, -1.0, 1.0) * d.reshape(rr.shape)
        self.nr, self.nz = len(r), len(z)

    def distance(self, q):
        """Signed distances of local points q (M,3) to the unit cell and their gradients (M,3);
        points beyond the table get +reach and a zero gradient."""
        r = np.hypot(q[:, 0], q[:, 1])
        az = np.abs(q[:, 2])
        far = (r >= self.rmax) | (az >= self.zmax)
        fr, fz = np.minimum(r, self.rmax) / self.h, np.minimum(az, self.zmax) / self.h
        i = np.minimum(fr.astype(int), self.nr - 2)
        j = np.minimum(fz.astype(int), self.nz - 2)
        u, v = fr - i, fz - j
        T = self.table
        t00, t10, t01, t11 = T[i, j], T[i + 1, j], T[i, j + 1], T[i + 1, j + 1]
        d = (1 - u) * (1 - v) * t00 + u * (1 - v) * t10 + (1 - u) * v * t01 + u * v * t11
        dr = ((1 - v) * (t10 - t00) + v * (t11 - t01)) / self.h
        dz = ((1 - u) * (t01 - t00) + u * (t11 - t10)) / self.h
        rs = np.where(r > 1e-12, r, 1.0)
        g = np.stack([dr * q[:, 0] / rs, dr * q[:, 1] / rs, dz * np.sign(q[:, 2])], axis=1)
        d = np.where(far, self.reach, d)
        g[far] = 0.0
        return d, g


_SHAPE = None


def shape():
    global _SHAPE
    if _SHAPE is None:
        _SHAPE = Shape()
    return _SHAPE


def random_rotations(rng, n):
    """n rotation matrices uniform on SO(3) (normalised Gaussian quaternions)."""
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    return np.stack([np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
                     np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
                     np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], 1)


def _rodrigues(w):
    """Rotation matrices exp([w]x) for rotation vectors w (N,3)."""
    th = np.linalg.norm(w, axis=1)
    k = w / np.where(th > 0, th, 1.0)[:, None]
    K = np.zeros((len(w), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    s, c = np.sin(th)[:, None, None], np.cos(th)[:, None, None]
    return np.eye(3) + s * K + (1 - c) * K @ K


def _farthest_points(X, m):
    idx = [0]
    d = np.linalg.norm(X - X[0], axis=1)
    for _ in range(min(m, len(X)) - 1):
        idx.append(int(d.argmax()))
        d = np.minimum(d, np.linalg.norm(X - X[idx[-1]], axis=1))
    return np.array(idx)


def _min_image(d, L):
    return d - L * np.round(d / L)


def overlaps(c, R, sigma, pts, L, clear):
    """Every vertex (body-frame pts, scaled by sigma) of every cell closer than `clear` to the
    smooth surface of another cell (or inside it): cell of the point, other cell, the point's
    offset from its cell's centre, the overlap clear - d (> 0) and the outward normal of the other
    cell there (world frame)."""
    sh = shape()
    n = len(c)
    reach = sigma * (R0 + sh.reach) + clear
    d = _min_image(c[:, None, :] - c[None, :, :], L)
    I, J = np.nonzero((np.einsum("ijk,ijk->ij", d, d) < (2 * sigma * R0 + clear) ** 2) & ~np.eye(n, dtype=bool))
    if len(I) == 0:
        return (np.zeros(0, int),) * 2 + (np.zeros((0, 3)), np.zeros(0), np.zeros((0, 3)))
    W = sigma * np.einsum("vk,nlk->nvl", pts, R)                     # (n, V, 3): R_i v
    P = d[I, J][:, None, :] + W[I]                                  # relative to the other's centre
    near = np.einsum("pvk,pvk->pv", P, P) < reach ** 2
    pi, vi = np.nonzero(near)
    Q = np.einsum("mk,mkl->ml", P[pi, vi], R[J[pi]]) / sigma        # R_j^T p
    sd, g = sh.distance(Q)
    sd = sd * sigma
    hit = sd < clear
    pi, vi = pi[hit], vi[hit]
    nrm = np.einsum("mlk,mk->ml", R[J[pi]], g[hit])
    nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
    return I[pi], J[pi], W[I[pi], vi], clear - sd[hit], nrm


def _relax_step(c, R, sigma, pts, L, clear, maxmove):
    ci, cj, off, o, nrm = overlaps(c, R, sigma, pts, L, clear)
    if len(o) == 0:
        return 0.0
    n = len(c)
    f = o[:, None] * nrm
    F = np.zeros((n, 3))
    Tq = np.zeros((n, 3))
    arm_i = off
    arm_j = off + _min_image(c[ci] - c[cj], L)
    tq_i, tq_j = np.cross(arm_i, f), np.cross(arm_j, -f)
    for k in range(3):
        F[:, k] = np.bincount(ci, f[:, k], n) - np.bincount(cj, f[:, k], n)
        Tq[:, k] = np.bincount(ci, tq_i[:, k], n) + np.bincount(cj, tq_j[:, k], n)
    # per cell Gauss-Newton step of the penalty sum (o - n.dx)^2 / 2 over its overlapping
    # vertices, translation and rotation separately, half of it since both cells move
    def solve(rows_i, rows_j, vec, rhs):
        K = np.zeros((n, 3, 3))
        outer = np.einsum("mk,ml->mkl", vec[0], vec[0]), np.einsum("mk,ml->mkl", vec[1], vec[1])
        for a in range(3):
            for b in range(3):
                K[:, a, b] = np.bincount(rows_i, outer[0][:, a, b], n) + np.bincount(rows_j, outer[1][:, a, b], n)
        K += (1e-3 * np.trace(K, axis1=1, axis2=2) + 1e-12)[:, None, None] * np.eye(3)
        return 0.5 * np.linalg.solve(K, rhs[..., None])[..., 0]
    dc = solve(ci, cj, (nrm, nrm), F)
    w = solve(ci, cj, (np.cross(arm_i, nrm), np.cross(arm_j, nrm)), Tq)
    s = np.linalg.norm(dc, axis=1)
    dc *= np.minimum(1.0, maxmove / np.maximum(s, 1e-300))[:, None]
    th = np.linalg.norm(w, axis=1)
    w *= np.minimum(1.0, maxmove / (sigma * R0) / np.maximum(th, 1e-300))[:, None]
    c += dc
    c %= L
    R[:] = _rodrigues(w) @ R
    return o.max()


def pack(X, tri, n_cells, box, phi=None, seed=1, clearance=0.1, start=0.55, coarse=160,
         max_iter=200000, log=None):
    """Place n_cells copies of the mesh X (vertices, centred, axis z) in the periodic box `box`
    (three lengths, lower corner at 0). With phi, the mesh is first scaled so that
    n_cells V_mesh / V_box = phi exactly. Returns dict(centres, rotations, scale, X (scaled
    body-frame mesh), phi, clearance (requested), margin (kept from the smooth shape), seconds,
    iterations)."""
    t0 = time.time()
    L = np.asarray(box, float)
    if L.shape != (3,) or (L <= 0).any():
        raise PackError("box must be three positive lengths")
    if int(n_cells) != n_cells or n_cells < 1:
        raise PackError(f"n_cells must be a positive integer (got {n_cells!r})")
    X = np.asarray(X, float) - np.asarray(X, float).mean(axis=0)
    V = mesh_volume(X, tri)
    Vbox = L.prod()
    scale = 1.0 if phi is None else (phi * Vbox / (n_cells * V)) ** (1.0 / 3.0)
    if phi is not None and not (0.0 < phi <= 0.45):
        raise PackError(f"phi must be in (0, 0.45] (got {phi!r})")
    X = X * scale
    rad = np.hypot(X[:, 0], X[:, 1]).max()
    prof = rad / R0                            # the smooth shape's scale for this mesh
    if L.min() < 2 * (2 * rad + clearance):
        # (a cell must meet at most one image of another: the nearest)
        raise PackError(f"box: every length must be at least twice a cell's diameter plus the "
                        f"clearance, {2 * (2 * rad + clearance):.4g} um (got {L.min():.4g})")
    # how far the mesh's triangles stray from the smooth surface: kept as extra clearance
    cent = X[tri].mean(axis=1)
    sd, _ = shape().distance(cent / prof)
    margin = clearance + prof * np.abs(sd).max()
    pts_all = X / prof                          # body frame in units of the smooth shape's scale
    sub = pts_all[_farthest_points(pts_all, coarse)] if coarse and coarse < len(X) else pts_all
    rng = np.random.default_rng(seed)
    # random sequential addition at the start size: no overlap to begin with
    c = np.zeros((0, 3))
    R = np.zeros((0, 3, 3))
    sig0 = prof * start
    for k in range(n_cells):
        for _ in range(10000):
            c1 = np.vstack([c, rng.uniform(0.0, 1.0, (1, 3)) * L])
            R1 = np.concatenate([R, random_rotations(rng, 1)])
            ci, cj = overlaps(c1, R1, sig0, sub, L, margin)[:2]
            if not ((ci == k) | (cj == k)).any():
                break
        else:
            raise PackError(f"start: no room for cell {k + 1} at size {start} (lower start)")
        c, R = c1, R1
    g, s = 0.02, start
    it = last = 0
    stage_pts, clear_now = sub, margin
    while True:
        sigma = prof * s
        k = 0
        while True:
            worst = _relax_step(c, R, sigma, stage_pts, L, clear_now, maxmove=0.05 * sigma * R0)
            it += 1
            k += 1
            if worst == 0.0:
                break
            if it > max_iter:
                raise PackError(f"jammed: no overlap-free state at {phi_of(n_cells, V * s ** 3, Vbox):.3f} "
                                f"of the volume after {it} iterations (try a larger box or fewer cells)")
        if log and (it - last >= 50 or s == 1.0):
            last = it
            log(f"pack: size {s:.4f}, phi {n_cells * V * (scale * s) ** 3 / Vbox:.4f}, iterations {it}")
        if s == 1.0:
            if stage_pts is pts_all:
                break
            stage_pts, clear_now = pts_all, margin      # final stage: every vertex
            continue
        g = min(0.05, g * 1.5) if k <= 3 else (max(1e-3, g * 0.5) if k > 30 else g)
        s = min(1.0, s * (1 + g))
    return dict(centres=c, rotations=R, scale=scale, X=X, phi=n_cells * V * scale ** 3 / Vbox,
                clearance=clearance, margin=margin, seconds=time.time() - t0, iterations=it,
                box=L, n_cells=n_cells)


def phi_of(n, v, vbox):
    return n * v / vbox


def cell_vertices(p):
    """Unwrapped world positions of every cell's vertices (n_cells, V, 3)."""
    return p["centres"][:, None, :] + np.einsum("vk,nlk->nvl", p["X"], p["rotations"])


def place_nps(p, n, margin, seed=2, batch=20000):
    """n points uniform in the box outside every cell, each at least `margin` from the smooth
    surface of every cell plus the mesh's deviation from it (p['margin'] - p['clearance'])."""
    rng = np.random.default_rng(seed)
    L, c, R = p["box"], p["centres"], p["rotations"]
    X = p["X"]
    prof = np.hypot(X[:, 0], X[:, 1]).max() / R0
    need = margin + (p["margin"] - p["clearance"])
    sh = shape()
    out = []
    got = 0
    while got < n:
        P = rng.uniform(0.0, 1.0, (batch, 3)) * L
        ok = np.ones(batch, bool)
        d = _min_image(P[:, None, :] - c[None, :, :], L)              # (batch, cells, 3)
        pi, ci = np.nonzero(np.einsum("pck,pck->pc", d, d) < (prof * R0 + need) ** 2)
        Q = np.einsum("mk,mkl->ml", d[pi, ci], R[ci]) / prof
        sd, _ = sh.distance(Q)
        bad = pi[sd * prof < need]
        ok[bad] = False
        out.append(P[ok][: n - got])
        got += len(out[-1])
    return np.concatenate(out)[:n]


def write_data(path, p, topo, nps=None, masses=(1.0, 1.0), title="blood scene"):
    """The LAMMPS data file (atom_style bloodlb/membrane, triclinic box with zero tilt): cells are
    molecules 1..N of type 1, each vertex's reference position x0 its unwrapped packed position
    (stress-free at the packed size), positions wrapped into the box with image flags; NPs are
    type 2, molecule 0."""
    L = p["box"]
    Xc = cell_vertices(p)
    ncell, nv = Xc.shape[:2]
    nps = np.zeros((0, 3)) if nps is None else np.asarray(nps, float)
    natoms = ncell * nv + len(nps)
    nb, na, nd = len(topo["bonds"]), len(topo["angles"]), len(topo["dihedrals"])
    with open(path, "w") as f:
        f.write(f"{title} (python/bloodlb_pack.py): {ncell} cells, phi = {p['phi']:.6f}, "
                f"{len(nps)} nanoparticles\n\n")
        f.write(f"{natoms} atoms\n{ncell * nb} bonds\n{ncell * na} angles\n{ncell * nd} dihedrals\n"
                f"2 atom types\n1 bond types\n1 angle types\n1 dihedral types\n\n")
        f.write(f"0 {L[0]!r} xlo xhi\n0 {L[1]!r} ylo yhi\n0 {L[2]!r} zlo zhi\n0.0 0.0 0.0 xy xz yz\n\n")
        f.write("Masses\n\n" + "".join(f"{i + 1} {m!r}\n" for i, m in enumerate(masses)))
        f.write("\nAtoms # bloodlb/membrane\n\n")
        rows = []
        for m in range(ncell):
            x = Xc[m]
            img = np.floor(x / L).astype(int)
            xw = x - img * L
            base = m * nv
            rows += [f"{base + k + 1} {m + 1} 1 0.0 {xw[k, 0]!r} {xw[k, 1]!r} {xw[k, 2]!r} "
                     f"{x[k, 0]!r} {x[k, 1]!r} {x[k, 2]!r} {img[k, 0]} {img[k, 1]} {img[k, 2]}"
                     for k in range(nv)]
        base = ncell * nv
        rows += [f"{base + k + 1} 0 2 0.0 {q[0]!r} {q[1]!r} {q[2]!r} {q[0]!r} {q[1]!r} {q[2]!r} 0 0 0"
                 for k, q in enumerate(nps)]
        f.write("\n".join(rows) + "\n")
        for name, key in (("Bonds", "bonds"), ("Angles", "angles"), ("Dihedrals", "dihedrals")):
            t = topo[key]
            if not len(t):
                continue
            f.write(f"\n{name}\n\n")
            lines = []
            for m in range(ncell):
                off = m * nv + 1
                lines += [f"{m * len(t) + k + 1} {r[0]} " + " ".join(str(v + off) for v in r[1:])
                          for k, r in enumerate(t)]
            f.write("\n".join(lines) + "\n")
