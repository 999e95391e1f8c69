"""A spherical capsule in Lees-Edwards shear: the scene, its membrane moduli, the theory it is
compared with, and the reading of its deformation. Used by run.py here and by the test
unittest/cells/test_capsule_shear.py (one place for all of them).

Lattice units (units lj): dx = 1, dt = 1, density 1, viscosity mu = 1/6 (tau = 1). The capsule
is a geodesic sphere (the icosphere of unittest/cells/celltest.py, 10 4^level + 2 vertices) of
radius a, stress-free as built; membrane: bond_style wlc/pow (shear modulus mu0, area modulus
2 mu0 at rest) + angle_style bloodlb/area (local area, k_d), no bending, no global area term; a
volume term holds the volume against the immersed boundary's slow leak (it does not enter the
deformation at first order: a volume-preserving l = 2 shape change does not change V).
"""
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
for p in (os.path.join(ROOT, "python"), os.path.join(ROOT, "unittest", "fluid"),
          os.path.join(ROOT, "unittest", "cells")):
    if p not in sys.path:
        sys.path.insert(0, p)
from bloodlb import HASIMOTO, run_lammps, thermo  # noqa: E402
from celltest import icosphere  # noqa: E402

MU = 1.0 / 6.0    # tau = 1 at dx = dt = 1
X0 = 0.4545       # wlc/pow l0/lmax (the healthy cell's)


def edges(tri):
    e = set()
    for t in tri:
        for p, q in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            e.add((min(p, q), max(p, q)))
    return np.array(sorted(e))


def dihedrals(tri):
    """(i, j, k, l) for each edge j-k: triangles (i, j, k) and (k, j, l), both counter-clockwise
    from outside (dihedral_style bloodlb/bending's order)."""
    third = {}
    for t in tri:
        for r in range(3):
            i, j, k = t[r], t[(r + 1) % 3], t[(r + 2) % 3]
            third[(j, k)] = i    # directed edge j->k of (i, j, k)
    out = []
    for (j, k), i in third.items():
        if j < k:
            out.append((i, j, k, third[(k, j)]))
    return np.array(out)


def five_fold_z(x):
    """The sphere turned so that an icosahedron vertex (a five-fold axis) lies on z, the
    vorticity: the membrane then tank-treads about that axis and its pattern repeats every
    72 degrees (MESH_PERIOD strains)."""
    v = x[0] / np.linalg.norm(x[0])
    ax = np.cross(v, [0.0, 0.0, 1.0])
    s, c = np.linalg.norm(ax), v[2]
    if s < 1e-12:
        return x if c > 0 else -x
    k = ax / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    R = np.eye(3) + s * K + (1 - c) * K @ K
    return x @ R.T


# A tank-treading capsule's membrane turns at gdot/2 (the sphere's rotation rate), so the mesh
# comes back to itself after 2 pi / 5 / (gdot / 2) = 4 pi / 5 strains; D and the inclination
# carry a mesh ripple of that period, which an average over whole periods removes.
MESH_PERIOD = 4.0 * np.pi / 5.0


def write_molecule(path, level, radius):
    """The capsule's molecule file; returns (x, tri) of the rest shape (centred at 0)."""
    x, tri = icosphere(level)
    x = five_fold_z(x) * radius
    e, d = edges(tri), dihedrals(tri)
    with open(path, "w") as f:
        f.write(f"# capsule: level-{level} icosphere, radius {radius}\n\n{len(x)} atoms\n{len(e)} bonds\n"
                f"{len(tri)} angles\n{len(d)} dihedrals\n\nCoords\n\n")
        f.write("".join(f"{n + 1} {p[0]!r} {p[1]!r} {p[2]!r}\n" for n, p in enumerate(x)))
        f.write("\nTypes\n\n" + "".join(f"{n + 1} 1\n" for n in range(len(x))))
        f.write("\nBonds\n\n" + "".join(f"{n + 1} 1 {p + 1} {q + 1}\n" for n, (p, q) in enumerate(e)))
        f.write("\nAngles\n\n" + "".join(f"{n + 1} 1 {t[0] + 1} {t[1] + 1} {t[2] + 1}\n"
                                         for n, t in enumerate(tri)))
        f.write("\nDihedrals\n\n" + "".join(f"{n + 1} 1 {q[0] + 1} {q[1] + 1} {q[2] + 1} {q[3] + 1}\n"
                                            for n, q in enumerate(d)))
    return x, tri


def affine_factor(x, tri):
    """wlc/pow maps mu0 for a regular network of the mean rest edge <l>; a mesh of uneven edges
    has the affine shear modulus mu0 (<l>/l_A)^2, l_A the edge of equilateral triangles of the
    same total area (doc/bond_wlc_pow.rst, tools/network_shear_modulus.py)."""
    e = edges(tri)
    l = np.linalg.norm(x[e[:, 0]] - x[e[:, 1]], axis=1)
    area = 0.5 * np.linalg.norm(np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]),
                                axis=1).sum()
    l_a = np.sqrt(4.0 * area / (np.sqrt(3.0) * len(tri)))
    return (l.mean() / l_a) ** 2


def bbr_deformation(ca, ks_over_gs):
    """Barthes-Biesel & Rallison (1981), first order in Ca = mu gdot a / G_s, any viscosity
    ratio: D = (5/4) Ca (2 + nu_s) / (1 + nu_s), nu_s = (K_s - G_s) / (K_s + G_s) the surface
    Poisson ratio; equivalently D = (5/8) Ca (3 + G_s / K_s)."""
    return 0.625 * ca * (3.0 + 1.0 / ks_over_gs)


def drop_mobility(lam):
    """The surface velocity of a spherical drop of viscosity ratio lam (radius 1, outer viscosity
    1) on l = 2 fields, in the basis (Y n, grad_s Y) of Y = n.E.n: S (2 x 2, columns the load
    Y n and grad_s Y of the membrane on the fluid) and the load-free velocity in the strain flow
    E.x (Lamb's solution inside and outside, velocity continuous, traction jump = load). At
    lam = 1 S is the single layer's a/(35 mu) [[4, 6], [1, 5]] and the load-free velocity the
    strain flow's (2, 1)."""
    d = 38 * lam ** 2 + 89 * lam + 48    # (2 lam + 3)(19 lam + 16)
    S = np.array([[10 * (lam + 1), 6 * (3 * lam + 2)], [3 * lam + 2, 13 * lam + 12]]) / d
    return S, np.array([10.0, 5.0]) / (2 * lam + 3)


def linear_response(ca, ks_over_gs, lam=1.0):
    """(D, inclination in degrees) of the linear membrane dynamics with the rotation kept: in the
    frame turning with the vorticity the strain rotates at gdot, and the l = 2 displacement,
    normal a (n.A.n) and tangential a (1 - nn) B n, moves with the surface velocity of the
    drop of viscosity ratio lam under its elastic load (drop_mobility). At lam = 1 that is the
    Stokes single layer, S[Y n] = a/(35 mu) (4 Y n + grad Y), S[grad Y] = a/(35 mu) (6 Y n +
    5 grad Y), which also follows from two exact results (a rigid sphere's traction 5 mu E.n;
    Taylor's lambda = 1 drop, D = 35/32 Ca). Its steady state is Barthes-Biesel & Rallison's D
    at first order for any lam, and its phase lag the O(Ca) inclination deficit (115.7 degrees
    x Ca for K_s = 3 G_s at lam = 1)."""
    g, e = 1.0 / ca, 0.5    # G_s / (mu a) in units of gdot; strain rate amplitude gdot / 2
    k = ks_over_gs * g
    M = np.array([[-4 * k / 35, 6 * k / 35 - 12 * g / 35], [12 * k / 35, -18 * k / 35 - 20 * g / 35]])
    force = np.array([1.0, 1.0])
    if lam != 1.0:
        # M = C S_1 Q (C: velocity coefficients to (dA/dt, dB/dt), Q: the elastic load of (A, B));
        # the drop replaces S_1 by S_lam and the strain flow's surface velocity by the drop's
        C = np.diag([1.0, 2.0])
        S1, u1 = drop_mobility(1.0)
        Sl, ul = drop_mobility(lam)
        M = C @ Sl @ np.linalg.inv(S1) @ np.linalg.inv(C) @ M
        force = force * ul[0] / u1[0]
    amp = np.linalg.solve(1j * np.eye(2) - M, force) * 1j * e
    return abs(amp[0]), np.degrees(np.angle(amp[0])) / 2


def parameters(a, ca, re, level=3, ks_over_gs=3.0):
    """Shear rate and membrane coefficients for capsule radius a (dx), capillary number Ca =
    mu gdot a / G_s, Reynolds number Re = gdot a^2 / nu, area/shear modulus ratio K_s/G_s."""
    x, tri = icosphere(level)
    fac = affine_factor(x * a, tri)
    gdot = re * (MU / 1.0) / a ** 2
    gs = MU * gdot * a / ca
    mu0 = gs / fac
    # K_s = 2 G_s + k_d: the bond network's dilatation modulus is 2 mu0 at zero rest force
    # (doc/bond_wlc_pow.rst), and the uneven edges' affine factor multiplies it as it does the
    # shear modulus (both are sums of k_i l_i^2 per area); the local area term adds k_d exactly
    kd = (ks_over_gs - 2.0) * gs
    return dict(a=a, ca=ca, re=re, level=level, gdot=gdot, gs=gs, ks=ks_over_gs * gs, mu0=mu0,
                kd=kd, factor=fac, nv=len(x))


def scene(p, box, strains, every=50, extra="", ibm="", lam=1.0):
    """LAMMPS input (lattice units) for the capsule at the box centre, sheared for `strains`;
    thermo: step, strain, D, inclination (shape volume), volume, area, omega_z. `ibm`: more
    keywords of fix bloodlb/ibm (e.g. "every 5" (thermo then every multiple of it) or
    "stencil 4"); `lam`: the interior's viscosity over the exterior's (fix bloodlb/contrast)."""
    L = box
    steps = int(round(strains / p["gdot"]))
    steps -= steps % every
    kv = 4.0 * p["ks"] / p["a"]    # doubles the isotropic stiffness; zero at first order in D
    return f"""units lj
atom_style bloodlb/membrane
boundary p p p
processors 1 * *
region box prism 0 {L} 0 {L} 0 {L} 0 0 0
create_box 1 box bond/types 1 angle/types 1 dihedral/types 1 extra/bond/per/atom 10 &
  extra/angle/per/atom 10 extra/dihedral/per/atom 24 extra/special/per/atom 60
molecule cap capsule{p['level']}.mol
create_atoms 0 single {L / 2} {L / 2} {L / 2} mol cap 1 remap yes units box
mass 1 1.0
special_bonds lj/coul 0 1 1
comm_modify cutoff {max(3.0, 4.0 * p['a'] / 2 ** p['level'])}
atom_modify sort 0 0.0
bond_style wlc/pow
bond_coeff 1 mu0 {p['mu0']!r} kBT 1.0 x0 {X0} m 2
angle_style bloodlb/area
angle_coeff 1 kd {p['kd']!r}
dihedral_style zero
dihedral_coeff *
fix cell all bloodlb/cell kv {kv!r}
{extra}
timestep 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {MU!r} density 1.0 init couette
fix ibm all bloodlb/ibm fluid fl {ibm}
fix shear all deform 1 xy erate {p['gdot']!r} remap v
{f"fix ct all bloodlb/contrast fluid fl lambda {lam!r}" if lam != 1.0 else ""}
compute c all bloodlb/cell shape volume
variable strain equal step*{p['gdot']!r}
thermo_style custom step v_strain c_c[1][15] c_c[1][16] c_c[1][18] c_c[1][17] c_c[1][9]
thermo_modify format float %.10g
thermo {every}
run {steps}
"""


def run(lmp, workdir, p, box, strains, name, every=50, timeout=1200, ibm="", lam=1.0):
    os.makedirs(workdir, exist_ok=True)
    write_molecule(os.path.join(workdir, f"capsule{p['level']}.mol"), p["level"], p["a"])
    out = run_lammps(lmp, workdir, scene(p, box, strains, every, ibm=ibm, lam=lam), name, timeout=timeout)
    t = thermo(out)[-1]
    return dict(strain=t["v_strain"], D=t["c_c[1][15]"], theta=t["c_c[1][16]"],
                volume=t["c_c[1][18]"], area=t["c_c[1][17]"], omega=t["c_c[1][9]"], out=out,
                loop=loop_times(out))


def loop_times(out):
    """(loop seconds per step, bond+angle+dihedral seconds per step, CPU seconds per step) of the
    last run in a LAMMPS output: the Loop time line, the Bond row of the timing breakdown and the
    "% CPU use" line (the CPU time is the loop time times the ranks times that share, which on a
    shared machine is what the run itself used)."""
    loop = bond = steps = None
    share = 1.0
    for line in out.splitlines():
        if line.startswith("Loop time of"):
            w = line.split()
            loop, nproc, steps = float(w[3]), int(w[5]), float(w[8])
        elif line.startswith("Bond ") and "|" in line:
            bond = float(line.split("|")[2])
        elif "% CPU use with" in line:
            share = float(line.split("%")[0]) / 100.0
    if loop is None or not steps:
        return None
    return loop / steps, (bond or 0.0) / steps, loop * nproc * share / steps


def steady(series, periods=1):
    """Mean of D and theta over the last `periods` mesh periods, and as a check that the run
    is steady, the change of D over the last period at the same mesh phase (its end against
    one period earlier), relative to the mean."""
    s, d, th = series["strain"], series["D"], series["theta"]
    sel = s >= s[-1] - periods * MESH_PERIOD
    drift = (d[-1] - np.interp(s[-1] - MESH_PERIOD, s, d)) / d[sel].mean()
    return dict(D=d[sel].mean(), theta=th[sel].mean(), drift=drift)


def hasimoto_velocity(force, ah, box):
    """Terminal velocity of a sphere of radius ah pulled by `force` through a periodic cube of
    side `box` whose net force is balanced by a uniform pressure gradient (Hasimoto 1959)."""
    x = ah / box
    return force / (6 * np.pi * MU * ah) * (1 - HASIMOTO * x + 4.19 * x ** 3 - 27.4 * x ** 6)


def hydrodynamic_radius(lmp, workdir, p, box, steps=1000, force=2.0e-4, ibm=""):
    """The capsule's hydrodynamic radius in the lattice: pulled through the resting periodic
    fluid by `force` spread over its vertices (fix addforce), the fluid's net force balanced by
    a uniform body force, its steady centre velocity inverted through hasimoto_velocity. `ibm`:
    more keywords of fix bloodlb/ibm (e.g. "stencil 4")."""
    os.makedirs(workdir, exist_ok=True)
    write_molecule(os.path.join(workdir, f"capsule{p['level']}.mol"), p["level"], p["a"])
    s = scene(p, box, 1.0).split("timestep")[0] + f"""timestep 1.0
fix fl all bloodlb/fluid dx 1.0 viscosity {MU!r} density 1.0 force {-force / box ** 3!r} 0 0
fix ibm all bloodlb/ibm fluid fl {ibm}
fix push all addforce {force / p['nv']!r} 0 0
compute c all bloodlb/cell
thermo_style custom step c_c[1][4]
thermo_modify format float %.12g
thermo 100
run {steps}
"""
    u = thermo(run_lammps(lmp, workdir, s, "drag"))[-1]["c_c[1][4]"][-1]
    lo, hi = 0.5 * p["a"], 2.0 * p["a"]    # the mobility falls monotonically with the radius here
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if hasimoto_velocity(force, mid, box) > u else (lo, mid)
    return 0.5 * (lo + hi), u


def affine_moduli(lmp, workdir, p, eps=1.0e-3):
    """The membrane's area and shear moduli on this mesh, measured without fluid: the energy of
    two small affine deformations of the rest sphere (both exact l <= 2 fields of linear
    membrane elasticity, so no fit): a dilation x -> (1 + e) x, E = 2 A K e^2, and a traceless
    strain x -> x + e (x, -y, 0), E = (4 A / 15) (K/2 + 3 G) e^2, A the mesh's area.
    Returns (K, G). Affine: the network's nodes are not relaxed, which can only lower G."""
    os.makedirs(workdir, exist_ok=True)
    x, tri = write_molecule(os.path.join(workdir, f"capsule{p['level']}.mol"), p["level"], p["a"])
    area = 0.5 * np.linalg.norm(np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]]),
                                axis=1).sum()
    box = 8 * p["a"]
    c = box / 2
    base = scene(p, box, 1.0).split("timestep")[0].replace(f"kv {4.0 * p['ks'] / p['a']!r}", "kv 0")
    e = {}
    for mode, (vx, vy, vz) in (("rest", ("0", "0", "0")), ("dil", (f"{eps}*(x-{c})", f"{eps}*(y-{c})", f"{eps}*(z-{c})")),
                               ("dev", (f"{eps}*(x-{c})", f"-{eps}*(y-{c})", "0"))):
        s = base + (f"variable dx atom {vx}\nvariable dy atom {vy}\nvariable dz atom {vz}\n"
                    "displace_atoms all move v_dx v_dy v_dz\nthermo_style custom step pe\n"
                    "thermo_modify norm no format float %.17g\nrun 0\n")
        e[mode] = thermo(run_lammps(lmp, workdir, s, f"moduli_{mode}"))[-1]["PotEng"][0]
    K = (e["dil"] - e["rest"]) / (2 * area * eps ** 2)
    G = ((e["dev"] - e["rest"]) / (4 * area / 15 * eps ** 2) - K / 2) / 3
    return K, G
