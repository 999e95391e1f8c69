"""Decomposition and newton_bond invariance: energies, forces, the pressure tensor (virial) and
a short trajectory of a perturbed cell straddling the periodic boundaries of a sheared box are
the same on 1 and 2 ranks, with newton_bond on and off (to round-off)."""
import numpy as np

from mbtest import Checks, cell_input, deformed_run, make_mesh, parse_args

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4)
KEYS = ["PotEng", "E_bond", "E_angle", "E_dihed", "f_cell", "Pxx", "Pyy", "Pzz", "Pxy", "Pxz", "Pyz"]
res = {}
for nproc in (1, 2):
    for newton in ("on", "off"):
        name = f"np{nproc}_newton_{newton}"
        s = cell_input(mol, newton=newton, tilt=3.0, center=(0.2, 9.3, 0.1), rot=(30, 1, 0, 1))
        keys = " ".join(k.lower().replace('poteng', 'pe').replace('e_bond', 'ebond').replace('e_angle', 'eangle')
                        .replace('e_dihed', 'edihed') for k in KEYS)
        res[name] = deformed_run(a, s, name, nproc, keys)

ref = res["np1_newton_on"]
for name, r in res.items():
    if name == "np1_newton_on":
        continue
    e = max(abs(r["t0"][k][0] - ref["t0"][k][0]) / max(abs(ref["t0"][k][0]), 1e-30) for k in KEYS[:5])
    p = max(abs(r["t0"][k][0] - ref["t0"][k][0]) for k in KEYS[5:]) / max(abs(ref["t0"][k][0]) for k in KEYS[5:])
    f = np.abs(r["F"] - ref["F"]).max() / np.sqrt(np.mean(ref["F"] ** 2))
    x = np.abs(r["X"] - ref["X"]).max()
    ck.check(e < 1e-10 and p < 1e-10 and f < 1e-10 and x < 1e-8,
             f"{name} vs np1_newton_on: energies {e:.1e}, pressure tensor {p:.1e}, forces {f:.1e} "
             f"(relative), positions after 400 steps {x:.1e} um")
ck.finish()
