"""fix bloodlb/cell fused yes (the local area term of angle_style bloodlb/area evaluated in the
fix's own pass over the triangles) against the styles it replaces: on a randomly deformed cell
straddling the periodic boundaries of a sheared box, the forces, the energies (the style's
eangle is the fused fix's f_cell[9]), the pressure tensor (virial) and a 400-step damped
trajectory agree to round-off, on 1 and 2 ranks; and the fused run adds nothing in the angle
style. Also: the reference run with kd = 0 differs (the comparison sees the term)."""
import numpy as np

from mbtest import HEALTHY, Checks, cell_input, deformed_run, make_mesh, parse_args

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4)
KEYS = ["PotEng", "E_angle", "f_cell", "f_cell[9]", "Pxx", "Pyy", "Pzz", "Pxy", "Pxz", "Pyz"]
THERMO = "pe eangle f_cell f_cell[9] pxx pyy pzz pxy pxz pyz"
CELL = f"ka {HEALTHY['ka']} kv {HEALTHY['kv']}"
res = {}
for nproc in (1, 2):
    for variant in ("styles", "fused", "nokd"):
        name = f"{variant}_np{nproc}"
        if variant == "nokd" and nproc == 2:
            continue
        p = dict(HEALTHY, kd=0.0) if variant == "nokd" else HEALTHY
        s = cell_input(mol, tilt=3.0, center=(0.2, 9.3, 0.1), rot=(30, 1, 0, 1), p=p,
                       cellopts=CELL + (" fused yes" if variant == "fused" else ""))
        r = deformed_run(a, s, name, nproc, THERMO, during="fix shear all deform 1 xy erate 0.002 remap v\n")
        res[name] = dict(r, t0={k: r["t0"][k][0] for k in KEYS}, t1={k: r["t1"][k][-1] for k in KEYS})


def compare(r, ref, what):
    """Largest relative differences: energies (styles' eangle + f_cell against the fused f_cell,
    the styles' eangle against f_cell[9]), pressure tensor, forces; positions after 400 steps."""
    errs = {}
    for tag in ("t0", "t1"):
        e_ref, e = ref[tag], r[tag]
        pe = abs(e["PotEng"] - e_ref["PotEng"]) / abs(e_ref["PotEng"])
        tot = abs(e["f_cell"] + e["E_angle"] - (e_ref["f_cell"] + e_ref["E_angle"])) / abs(e_ref["f_cell"] + e_ref["E_angle"])
        local = abs(e["f_cell[9]"] + e["E_angle"] - (e_ref["f_cell[9]"] + e_ref["E_angle"])) / abs(e_ref["E_angle"] + e_ref["f_cell[9]"])
        pk = KEYS[4:]
        pr = max(abs(e[k] - e_ref[k]) for k in pk) / max(abs(e_ref[k]) for k in pk)
        errs[tag] = max(pe, tot, local, pr)
    f = np.abs(r["F"] - ref["F"]).max() / np.sqrt(np.mean(ref["F"] ** 2))
    x = np.abs(r["X"] - ref["X"]).max()
    return errs["t0"], errs["t1"], f, x


for nproc in (1, 2):
    ref, fu = res[f"styles_np{nproc}"], res[f"fused_np{nproc}"]
    e0, e1, f, x = compare(fu, ref, nproc)
    ck.check(e0 < 1e-12 and e1 < 1e-10 and f < 1e-10 and x < 1e-8,
             f"{nproc} rank(s), fused against the styles: energies and pressure tensor {e0:.1e} (first step), "
             f"{e1:.1e} (after 400 sheared steps), forces {f:.1e} (relative), positions {x:.1e} um")
    ck.check(fu["t0"]["E_angle"] == 0.0 and ref["t0"]["f_cell[9]"] == 0.0 and ref["t0"]["E_angle"] > 0.0,
             f"{nproc} rank(s): fused, the angle style adds nothing (eangle {fu['t0']['E_angle']:.3g}); the "
             f"fix's local area energy {fu['t0']['f_cell[9]']:.6g} is the style's {ref['t0']['E_angle']:.6g}")
e0, e1, f, x = compare(res["fused_np2"], res["fused_np1"], "np")
ck.check(e0 < 1e-10 and f < 1e-10 and x < 1e-8,
         f"fused, 2 ranks against 1: energies and pressure {e0:.1e}, forces {f:.1e}, positions {x:.1e} um")
# the comparison can fail: without the local area term the forces differ far beyond round-off
_, _, f, _ = compare(res["nokd_np1"], res["styles_np1"], "kd")
ck.check(f > 1e-3, f"reference without the local area term (kd = 0): forces differ by {f:.1e} (relative)")
ck.finish()
