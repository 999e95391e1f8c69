"""Optical-tweezers stretching (Mills et al. 2004) with examples/rbc_stretch/in.rbc_stretch at the
paper's resolution (642 vertices), on fewer forces than the example:

* at zero force the diameters and thickness are the mesh's own (the cell is force-free at rest);
* axial and transverse diameters within the experimental range at 16, 47.2, 108.9, 192.7 pN;
* the state at 192.7 pN reached from rest equals the one reached by loading step by step (one
  elastic minimum, no hysteresis) and is a minimum (force residual below tolerance);
* mirror symmetry: seen along its axis the mesh is mirror-symmetric about the pull direction of
  the example (rot 0), so the cell turned 6 degrees either way gives the same diameters, which
  differ from those at rot 0 (the turn reaches the model);
* exact scaling of the model: with every modulus (mu0, k_c, k_d, k_a, k_v) and the force doubled
  the shape is unchanged, and it does not depend on the temperature (the WLC persistence length
  is mapped from mu0, so kB T cancels out of the T = 0 mechanics)."""
import os
import shutil

import numpy as np

from mbtest import Checks, make_mesh, mills_data, parse_args, run_lammps, stretch_rows

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.join(here, "..", "..")
a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=8)
shutil.copy(os.path.join(root, "potentials", "rbc_healthy.micro"), a.workdir)
with open(os.path.join(root, "examples", "rbc_stretch", "in.rbc_stretch")) as f:
    base = f.read()


def stretch(name, forces, pot="rbc_healthy.micro", extra=""):
    """Run the example's input on `forces` (pN); returns a list of dicts, one per force."""
    s = (f"variable mol index {mol}\nvariable pot index {pot}\n"
         f"variable F index {' '.join(str(f) for f in forces)}\n{extra}" + base)
    return stretch_rows(run_lammps(a.lmp, a.workdir, s, name))


def scaled_pot(name, s=1.0, temp=None):
    """The healthy-cell file with all moduli times s (and the temperature replaced)."""
    out = []
    for line in open(os.path.join(a.workdir, "rbc_healthy.micro")):
        w = line.split()
        if len(w) == 4 and w[0] == "variable" and w[1] in ("rbc_mu0", "rbc_kc", "rbc_kd", "rbc_ka", "rbc_kv"):
            line = f"variable {w[1]} equal {float(w[3]) * s!r}\n"
        if temp is not None and len(w) == 4 and w[1] == "rbc_temp":
            line = f"variable rbc_temp equal {temp}\n"
        out.append(line)
    with open(os.path.join(a.workdir, name), "w") as f:
        f.writelines(out)
    return name


# experimental mean and range (Mills et al. 2004; the copy kept with examples/rbc_stretch)
exp = mills_data()

xyz = []
with open(os.path.join(a.workdir, mol)) as f:
    lines = f.read().splitlines()
i = lines.index("Coords") + 2
while lines[i].strip():
    xyz.append([float(v) for v in lines[i].split()[1:4]])
    i += 1
ext = np.ptp(np.array(xyz), axis=0)

forces = [0, 16.0, 47.2, 108.9, 192.7]
r = stretch("steps", forces)
ck.check(len(r) == len(forces), f"{len(r)} relaxed states for {len(forces)} forces")
d0 = r[0]
ck.check(abs(d0["DA"] - ext[0]) < 1e-4 and abs(d0["DT"] - ext[1]) < 1e-4 and abs(d0["H"] - ext[2]) < 1e-4,
         f"zero force: D_A {d0['DA']:.5f} D_T {d0['DT']:.5f} H {d0['H']:.5f} = the mesh's "
         f"{ext[0]:.5f} {ext[1]:.5f} {ext[2]:.5f} (diameter 7.82)")
for row in r[1:]:
    e = exp[np.argmin(abs(exp[:, 0] - row["F_pN"]))]
    ok = e[5] <= row["DA"] <= e[6] and e[2] <= row["DT"] <= e[3]
    ck.check(ok, f"F {row['F_pN']:6.1f} pN: D_A {row['DA']:.3f} in [{e[5]:.3f}, {e[6]:.3f}] (mean "
             f"{e[4]:.3f}), D_T {row['DT']:.3f} in [{e[2]:.3f}, {e[3]:.3f}] (mean {e[1]:.3f}); area "
             f"{row['dA']:.1e}, volume {row['dV']:.1e}")
ck.check(all(row["fnorm"] < 1.01e-8 for row in r[1:]), "every state relaxed to a force 2-norm < 1e-8")

top = stretch("from_rest", [192.7])[0]
d = max(abs(top["DA"] - r[-1]["DA"]), abs(top["DT"] - r[-1]["DT"]), abs(top["H"] - r[-1]["H"]))
# (printed to 1e-5 um)
ck.check(d < 1e-3, f"192.7 pN from rest vs step by step: diameters differ by {d:.1e} um")

sc = stretch("scaled", [2 * 47.2], pot=scaled_pot("rbc_x2.micro", s=2.0))[0]
tc = stretch("cold", [47.2], pot=scaled_pot("rbc_200K.micro", temp=200.0))[0]
ref = r[2]
dsc = max(abs(sc[k] - ref[k]) for k in ("DA", "DT", "H"))
dtc = max(abs(tc[k] - ref[k]) for k in ("DA", "DT", "H"))
mp = stretch("rot_plus6", [47.2], extra="variable rot index 6\n")[0]
mm = stretch("rot_minus6", [47.2], extra="variable rot index -6\n")[0]
dm = max(abs(mp[k] - mm[k]) for k in ("DA", "DT", "H"))
ck.check(dm < 1e-4, f"47.2 pN turned +6 and -6 degrees: diameters differ by {dm:.1e} um")
d6 = abs(mp["DA"] - ref["DA"])
ck.check(d6 > 1e-2, f"47.2 pN turned 6 degrees: D_A {mp['DA']:.4f} differs from rot 0's "
         f"{ref['DA']:.4f} by {d6:.3f} um")
ck.check(dsc < 1e-3, f"moduli x2 at 94.4 pN = healthy at 47.2 pN: largest difference {dsc:.1e} um")
ck.check(dtc < 1e-3, f"200 K instead of 310 K at 47.2 pN: largest difference {dtc:.1e} um")
ck.finish()
