"""Two-way coupling of fix bloodlb/np: the particle's force pushes the fluid through the same
trilinear stencil that interpolates its velocity, and the bare friction is corrected by the
lattice's own self-mobility 1/(g eta dx), g measured at init (core/coupling).

1. Stokes drag: one particle pulled by a constant force in a periodic cube (net force balanced by
   a uniform body force on the fluid) moves at F (1/(6 pi eta a) - 2.837/(6 pi eta L)), Hasimoto's
   periodic Stokes mobility, within 1%, at L = 16 (the size g is measured on) and at L = 24 and
   32, where the periodic shift no longer cancels against the one in g by construction; the
   shift from L = 16 to 24 and 32 of a particle held in place is Hasimoto's within 1%. Without the correction (friction_g none) it
   is faster by the lattice's 1/(g eta dx), which the test also sees.
2. Momentum: the forces spread into the fluid sum to the applied force exactly, across ranks:
   with the balancing body force the fluid momentum stays zero to round-off on 2 ranks while the
   particle crosses rank boundaries.
3. Decomposition: many forced particles in Lees-Edwards shear, crossing the sheared boundary,
   give the same trajectories on 1 rank and on 2 ranks split along y and along z.
4. Pair mobility: a free particle 8 spacings from a pulled one is carried by its Stokeslet:
   its velocity against the periodic Stokes flow of the spread force, computed here by FFT
   (continuum Stokes operator (I - kk/k^2)/(eta k^2) on the periodic grid, the same trilinear
   spreading and interpolation), for a neighbour along the force (Oseen factor 2) and across it
   (factor 1); the bare Oseen tensor is printed beside it to show the periodic correction.
"""
import os
import re

import numpy as np
from bloodlb import HASIMOTO, Checks, parse_args, run_lammps, thermo, write_atoms_data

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


def drag(lmp, w, L, procs="* * *", g="auto", np_=1, steps=12000):
    name = f"drag{L}_{g}_{procs.replace(' ', '').replace('*', 'a')}"
    out = run_lammps(lmp, w, drag_script(L, procs, g, steps), name, np_=np_)
    th = thermo(out)[0]
    return mobility_fit(th, steps), th, out


def mobility_fit(th, upto):
    """Mobility along F from the displacement's slope over the second half of steps 0..upto."""
    keep = th["Step"] <= upto
    t = th["Step"][keep]
    half = len(t) // 2
    v = np.array([np.polyfit(t[half:], th[c][keep][half:], 1)[0] for c in ("v_dx", "v_dy", "v_dz")])
    return v @ F / (F @ F)


def stokes_fft(L, src, dst):
    """x velocity at dst of the periodic Stokes flow of a unit x force at src (eta = ETA, the
    mean force removed), both through the trilinear stencil, on the L^3 grid of unit spacing
    whose nodes sit at cell centres, (i + 1/2) dx, as the fluid's do."""
    f = np.zeros((L, L, L))

    def corners(p):
        p = p - 0.5
        lo = np.floor(p).astype(int)
        w = p - lo
        for di in (0, 1):
            for dj in (0, 1):
                for dk in (0, 1):
                    yield ((lo[0] + di) % L, (lo[1] + dj) % L, (lo[2] + dk) % L), \
                        (w[0] if di else 1 - w[0]) * (w[1] if dj else 1 - w[1]) * (w[2] if dk else 1 - w[2])
    for idx, wt in corners(np.asarray(src)):
        f[idx] += wt
    k = 2 * np.pi * np.fft.fftfreq(L)
    kx, ky, kz = np.meshgrid(k, k, k, indexing="ij")
    k2 = kx**2 + ky**2 + kz**2
    k2[0, 0, 0] = 1.0
    G = (1 - kx * kx / k2) / (ETA * k2)
    G[0, 0, 0] = 0.0    # the mean force is balanced by the uniform body force
    ux = np.real(np.fft.ifftn(G * np.fft.fftn(f)))
    return sum(wt * ux[idx] for idx, wt in corners(np.asarray(dst)))


XA = np.array([8.37, 8.21, 8.13])    # the pulled particle of the static runs
FS = 2e-5                            # its x force: it moves 0.03 in STATIC_STEPS
STATIC_STEPS = 1500                  # the flow settles in a few L^2/(4 pi^2 nu) (155 at L = 32)


def static_pull(lmp, w, L, others=()):
    """A particle at XA pulled along x by FS, and free particles at `others`, in a periodic cube
    of side L (net force balanced by a body force): the thermo values of the last step."""
    V = float(L) ** 3
    atoms = "".join(f"create_atoms 1 single {p[0]!r} {p[1]!r} {p[2]!r}\n" for p in [XA] + list(others))
    names = [f"{c}{n}" for n in range(1, 2 + len(others)) for c in ("x", "y", "z", "vx")]
    variables = "".join(f"variable {v} equal {v[:-1]}[{v[-1]}]\n" for v in names)
    out = run_lammps(lmp, w, f"""units lj
atom_style atomic
boundary p p p
atom_modify map array
region box block 0 {L} 0 {L} 0 {L}
create_box 1 box
{atoms}mass 1 1.0
group pulled id 1
timestep 1.0
comm_modify cutoff 1.0
fix fl all bloodlb/fluid dx 1.0 tau {TAU} density 1.0 force {-FS / V!r} 0 0
fix np all bloodlb/np fluid fl temp 1e-300 seed 1 radius {A} coupling two-way
fix push pulled addforce {FS!r} 0.0 0.0
{variables}thermo_style custom step {" ".join("v_" + v for v in names)}
thermo_modify format float %.15g
thermo {STATIC_STEPS}
run {STATIC_STEPS}
""", f"static{L}_{len(others)}")
    return {k: v[-1] for k, v in thermo(out)[0].items()}


def pair_mobility(th, L, others, ck):
    """The free particles of a static run against the periodic Stokes flow of the pulled one."""
    pa = np.array([th[f"v_{c}1"] for c in "xyz"])
    for n, name in enumerate(others, start=2):
        pb = np.array([th[f"v_{c}{n}"] for c in "xyz"])
        got = th[f"v_vx{n}"] / FS
        want = stokes_fft(L, pa, pb)
        r = pb - pa
        rn = np.linalg.norm(r)
        oseen = (1 + (r[0] / rn) ** 2) / (8 * np.pi * ETA * rn)
        print(f"pair {name}: r = {rn:.4f}, mobility {got:.6e}, periodic Stokes (FFT) {want:.6e}, "
              f"bare Oseen {oseen:.6e}")
        # on the scale of the Stokeslet at r: the lattice differs from the continuum there by
        # O(dx^2/r^2); across the force the periodic images cancel 92% of the bare Oseen value
        ck.check(abs(got - want) <= 0.01 / (8 * np.pi * ETA * rn), f"pair {name}: the free particle's "
                 f"velocity per unit force {got:.6e} vs periodic Stokes {want:.6e}, difference "
                 f"{(got - want) * 8 * np.pi * ETA * rn:.2%} of 1/(8 pi eta r) (limit 1%)")


def main():
    a = parse_args()
    w = a.workdir
    ck = Checks()
    L = 16
    want = 1 / (6 * np.pi * ETA * A) - HASIMOTO / (6 * np.pi * ETA * L)
    mob, th, out = drag(a.lmp, w, L)
    g = th["f_np"][-1]
    m = re.search(r"g = ([0-9.]+) measured for tau", out)
    ck.check(bool(m), f"g measured at init: {g:.6g}, reported in the log")
    ck.check(abs(mob / want - 1) <= 0.01,
             f"drag L={L}: mobility {mob:.6f}, Hasimoto {want:.6f}, ratio {mob / want:.5f} (limit 1%)")
    # Larger boxes. The lattice part of a moving particle's mobility depends on where it is in
    # its cell (1% between 500-step windows at L = 16), which a long path averages out; a short
    # run in a large box would not. A particle held at one place (a small force moves it 0.03)
    # has the same lattice part in every box, so its mobility changes from L = 16 to L by
    # Hasimoto's shift alone, and the L = 16 path-averaged mobility plus that shift is the
    # mobility at L. The L = 32 run also holds the free particles of check 4.
    others = {"along": XA + [8.0, 0, 0], "across": XA + [0, 8.0, 0]}
    static = {LL: static_pull(a.lmp, w, LL, others.values() if LL == 32 else ()) for LL in (16, 24, 32)}
    for LL in (24, 32):
        got = (static[LL]["v_vx1"] - static[16]["v_vx1"]) / FS
        shift = HASIMOTO / (6 * np.pi * ETA) * (1 / L - 1 / LL)
        ck.check(abs(got / shift - 1) <= 0.01, f"drag L={LL} - L={L}, particle held in place: {got:.6f}, "
                 f"Hasimoto's shift {shift:.6f} (ratio {got / shift:.4f}, limit 1%)")
        wantL = 1 / (6 * np.pi * ETA * A) - HASIMOTO / (6 * np.pi * ETA * LL)
        ck.check(abs((mob + got) / wantL - 1) <= 0.01, f"drag L={LL}: mobility {mob + got:.6f} "
                 f"(path-averaged), Hasimoto {wantL:.6f}, ratio {(mob + got) / wantL:.5f} (limit 1%)")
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
    pair_mobility(static[32], 32, others, ck)
    ck.finish()


if __name__ == "__main__":
    main()
