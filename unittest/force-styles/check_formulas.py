#!/usr/bin/env python3
"""Our six YAML references (tests/*.yaml: x0 references on data.membrane; fixed l0, A0, theta0
on LAMMPS's data.fourmol, units real) against the formulas of the doc pages, evaluated here with
numpy and nothing of the package: the YAML numbers were written by the drivers from the code
itself, so they guard against change, while this checks they are right.

- bond wlc/pow (doc/bond_wlc_pow.rst): U = kBT lmax/(4p) (3x^2 - 2x^3)/(1-x) + kp/((m-1) l^(m-1)),
  x = l/lmax, lmax_i = l0_i/x0, p from the closed form of the mu0 mapping with the type's mean
  rest length, kp_i = (kBT/p) l0_i^m [1/(4(1-x0)^2) - 1/4 + x0]; l0_i = |x0_j - x0_i| or l0.
- angle bloodlb/area (doc/angle_bloodlb_area.rst): U = kd (A - A0)^2 / (2 A0), A0 from x0 or A0.
- dihedral bloodlb/bending (doc/dihedral_bloodlb_bending.rst): U = kb [1 - cos(theta - theta0)],
  kb = 2 kc/sqrt(3), theta the signed angle between the outward normals of (i,j,k) and (k,j,l),
  > 0 where convex, theta0 the same angle of x0, or theta0 (the sign convention matters there).

Energies against init_energy; forces as central differences of the numpy energy against
init_forces; the virial sum_i x_i F_i (unwrapped x, each term's forces summing to zero) against
init_stress."""
import argparse
import os
import sys

import numpy as np
import yaml

ap = argparse.ArgumentParser()
ap.add_argument("--tests", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "tests"))
ap.add_argument("--inputs", required=True, help="the drivers' input folder (data.membrane, LAMMPS's data.fourmol)")
args = ap.parse_args()


def read_data(path):
    """Atoms (unwrapped x, x0) and the topology sections of data.membrane."""
    lines = open(path).read().splitlines()
    box = {}
    sections, cur = {}, None
    for line in lines[1:]:
        s = line.split("#")[0].strip()
        if not s:
            continue
        if s.endswith("xlo xhi"):
            box["x"] = [float(v) for v in s.split()[:2]]
        elif s.endswith("ylo yhi"):
            box["y"] = [float(v) for v in s.split()[:2]]
        elif s.endswith("zlo zhi"):
            box["z"] = [float(v) for v in s.split()[:2]]
        elif s[0].isalpha():
            cur = s.split()[0]
            sections[cur] = []
        elif cur:
            sections[cur].append(s.split())
    L = np.array([box[c][1] - box[c][0] for c in "xyz"])
    atoms = sorted(sections["Atoms"], key=lambda r: int(r[0]))
    x = np.array([[float(v) for v in r[4:7]] for r in atoms])
    membrane = len(atoms[0]) == 13    # bloodlb/membrane: x0 between x and the image flags
    x0 = np.array([[float(v) for v in r[7:10]] for r in atoms]) if membrane else None
    img = np.array([[int(v) for v in r[-3:]] for r in atoms])
    topo = {k: np.array([[int(v) for v in r[1:]] for r in sections[k]]) for k in ("Bonds", "Angles", "Dihedrals")}
    for k in topo:
        topo[k][:, 1:] -= 1    # atom indices from 0
    return x + img * L, x0, topo


def coeffs(text, defaults):
    """'type key value key value ...' lines of a YAML coefficient block, as dicts per type."""
    out = {}
    for line in text.strip().splitlines():
        f = line.split()
        d = dict(defaults)
        d.update({f[i]: float(f[i + 1]) for i in range(1, len(f), 2)})
        out[int(f[0])] = d
    return out


def bond_energy(x, x0, bonds, cf):
    E = 0.0
    for t, c in cf.items():
        sel = bonds[bonds[:, 0] == t]
        l = np.linalg.norm(x[sel[:, 2]] - x[sel[:, 1]], axis=1)
        l0 = np.full(len(l), c["l0"]) if "l0" in c else np.linalg.norm(x0[sel[:, 2]] - x0[sel[:, 1]], axis=1)
        kT = c["kBT"] if "kBT" in c else BOLTZ * c["temp"]
        x0r, m, mu0 = c["x0"], c["m"], c["mu0"]
        A = x0r / (2 * (1 - x0r) ** 3) - 1 / (4 * (1 - x0r) ** 2) + 0.25
        B = 1 / (4 * (1 - x0r) ** 2) - 0.25 + x0r
        # mu0 = sqrt3 kBT/(4 p lbar0) [A + (m+1) B], since lmax x0 = lbar0 and kp = (kBT/p) lbar0^m B
        p = np.sqrt(3) * kT * (A + (m + 1) * B) / (4 * mu0 * l0.mean())
        lmax = l0 / x0r
        kp = kT / p * l0**m * B
        xr = l / lmax
        E += np.sum(kT * lmax / (4 * p) * (3 * xr**2 - 2 * xr**3) / (1 - xr) + kp / ((m - 1) * l ** (m - 1)))
    return E


def tri_area(x, t):
    return 0.5 * np.linalg.norm(np.cross(x[t[:, 1]] - x[t[:, 0]], x[t[:, 2]] - x[t[:, 0]]), axis=1)


def angle_energy(x, x0, angles, cf):
    E = 0.0
    for t, c in cf.items():
        sel = angles[angles[:, 0] == t][:, 1:]
        A = tri_area(x, sel)
        A0 = np.full(len(A), c["A0"]) if "A0" in c else tri_area(x0, sel)
        E += np.sum(c["kd"] * (A - A0) ** 2 / (2 * A0))
    return E


def signed_theta(x, d):
    i, j, k, l = (x[d[:, c]] for c in range(4))
    n1 = np.cross(j - i, k - i)
    n2 = np.cross(j - k, l - k)
    n1 /= np.linalg.norm(n1, axis=1)[:, None]
    n2 /= np.linalg.norm(n2, axis=1)[:, None]
    # convex: l lies below the plane of (i,j,k) seen along its outward normal
    sign = np.where(np.einsum("ij,ij->i", l - j, n1) < 0, 1.0, -1.0)
    return sign * np.arctan2(np.linalg.norm(np.cross(n1, n2), axis=1), np.einsum("ij,ij->i", n1, n2))


def dihedral_energy(x, x0, dihedrals, cf):
    E = 0.0
    for t, c in cf.items():
        sel = dihedrals[dihedrals[:, 0] == t][:, 1:]
        kb = 2 * c["kc"] / np.sqrt(3)
        th0 = np.radians(c["theta0"]) if "theta0" in c else signed_theta(x0, sel)
        E += np.sum(kb * (1 - np.cos(signed_theta(x, sel) - th0)))
    return E


def forces(energy, x, h=1e-4):
    """-dU/dx by the fourth-order central difference: truncation ~h^4 |U^(5)|, rounding
    ~1e-16 |U|/h, both about 1e-10 of the largest force here."""
    F = np.zeros_like(x)
    for a in range(x.shape[0]):
        for c in range(3):
            def e(s):
                xs = x.copy()
                xs[a, c] += s
                return energy(xs)
            F[a, c] = -(8 * (e(h) - e(-h)) - (e(2 * h) - e(-2 * h))) / (12 * h)
    return F


BOLTZ = 0.0019872067    # LAMMPS's kB in units real (in.fourmol's units), for `temp`
WLC = {"x0": 1 / 2.2, "m": 2.0}
cases = [("bond-wlc_pow.yaml", "bond_coeff", "Bonds", bond_energy, WLC),
         ("angle-bloodlb_area.yaml", "angle_coeff", "Angles", angle_energy, {}),
         ("dihedral-bloodlb_bending.yaml", "dihedral_coeff", "Dihedrals", dihedral_energy, {}),
         ("bond-wlc_pow_l0.yaml", "bond_coeff", "Bonds", bond_energy, WLC),
         ("angle-bloodlb_area_A0.yaml", "angle_coeff", "Angles", angle_energy, {}),
         ("dihedral-bloodlb_bending_theta0.yaml", "dihedral_coeff", "Dihedrals", dihedral_energy, {})]
failed = 0
for yname, key, section, efun, defaults in cases:
    ref = yaml.safe_load(open(os.path.join(args.tests, yname)))
    data = "data.membrane" if ref["input_file"] == "in.membrane" else "data.fourmol"
    x, x0, topo = read_data(os.path.join(args.inputs, data))
    cf = coeffs(ref[key], defaults)

    def energy(xx):
        return efun(xx, x0, topo[section], cf)

    E = energy(x)
    F = forces(energy, x)
    Fref = np.array([[float(v) for v in line.split()[1:]] for line in ref["init_forces"].strip().splitlines()])
    S = np.array([F[:, 0] @ x[:, 0], F[:, 1] @ x[:, 1], F[:, 2] @ x[:, 2],
                  F[:, 0] @ x[:, 1], F[:, 0] @ x[:, 2], F[:, 1] @ x[:, 2]])
    Sref = np.array([float(v) for v in ref["init_stress"].split()])
    dE = abs(E / ref["init_energy"] - 1)
    dF = np.abs(F - Fref).max() / np.abs(Fref).max()
    dS = np.abs(S - Sref).max() / np.abs(Sref).max()
    ok = dE <= 1e-12 and dF <= 1e-8 and dS <= 1e-8
    failed += not ok
    print(f"{'PASS' if ok else 'FAIL'} {yname}: energy {E:.15g} vs {ref['init_energy']:.15g} (rel {dE:.1e}); "
          f"forces max rel {dF:.1e}; virial max rel {dS:.1e}")
print(f"{len(cases) - failed} passed, {failed} failed")
sys.exit(1 if failed else 0)
