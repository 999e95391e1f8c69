"""Two-way coupling of fix bloodlb/np: the particle's force pushes the fluid through the same
trilinear stencil that interpolates its velocity, and the bare friction is corrected by the
lattice's own self-mobility 1/(g eta dx), g measured at init (core/coupling).

1. Stokes drag: one particle pulled by a constant force in a periodic cube (net force balanced by
   a uniform body force on the fluid) moves at F (1/(6 pi eta a) - 2.837/(6 pi eta L)), Hasimoto's
   periodic Stokes mobility, within 1%; without the correction (friction_g none) it is faster by
   the lattice's 1/(g eta dx), which the test also sees. This compares a dynamic LAMMPS run
   against a static lattice Green's function computed by separate code.
2. Momentum: the forces spread into the fluid sum to the applied force exactly, across ranks:
   with the balancing body force the fluid momentum stays zero to round-off on 2 ranks while the
   particle crosses rank boundaries.
3. Decomposition: many forced particles in Lees-Edwards shear, crossing the sheared boundary,
   give the same trajectories on 1 rank and on 2 ranks split along y and along z.
4. Free particles (no force) put nothing into the fluid: two-way and one-way trajectories are
   identical, so their diffusivity is Stokes-Einstein (test_np_shear checks the one-way one)."""
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "fluid"))
from lbtest import Checks, parse_args, run_lammps, thermo, write_atoms_data  # noqa: E402

TAU, A = 1.0, 0.3
ETA = (TAU - 0.5) / 3.0
F = 2e-3 * np.array([1.0, 0.6180339887, 0.3819660113])


def drag_script(L, procs="* * *", g="auto", steps=12000):
    V = float(L) ** 3
    return f"""units lj
atom_style atomic
boundary p p p
processors {procs}
atom_modify map array
region box block 0 {L} 0 {L} 0 {L}
create_box 1 box
create_atoms 1 single 0.37 7.21 7.13
mass 1 1.0
timestep 1.0
comm_modify cutoff 1.0
fix fl all bloodlb/fluid dx 1.0 tau {TAU} density 1.0 force {-F[0] / V!r} {-F[1] / V!r} {-F[2] / V!r}
fix np all bloodlb/np fluid fl temp 1e-300 seed 1 radius {A} coupling two-way friction_g {g}
fix push all addforce {F[0]!r} {F[1]!r} {F[2]!r}
compute d all displace/atom
variable dx equal c_d[1][1]
variable dy equal c_d[1][2]
variable dz equal c_d[1][3]
thermo_style custom step v_dx v_dy v_dz f_fl[2] f_fl[3] f_fl[4] f_np
thermo_modify format float %.15g
thermo 500
run {steps}
"""


def drag(lmp, w, L, procs="* * *", g="auto", np_=1):
    name = f"drag{L}_{g}_{procs.replace(' ', '').replace('*', 'a')}"
    out = run_lammps(lmp, w, drag_script(L, procs, g), name, np_=np_)
    th = thermo(out)[0]
    half = len(th["Step"]) // 2
    t = th["Step"][half:]
    v = np.array([np.polyfit(t, th[c][half:], 1)[0] for c in ("v_dx", "v_dy", "v_dz")])
    mob = v @ F / (F @ F)
    return mob, th, out


def main():
    a = parse_args()
    w = a.workdir
    ck = Checks()
    L = 16
    want = 1 / (6 * np.pi * ETA * A) - 2.837297 / (6 * np.pi * ETA * L)
    mob, th, out = drag(a.lmp, w, L)
    g = th["f_np"][-1]
    m = re.search(r"g = ([0-9.]+) measured for tau", out)
    ck.check(bool(m), f"g measured at init: {g:.6g}, reported in the log")
    ck.check(abs(mob / want - 1) <= 0.01,
             f"drag L={L}: mobility {mob:.6f}, Hasimoto {want:.6f}, ratio {mob / want:.5f} (limit 1%)")
    mob0, _, _ = drag(a.lmp, w, L, g="none")
    excess = mob0 - mob
    ck.check(abs(excess * g * ETA - 1) <= 0.02,
             f"uncorrected: mobility {mob0:.6f}; excess {excess:.6f} vs 1/(g eta dx) = {1 / (g * ETA):.6f} "
             "(limit 2%)")
    # momentum: zero (to round-off) on 2 ranks, the particle crossing y and z rank boundaries
    mob2, th2, _ = drag(a.lmp, w, L, procs="1 2 1", np_=2)
    # (step 0 is before any force has acted; the uniform force is halved out of it)
    pmax = max(np.abs(th2[c][1:]).max() for c in ("f_fl[2]", "f_fl[3]", "f_fl[4]"))
    impulse = np.linalg.norm(F) * th2["Step"][-1]
    travel = th2["v_dy"][-1]
    print(f"2 ranks: mobility {mob2:.6f}, |fluid momentum| max {pmax:.3e} (impulse given {impulse:.3g}), "
          f"y travel {travel:.3g} from 7.21 across the rank boundary at 8")
    ck.check(pmax <= 1e-12 * impulse, f"2 ranks: |fluid momentum| max {pmax:.3e} for an impulse of "
             f"{impulse:.3g}: conserved to round-off")
    ck.check(travel >= 8, f"2 ranks: the particle crossed both rank boundaries along y ({travel:.3g})")
    ck.check(abs(mob2 / mob - 1) <= 1e-9, f"1 and 2 ranks give the same drag ({mob2:.9f}, {mob:.9f})")

    # many forced particles in shear, across the sheared boundary, on 1 and 2 ranks
    def shear_script(procs, coupling, force=True):
        return f"""units lj
atom_style atomic
boundary p p p
processors {procs}
read_data data.shear
timestep 1.0
neighbor 0.5 bin
neigh_modify every 1 delay 0 check yes
comm_modify cutoff 1.0
fix fl all bloodlb/fluid dx 1.0 tau {TAU} density 1.0 init couette
fix shear all deform 1 xy erate 2e-3 remap v
fix np all bloodlb/np fluid fl temp 1e-5 seed 3 radius {A} coupling {coupling}
""" + ("variable fx atom 2e-4*sin(2*PI*y/8)\nvariable fy atom 1e-4*cos(2*PI*x/8)\n"
       "fix push all addforce v_fx v_fy 0.0\n" if force else "") + """dump d all custom 500 dump.shear id xu yu zu
dump_modify d sort id format float %.16g
run 3000
"""

    def final_positions(name):
        with open(os.path.join(w, name)) as f:
            lines = f.read().splitlines()
        last = max(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
        return np.array([[float(v) for v in line.split()[1:]] for line in lines[last + 1:]])

    write_atoms_data(os.path.join(w, "data.shear"), 200, 8, seed=99, title="forced particles")
    ref = None
    for procs, n in (("1 1 1", 1), ("1 2 1", 2), ("1 1 2", 2)):
        run_lammps(a.lmp, w, shear_script(procs, "two-way"), "shear" + procs.replace(" ", ""), np_=n)
        X = final_positions("dump.shear")
        if ref is None:
            ref = X
            continue
        d = np.abs(X - ref).max()
        ck.check(d <= 1e-9, f"sheared, forced, two-way: processors {procs} vs 1 rank: max difference {d:.3e}")
    run_lammps(a.lmp, w, shear_script("1 1 1", "one-way"), "shear_oneway")
    d = np.abs(final_positions("dump.shear") - ref).max()
    ck.check(d >= 1e-6, f"forced particles: two-way vs one-way differ by {d:.3e} (the fluid responds)")
    run_lammps(a.lmp, w, shear_script("1 1 1", "two-way", force=False), "free_twoway")
    X2 = final_positions("dump.shear")
    run_lammps(a.lmp, w, shear_script("1 1 1", "one-way", force=False), "free_oneway")
    d = np.abs(final_positions("dump.shear") - X2).max()
    ck.check(d <= 1e-12, f"free particles: two-way vs one-way differ by {d:.3e}")
    ck.finish()


if __name__ == "__main__":
    main()
