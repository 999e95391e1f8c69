"""Free Brownian nanoparticles in Lees-Edwards shear with no cells (fix bloodlb/np + compute
msd/nonaffine), against the exact shear-dispersion law of formulas.md:

  raw (advection of the start point removed):  <dx^2> = 2Dt (1 + gdot^2 t^2 / 3),
                                               <dx dy> = D gdot t^2,  <dy^2> = <dz^2> = 2Dt
  non-affine (x - int gdot y ds, own unwrapped y): <x_na^2> = 2Dt, no cross terms

with D = kT / (6 pi mu a). The shear dispersion term dominates <dx^2> by 30x at the end of the run,
so a particle whose image across the sheared boundary is not unwrapped continuously, or an
affine integral taken with the wrong y, shows up at once. Then: the same trajectories on 1 and 2
ranks (the noise is keyed by atom ID and step, not by rank), and across a restart mid-run."""
import os

import numpy as np
from bloodlb import Checks, parse_args, read_dump, run_lammps, thermo, write_atoms_data
from msd_diffusion import covariance, diffusion

N_NP, L, GDOT, MU, A, T = 5000, 8, 1.0e-3, 1.0 / 6.0, 0.5, 1.0e-4
STEPS, EVERY = 10000, 250
DB = T / (6 * np.pi * MU * A)


def script(name, steps=STEPS, procs="* * *", restart_in=None, restart_out=None, coupling=""):
    head = f"""units lj
atom_style atomic
boundary p p p
processors {procs}
read_data data.np
"""
    if restart_in:
        head = f"processors {procs}\nread_restart {restart_in}\n"
    return head + f"""timestep 1.0
neighbor 0.5 bin
neigh_modify every 1 delay 0 check yes
comm_modify cutoff 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {MU!r} density 1.0 init couette
fix shear all deform 1 xy erate {GDOT} remap v
fix np all bloodlb/np fluid fl temp {T} seed 2024 radius {A} {coupling}
compute msd all msd/nonaffine
dump d all custom {EVERY} dump.{name} id c_msd[1] c_msd[2] c_msd[3]
dump p all custom {STEPS // 2} pos.{name} id x y z
dump_modify d sort id format float %.16g
thermo_style custom step c_msd[1] c_msd[2] c_msd[3] c_msd[4] c_msd[5] c_msd[6] &
  c_msd[7] c_msd[8] c_msd[9] c_msd[10] c_msd[11] c_msd[12]
thermo_modify format float %.12g
thermo 1000
run {steps}
""" + (f"write_restart {restart_out}\n" if restart_out else "")


def position_difference(P, Q):
    """Largest difference of wrapped positions; x modulo the box length, since LAMMPS may flip
    the box at different steps in runs that reneighbour on different steps (a restart does)."""
    d = P - Q
    d[..., 0] = (d[..., 0] + L / 2) % L - L / 2
    return np.abs(d).max()


def check_raw_law(th, ck):
    """Single-origin raw covariances at every thermo step against the exact law, with the
    sampling error of a variance or covariance of N Gaussian pairs (4 sigma)."""
    t = th["Step"][1:] * 1.0
    n = float(N_NP)
    sxx = 2 * DB * t * (1 + GDOT**2 * t**2 / 3)
    sxy = DB * GDOT * t**2
    syy = 2 * DB * t
    checks = [("raw <dx dx>", th["c_msd[7]"][1:], sxx, sxx * np.sqrt(2 / n)),
              ("raw <dy dy>", th["c_msd[8]"][1:], syy, syy * np.sqrt(2 / n)),
              ("raw <dz dz>", th["c_msd[9]"][1:], syy, syy * np.sqrt(2 / n)),
              ("raw <dx dy>", th["c_msd[10]"][1:], sxy, np.sqrt((sxx * syy + sxy**2) / n)),
              ("raw <dx dz>", th["c_msd[11]"][1:], 0 * t, np.sqrt(sxx * syy / n)),
              ("raw <dy dz>", th["c_msd[12]"][1:], 0 * t, np.sqrt(syy * syy / n))]
    for name, got, want, sig in checks:
        z = np.abs(got - want) / sig
        ck.check(z.max() <= 4.0, f"{name}: end {got[-1]:.6g} vs exact {want[-1]:.6g}, "
                 f"max |z| = {z.max():.2f} (limit 4 sigma)")
    # the dispersion term must really be there (guards against a test that passes with gdot = 0)
    # (the ratio of two variances of N samples each: relative sampling error sqrt(4/N), 4 sigma);
    # with gdot = 0 the ratio would be 1, not 34
    ratio = th["c_msd[7]"][-1] / th["c_msd[8]"][-1]
    exact = 1 + GDOT**2 * t[-1]**2 / 3
    ck.check(abs(ratio / exact - 1) <= 4 * np.sqrt(4 / n) and exact > 10,
             f"raw <dx^2>/<dy^2> at the end = {ratio:.2f}, exact {exact:.2f} "
             f"(limit {4 * np.sqrt(4 / n):.0%}): the shear dispersion is there")


def check_nonaffine(dump, ck, label):
    """D from the covariance of the non-affine displacement over one dump interval, averaged over
    all atoms and all 40 time origins (2e5 samples, 0.3% sampling error): for a process that is
    diffusive from the start it is the most precise estimate. The tool's long-time slope fit
    (fewer independent samples) must agree with it within its own error bars."""
    steps, X = read_dump(dump)
    D = covariance(X, [1])[0] / (2.0 * EVERY)
    _, _, Dfit = diffusion(X, EVERY * 1.0, 0.3, 1.0)
    names = ["xx", "yy", "zz", "xy", "xz", "yz"]
    print(f"{label}: non-affine D/D_B = " + ", ".join(f"{n} {d / DB:.4f}" for n, d in zip(names, D)))
    print(f"{label}: long-time fit D/D_B = " + ", ".join(f"{n} {d / DB:.4f}" for n, d in zip(names, Dfit)))
    for n, d in zip(names[:3], Dfit[:3]):
        ck.check(abs(d / DB - 1) <= 0.06, f"{label}: long-time fit D_{n}/D_B = {d / DB:.4f}, 1 within 6%")
    for n, d in zip(names[:3], D[:3]):
        ck.check(abs(d / DB - 1) <= 0.02, f"{label}: non-affine D_{n}/D_B = {d / DB:.4f}, 1 within 2%")
    for n, d in zip(names[3:], D[3:]):
        ck.check(abs(d / DB) <= 0.02, f"{label}: non-affine D_{n}/D_B = {d / DB:.4f}, |.| <= 0.02")
    return X


def main():
    a = parse_args()
    w = a.workdir
    ck = Checks()
    write_atoms_data(os.path.join(w, "data.np"), N_NP, L, seed=4711, title="free nanoparticles")
    out = run_lammps(a.lmp, w, script("np1"), "np1")
    th = thermo(out)[0]
    check_raw_law(th, ck)
    X1 = check_nonaffine(os.path.join(w, "dump.np1"), ck, "1 rank")
    # the thermo non-affine covariance (single origin) agrees with the dump's per-atom values
    d = X1[-1] - X1[-1].mean(axis=0)
    ck.check(abs((d[:, 0] ** 2).mean() - th["c_msd[1]"][-1]) <= 1e-9 * th["c_msd[1]"][-1],
             "compute msd/nonaffine vector and per-atom output agree")

    for procs in ("1 2 1", "1 1 2"):
        tag = procs.replace(" ", "")
        run_lammps(a.lmp, w, script("np" + tag, procs=procs), "np" + tag, np_=2)
        _, X2 = read_dump(os.path.join(w, "dump.np" + tag))
        diff = np.abs(X2 - X1).max()
        # positions too: the advection by the fluid depends on where the particle is
        _, P1 = read_dump(os.path.join(w, "pos.np1"))
        _, P2 = read_dump(os.path.join(w, "pos.np" + tag))
        diff = max(diff, position_difference(P2, P1))
        ck.check(diff < 1e-9, f"processors {procs} vs 1 rank: max per-atom difference {diff:.3e}")

    # restart mid-run: N/2, write_restart, read_restart, N/2 (on 2 ranks for the second half)
    run_lammps(a.lmp, w, script("ra", steps=STEPS // 2, restart_out="np.restart"), "ra")
    run_lammps(a.lmp, w, script("rb", steps=STEPS // 2, restart_in="np.restart", procs="1 2 1"), "rb", np_=2)
    _, Xb = read_dump(os.path.join(w, "dump.rb"))
    _, P1 = read_dump(os.path.join(w, "pos.np1"))
    _, Pb = read_dump(os.path.join(w, "pos.rb"))
    diff = max(np.abs(Xb[-1] - X1[-1]).max(), position_difference(Pb[-1], P1[-1]))
    ck.check(diff < 1e-9, f"restart at step {STEPS // 2}: max per-atom difference at the end {diff:.3e}")
    ck.finish()


if __name__ == "__main__":
    main()
