"""Reduced-precision populations (fix bloodlb/fluid precision fp32, fp32x and fp16): the analytic
tests within the tolerance that follows from float (half) rounding, bitwise decomposition
invariance and a bitwise restart within each, a restart of another precision refused with one
ERROR naming 'precision', and a bad precision refused with one ERROR listing the choices.

FP32 stores s = f - w_q as a float, so each step rounds every population by at most
eps32/2 |s| (eps32 = 2^-23), and the arithmetic is double. FP32X stores the same and computes the
collision in float on s. The tolerances below are worst cases built from those bounds, not from
observed values: per step, the x momentum of a node moves by at most K eps32/2 max|s|, with
K = 10 for FP32 (the 10 populations with c_x != 0, rounded once each) and, for FP32X,
K = 10 + 150 + 684 = 844: the same storage rounding, three roundings in a + omega (feq - a) of
terms up to 5 max|s| for those 10 populations, and the momentum sum's error (18 roundings over
19 terms) fed back through the equilibrium with omega < 2 (2 * 18 * 19). The density sum's error
enters every equilibrium population as w_q times it and cancels in the momentum.
FP16 stores 2^15 s as a binary16 and computes as FP32X: its storage rounds by at most eps16/2 |s|
(eps16 = 2^-10; the scale keeps every |s| >= 2^-29 a normal half), and FP32X's float arithmetic
adds 834 eps32/2 = 0.1 eps16/2, so K = 11 in units of eps16/2 max|s|."""
import os
import struct

import numpy as np
from lbtest import HEADER, Checks, box, parse_args, read_vti, run_lammps, thermo

a = parse_args()
ck = Checks()
EPS32 = 2.0 ** -23
EPS = {"fp32": EPS32, "fp32x": EPS32, "fp16": 2.0 ** -10}    # the storage's machine epsilon
K = {"fp32": 10, "fp32x": 844, "fp16": 11}    # per-step momentum rounding, in EPS/2 max|s| (see above)
REDUCED = ("fp32", "fp32x", "fp16")

# --- Lees-Edwards Couette: the exact linear profile --------------------------------------------
# Per step the x velocity is perturbed by at most (10 populations with c_x != 0) eps32/2 max|s|,
# |s| <= w_1 3 |u| <= U/12 (|u| <= U/2); the slowest shear mode forgets a perturbation over
# T = 1/(nu k^2) steps, so the steady error is at most T times the per-step one (the worst case,
# with every rounding of the same sign).
nx, ny, nz, erate, tau = 4, 16, 4, 1e-3, 1.0
U = erate * ny
nu = (tau - 0.5) / 3
T = 1.0 / (nu * (2 * np.pi / ny) ** 2)
for prec, np_, grid in [("fp32", 1, "1 1 1"), ("fp32", 2, "1 2 1"), ("fp32", 2, "2 1 1"), ("fp32x", 1, "1 1 1"),
                        ("fp32x", 2, "2 1 1"), ("fp16", 1, "1 1 1"), ("fp16", 2, "2 1 1")]:
    tol_couette = T * K[prec] * EPS[prec] / 2 / 12
    tag = f"couette_{prec}_np{np_}_{grid.replace(' ', '')}"
    run_lammps(a.lmp, a.workdir, HEADER + f"processors {grid}\n" + box(nx, ny, nz) + f"""
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau {tau} precision {prec} vtk 3000 {tag}
fix sh all deform 1 xy erate {erate} remap v
thermo 1000
run 3000
""", tag, np_)
    d = read_vti(f"{a.workdir}/{tag}.3000.vti")
    exact = U * ((np.arange(ny) + 0.5) / ny - 0.5)
    err = np.abs(d["velocity"][..., 0] - exact[None, :, None]).max() / U
    other = np.abs(d["velocity"][..., 1:]).max() / U
    ck.check(err < tol_couette and other < tol_couette,
             f"{tag}: max |u_x - U(y/L - 1/2)| / U = {err:.2e}, |u_y|,|u_z| <= {other:.2e} U "
             f"({prec} bound {tol_couette:.1e})")

# --- shear-wave decay: BGK's dispersion relation, and fp32 against fp64 ----------------------
# The shifted storage keeps the relative precision of the wave as it decays: its amplitude is
# rounded by at most ~eps32 relative per step, so over the fit the decay rates of the two
# precisions agree to ~eps32 sqrt(steps) / (the fit's span of ln amplitude, 3). Storing f itself
# would round relative to w_q instead, ~100x the wave's deviation at the end of the run.
L, every, tau_w, amp0 = 32, 20, 0.8, 1e-3
nu_w, k = (tau_w - 0.5) / 3, 2 * np.pi / L
steps = int(3.0 / (nu_w * k * k))
steps -= steps % every
rates = {}
for prec in ("fp64",) + REDUCED:
    tag = f"wave_{prec}"
    run_lammps(a.lmp, a.workdir, HEADER + box(2, L, 2) + f"""
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau {tau_w} init wave {amp0} 1 precision {prec} vtk {every} {tag}
thermo 0
run {steps}
""", tag)
    y = np.arange(L) + 0.5
    t = np.arange(3 * every, steps + 1, every)
    amp = [2.0 / L * np.sum(read_vti(f"{a.workdir}/{tag}.{s}.vti")["velocity"][0, :, 0, 0] * np.sin(k * y))
           for s in t]
    rates[prec] = -np.polyfit(t, np.log(amp), 1)[0]
theory = nu_w * k * k * (1 + tau_w * (1 - tau_w) * k * k / 3)
for prec in REDUCED:
    d32 = abs(rates[prec] / rates["fp64"] - 1)
    tol_wave = K[prec] * EPS[prec] * np.sqrt(steps) / 3
    # (fp64's own distance from the dispersion relation is below 1e-5: the fit's truncation)
    rel = abs(rates[prec] / theory - 1)
    ck.check(rel < 1e-3 + tol_wave, f"{prec} shear-wave decay rate within {1e-3 + tol_wave:.1e} of the lattice "
             f"dispersion ({rel:.1e})")
    ck.check(d32 < tol_wave, f"{prec} decay rate equals fp64's to {d32:.1e} (bound {tol_wave:.1e})")

# --- decomposition invariance, bit for bit within each precision -------------------------------
# sheared (the tilt flips), forced, from a random field: every rank count and grid must give
# the same bits, since a float halo value travels as a double (exact) and every node's
# arithmetic is the same on any grid; nx = 20: on one rank the rows go through the vector body
# (8 lanes fp32, 16 fp32x) and the tail, split along x through the tail only
nx, ny, nz, steps = 20, 8, 6, 400
fields = {}
for np_, grid in [(1, "1 1 1"), (2, "2 1 1"), (2, "1 2 1"), (2, "1 1 2")]:
    for prec in REDUCED if grid != "1 1 1" else REDUCED + ("fp64",):
        tag = f"dec_{prec}_{grid.replace(' ', '')}"
        run_lammps(a.lmp, a.workdir, HEADER + f"processors {grid}\n" + box(nx, ny, nz) + f"""
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 tau 0.75 force 1e-6 0 -1e-6 init random 0.02 0.02 3 precision {prec} vtk {steps} {tag}
fix sh all deform 1 xy erate 8e-3 remap v flip yes
thermo {steps}
run {steps}
""", tag, np_)
        fields[(prec, grid)] = read_vti(f"{a.workdir}/{tag}.{steps}.vti")
for prec in REDUCED:
    ref = fields[(prec, "1 1 1")]
    for grid in ["2 1 1", "1 2 1", "1 1 2"]:
        d = fields[(prec, grid)]
        same = np.array_equal(d["velocity"], ref["velocity"]) and np.array_equal(d["density"], ref["density"])
        ck.check(same, f"{prec} processors {grid}: velocity and density bitwise equal to 1 rank "
                 f"(max |du| {np.abs(d['velocity'] - ref['velocity']).max():.1e})")
    # the precision really changes the state (else the checks above say nothing about it), by an
    # amount of float rounding: relative to the flow speed, at most 400 steps of K roundings of
    # the populations' deviations (K as above, with 19 populations for fp32's storage)
    u64 = fields[("fp64", "1 1 1")]["velocity"]
    dd = np.abs(ref["velocity"] - u64).max() / np.abs(u64).max()
    bound = 400 * max(19, K[prec]) * EPS[prec]
    ck.check(0 < dd < bound, f"{prec} differs from fp64 by {dd:.1e} of max|u| (> 0, < {bound:.1e})")
dx = np.abs(fields[("fp32x", "1 1 1")]["velocity"] - fields[("fp32", "1 1 1")]["velocity"]).max()
ck.check(dx > 0, f"fp32x differs from fp32 (float arithmetic really used): max |du| {dx:.1e}")
# fp16 is fp32x's arithmetic with a coarser storage: its difference from fp64 is far larger
dh = [np.abs(fields[(p, "1 1 1")]["velocity"] - fields[("fp64", "1 1 1")]["velocity"]).max() for p in ("fp32x", "fp16")]
ck.check(dh[1] > 100 * dh[0], f"fp16 differs from fp64 ({dh[1]:.1e}) by far more than fp32x does ({dh[0]:.1e}): "
         "the half storage is really used")

# --- restart, bit for bit within fp32, fp32x and fp16; another precision refused --------------
nx, ny, nz, N = 8, 10, 4, 150
fix = ("fix fl all bloodlb/fluid dx 1.0 tau 0.9 force 2e-6 0 0 init random 0.01 0.01 5 precision PREC "
       f"vtk {2*N} TAG\n")
deform = "fix sh all deform 1 xy erate 4e-3 remap v\n"
for prec, code in (("fp32", 1.0), ("fp32x", 2.0), ("fp16", 3.0)):
    fp = fix.replace("PREC", prec)
    run_lammps(a.lmp, a.workdir, HEADER + box(nx, ny, nz) + "timestep 1.0\n" + fp.replace("TAG", f"rs_full_{prec}")
               + deform + f"thermo 50\nrun {2*N}\n", f"rs_full_{prec}")
    run_lammps(a.lmp, a.workdir, HEADER + box(nx, ny, nz) + "timestep 1.0\n" + fp.replace("TAG", f"rs_first_{prec}")
               + deform + f"thermo 50\nrun {N}\nwrite_restart half_{prec}.restart\n", f"rs_first_{prec}")
    A = read_vti(f"{a.workdir}/rs_full_{prec}.{2*N}.vti")
    for np_, grid in [(1, "1 1 1"), (2, "1 2 1")]:
        tag = f"rs_second_{prec}_np{np_}"
        run_lammps(a.lmp, a.workdir, f"processors {grid}\nread_restart half_{prec}.restart\ncomm_modify cutoff 1.0\n"
                   + fp.replace(" init random 0.01 0.01 5", "").replace("TAG", tag) + deform
                   + f"thermo 50\nrun {N}\n", tag, np_)
        B = read_vti(f"{a.workdir}/{tag}.{2*N}.vti")
        ck.check(np.array_equal(A["velocity"], B["velocity"]) and np.array_equal(A["density"], B["density"]),
                 f"{prec} {tag}: restarted fields bitwise equal to the uninterrupted run")
    raw = open(os.path.join(a.workdir, f"half_{prec}.restart"), "rb").read()
    at = raw.find(struct.pack("=d", 4.2428e9))
    meta = struct.unpack_from("=8d", raw, at + 40)
    ck.check(meta[7] == code, f"the restart section records precision {prec} (meta {meta[7]})")
run_lammps(a.lmp, a.workdir, HEADER + box(nx, ny, nz) + "timestep 1.0\n"
           + fix.replace("PREC", "fp64").replace("TAG", "rs64") + deform + "run 10\nwrite_restart r64.restart\n", "rs64")
for np_ in (1, 2):
    for f, prec, written in (("half_fp32.restart", "fp64", "fp32"), ("r64.restart", "fp32", "fp64"),
                             ("half_fp32x.restart", "fp32", "fp32x"), ("half_fp32.restart", "fp32x", "fp32"),
                             ("half_fp16.restart", "fp32x", "fp16"), ("half_fp32x.restart", "fp16", "fp32x"),
                             ("r64.restart", "fp16", "fp64")):
        tag = f"bad_{written}_as_{prec}_np{np_}"
        out = run_lammps(a.lmp, a.workdir, f"processors 1 {np_} 1\nread_restart {f}\ncomm_modify cutoff 1.0\n"
                         + fix.replace(" init random 0.01 0.01 5", "").replace("PREC", prec).replace("TAG", tag)
                         + deform + "run 1\n", tag, np_, expect_fail=True, timeout=120)
        err = [l for l in out.splitlines() if l.startswith("ERROR")]
        ck.check(len(err) == 1 and f"written with 'precision {written}'" in err[0] and "Step" not in out,
                 f"{tag}: one ERROR naming the precision, no run: {err[0] if err else out[-300:]!r}")

# a precision that does not exist: one ERROR naming the keyword and every choice, no run
out = run_lammps(a.lmp, a.workdir, HEADER + box(nx, ny, nz) + "timestep 1.0\n"
                 + fix.replace("PREC", "fp8").replace("TAG", "bad_fp8") + "run 1\n", "bad_fp8", expect_fail=True, timeout=120)
err = [l for l in out.splitlines() if l.startswith("ERROR")]
ck.check(len(err) == 1 and "precision" in err[0] and all(p in err[0] for p in ("fp64",) + REDUCED) and "Step" not in out,
         f"precision fp8: one ERROR listing the choices, no run: {err[0] if err else out[-300:]!r}")

# --- coupled particles read the reduced-precision fluid through the sweep's velocity output ------
# A particle pulled through the fluid (two-way: its force spread back), across ranks: fp32,
# fp32x and fp16 give the same bits on 1 rank and on 1x2x1, and the fp64 trajectory to float rounding (the
# flow it sees is a steady Stokes flow of deviations ~1e-4, each rounded to ~eps32 of itself per
# step in fp32, K[fp32x] / K[fp32] times that in fp32x, and to ~eps16 K[fp16] / K[fp32] in fp16)
L, steps = 16, 3000
V = float(L) ** 3
disp = {}
for prec, np_, grid in (("fp64", 1, "1 1 1"), ("fp32", 1, "1 1 1"), ("fp32", 2, "1 2 1"), ("fp32x", 1, "1 1 1"),
                        ("fp32x", 2, "1 2 1"), ("fp16", 1, "1 1 1"), ("fp16", 2, "1 2 1")):
    tag = f"np_{prec}_{grid.replace(' ', '')}"
    out = run_lammps(a.lmp, a.workdir, f"""units lj
atom_style atomic
boundary p p p
processors {grid}
atom_modify map array
region box block 0 {L} 0 {L} 0 {L}
create_box 1 box
create_atoms 1 single 0.37 7.21 7.13
mass 1 1.0
timestep 1.0
comm_modify cutoff 1.0
fix fl all bloodlb/fluid dx 1.0 tau 1.0 force {-2e-3 / V!r} 0 0 precision {prec}
fix np all bloodlb/np fluid fl temp 1e-300 seed 1 radius 0.3 coupling two-way
fix push all addforce 2e-3 0 0
compute d all displace/atom
variable dx equal c_d[1][1]
variable dy equal c_d[1][2]
thermo_style custom step v_dx v_dy f_fl[2]
thermo_modify format float %.17g
thermo {steps}
run {steps}
""", tag, np_)
    th = thermo(out)[0]
    disp[(prec, grid)] = (th["v_dx"][-1], th["v_dy"][-1], th["f_fl[2]"][-1])
d64 = disp[("fp64", "1 1 1")]
for prec in REDUCED:
    d32, d32b = disp[(prec, "1 1 1")], disp[(prec, "1 2 1")]
    # (the displacement; the fluid momentum is a sum over ranks, whose order depends on the grid)
    ck.check(d32[:2] == d32b[:2], f"{prec} two-way particle: 1 rank and 1x2x1 bitwise equal "
             f"(dx {d32[0]!r} vs {d32b[0]!r})")
    rel = abs(d32[0] / d64[0] - 1)
    tol = steps * EPS[prec] * K[prec] / K["fp32"]
    ck.check(d64[0] > 1.0 and rel < tol, f"{prec} particle displacement {d32[0]:.9f} against fp64 "
             f"{d64[0]:.9f}: relative {rel:.1e} < {tol:.1e}")
ck.finish()
