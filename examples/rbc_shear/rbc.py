"""One red blood cell in Lees-Edwards shear: the scene, its lattice parameters, and the reading
of its motion (tumbling or tank-treading, the membrane's frequency). Used by run.py here and by
the test unittest/cells/test_rbc_shear.py (one place for both).

Units micro (um, us, pg). The cell is the mesh tool's healthy biconcave cell (spread mesh,
build/rbc_mesh --mesh spread), with the paper's membrane (potentials/rbc_healthy.micro: G = mu0
= 6.3 uN/m, k_c = 2.4e-19 J, the area and volume constants) in plasma of 1.2 cP. The lattice
parameters come from the scene planner (python/bloodlb_plan.py): the shear rate, viscosity and
moduli are the physical ones, so Ca_G = mu gdot a2 / G is the physical capillary number (a2 =
2.9 um, the paper's), and the fluid's density is raised to reach the lattice Reynolds number
Re_p = rho gdot a2^2 / mu that sets the time step.

Motion. The unwrapped vertex positions are read every `every` steps. In the shear (xy) plane
the cell's inclination theta comes from the vertices' second moments, and in the frame turning
with theta each vertex's elliptic phase phi = atan2(y'/b, x'/a) (a, b the in-plane semi-axes):
for the membrane field of a tank-treading ellipsoid (Keller & Skalak 1982), u' = nu (-(a/b) y',
(b/a) x'), phi advances uniformly at the rate nu, and a membrane marker goes once round the cell
in 2 pi / nu: the tank-treading frequency is f = |nu| / (2 pi). nu is the median over the
vertices well away from the cell's axis in the shear plane of the slope of their unwrapped phase.
A cell tumbles when theta (unwrapped, period 180 degrees) turns through 180 degrees or more
(its mean rate then from whole half-turns, 'halfturn_over_gdot');
it tank-treads when theta stays within a band and the membrane goes round.

Keller-Skalak (and Roscoe 1967) kinematics: a fixed-shape ellipsoid whose membrane moves with
that field and whose inclination is steady is torque-free only if
    |nu| = gdot (a^2 sin^2 theta + b^2 cos^2 theta) / (2 a b),
whatever the inner viscosity and the membrane's elasticity (they set theta, not this relation);
rbc.ks_rate gives it. For a cell whose inclination and shape oscillate (swinging), the same
torque balance with theta not steady gives |nu| = (a^2 + b^2)/(2ab) [dtheta/dt + gdot/2 (1 -
e cos 2 theta)], e = (a^2 - b^2)/(a^2 + b^2); analyse() averages it over the frames (a, b, theta
of each frame) as 'ks_over_gdot', the frequency the measured one is compared with.
"""
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
if os.path.join(ROOT, "python") not in sys.path:
    sys.path.insert(0, os.path.join(ROOT, "python"))
import bloodlb_plan as bpl  # noqa: E402
from bloodlb import read_dump, run_input, thermo  # noqa: E402

MU = 1.2                          # plasma viscosity (cP = units micro)
G_HEALTHY = 6.3e-3                # shear modulus (units micro)
MEMBRANE = dict(mu0=6.3e-3, kd=6.3e-3, kc=2.4e-4, ka=0.3087, kv=0.315, temp=310.0)


def ca_g(gdot):
    """The paper's capillary number Ca_G = mu gdot a2 / G for the healthy cell, gdot in 1/s."""
    return MU * gdot * 1e-6 * bpl.A2 / G_HEALTHY


def make_mesh(rbc_mesh, workdir, nv=162, seed=1):
    os.makedirs(workdir, exist_ok=True)
    mol = os.path.join(workdir, f"rbc{nv}.mol" if seed == 1 else f"rbc{nv}_s{seed}.mol")
    if not os.path.exists(mol):
        subprocess.run([rbc_mesh, "--mesh", "spread", "--nv", str(nv), "--seed", str(seed), "--out", mol],
                       check=True, stdout=subprocess.PIPE)
    return mol


def parameters(gdot, strains, nodes=(24, 20, 16), dx=0.8, re_p=0.1, nv=162, every_strain=0.05, box_um=None):
    """Lattice and LAMMPS values for shear rate gdot (1/s), `strains` strains, a box of `nodes`
    lattice spacings dx (um): the planner's row at phi = 0 (the one cell is placed here).
    box_um: the box's lengths in um instead (whole lattice spacings, nearest), so that a finer
    lattice resolves the same scene rather than a smaller box."""
    if box_um is not None:
        nodes = tuple(int(round(L / dx)) for L in box_um)
    p = bpl.plan(gdot, 0.0, box=nodes, box_unit="dx", dx=dx, vertices=nv, re_p=re_p, strains=strains,
                 n_np=0)
    lm = p["lammps"]
    every = max(1, int(round(every_strain * p["steps_per_strain"])))
    steps = int(np.ceil(lm["steps"] / every)) * every
    return dict(gdot=gdot, ca=ca_g(gdot), nodes=nodes, dx=lm["dx"], dt=lm["dt"], rho=lm["density"],
                erate=lm["erate"], steps=steps, every=every, strains=strains, re_p=re_p, nv=nv,
                steps_per_strain=p["steps_per_strain"])


def run(lmp, workdir, mol, p, theta0="reference", lam=5.0, name="rbc", np_=1, vtk=None, timeout=None, drag="none",
        stencil="2", ibm_every=1):
    """Run the scene; returns the thermo columns and the dump's frames. vtk = (N, prefix) writes
    the fluid's .vti and the membrane's .vtp every N steps. drag, stencil, ibm_every: fix
    bloodlb/ibm's keywords drag (none: the vertices move with the fluid; auto: friction coupling,
    doc/fix_bloodlb_ibm.rst), stencil (the IB kernel) and every (the membrane update interval K)."""
    os.makedirs(workdir, exist_ok=True)
    inp = os.path.join(HERE, "in.rbc_shear")
    var = dict(mol=os.path.abspath(mol), nx=p["nodes"][0], ny=p["nodes"][1], nz=p["nodes"][2],
               dx=repr(p["dx"]), dt=repr(p["dt"]), visc=MU, rho=repr(p["rho"]), erate=repr(p["erate"]),
               steps=p["steps"], every=p["every"], dump=f"dump.{name}", theta0=theta0, lam=lam,
               vtk=(f"vtk {vtk[0]} {vtk[1]}" if vtk else ""), drag=drag, stencil=stencil,
               ibm_every=ibm_every, **MEMBRANE)
    log = os.path.join(workdir, f"log.{name}")
    script = inp
    if vtk:    # the membrane's VTK beside the fluid's: one more dump, in a copy of the input
        script = os.path.join(workdir, f"in.{name}")
        with open(inp) as f, open(script, "w") as g:
            g.write(f.read().replace("run             ${steps}",
                                     f"dump            mem all bloodlb/vtp {vtk[0]} {vtk[1]}.*.vtp\n"
                                     "run             ${steps}"))
    run_input(lmp, script, workdir, log=log, np_=np_, variables=list(var.items()), timeout=timeout)
    return load(workdir, name)


def load(workdir, name="rbc"):
    """The thermo columns and the dump's frames of a run made by `run`."""
    with open(os.path.join(workdir, f"log.{name}")) as f:
        t = thermo(f.read())[-1]
    steps, X = read_dump(os.path.join(workdir, f"dump.{name}"))
    return dict(thermo=t, steps=steps, X=X, log=os.path.join(workdir, f"log.{name}"))


def ks_rate(a, b, theta_deg, gdot):
    """Keller-Skalak's membrane rate |nu| of a fixed-shape, steadily inclined ellipsoid of in-plane
    semi-axes a >= b at inclination theta (module docstring)."""
    t = np.radians(theta_deg)
    return gdot * (a ** 2 * np.sin(t) ** 2 + b ** 2 * np.cos(t) ** 2) / (2 * a * b)


def jeffery_rate(a, b, gdot):
    """Mean rotation rate of a rigid ellipsoid tumbling in the shear plane (Jeffery 1922):
    period 2 pi (a/b + b/a) / gdot."""
    return gdot / (a / b + b / a)


def analyse(r, p, skip=0.3):
    """Regime and rates from a run (module docstring). skip: the fraction of the run dropped as
    the start-up transient. Rates in 1/us and normalised by gdot (erate, 1/us)."""
    gd = p["erate"]
    t = r["steps"] * p["dt"]
    X = r["X"]
    c = X.mean(axis=1)
    R = X - c[:, None, :]
    sxx = (R[:, :, 0] ** 2).mean(1)
    syy = (R[:, :, 1] ** 2).mean(1)
    sxy = (R[:, :, 0] * R[:, :, 1]).mean(1)
    th = 0.5 * np.arctan2(2 * sxy, sxx - syy)          # (-pi/2, pi/2]
    th_u = np.unwrap(2 * th) / 2                        # period pi
    tr = np.sqrt(((sxx - syy) / 2) ** 2 + sxy ** 2)
    l1, l2 = (sxx + syy) / 2 + tr, (sxx + syy) / 2 - tr
    ab = np.sqrt(l1 / l2)                               # a / b of the vertices' in-plane moments
    cs, sn = np.cos(th_u), np.sin(th_u)    # the unwrapped angle: the frame never flips
    xp = cs[:, None] * R[:, :, 0] + sn[:, None] * R[:, :, 1]
    yp = -sn[:, None] * R[:, :, 0] + cs[:, None] * R[:, :, 1]
    phi = np.unwrap(np.arctan2(yp * ab[:, None], xp), axis=0)
    rho = np.sqrt(xp ** 2 / (2 * l1[:, None]) + yp ** 2 / (2 * l2[:, None]))
    sel = t >= t[0] + skip * (t[-1] - t[0])
    ts = t[sel]
    far = rho[sel].mean(0) > 0.6                        # vertices well away from the cell's axis
    slopes = np.polyfit(ts - ts[0], phi[sel][:, far], 1)[0]
    nu = float(np.median(slopes))
    turn = float(np.degrees(th_u[sel].max() - th_u[sel].min()))
    # Keller-Skalak's torque balance at every frame, theta not steady (a swinging cell):
    # |nu| = (a^2 + b^2) / (2 a b) [dtheta/dt + gdot/2 (1 - e cos 2 theta)], e = (a^2 - b^2) / (a^2 + b^2)
    e = (ab ** 2 - 1) / (ab ** 2 + 1)
    ks_now = (ab ** 2 + 1) / (2 * ab) * (np.gradient(th_u, t) + 0.5 * gd * (1 - e * np.cos(2 * th_u)))
    ks_mean = float(np.trapz(ks_now[sel], ts) / (ts[-1] - ts[0]))
    body = float(np.polyfit(ts - ts[0], th_u[sel], 1)[0])
    # a tumbling body's mean rate over whole half-turns: the times at which theta (falling) passes
    # -90, -270, ... degrees (long axis along the gradient), n half-turns between the first and
    # the last; a window that is not a whole number of turns would weight the slow phase unevenly
    k = np.floor((th_u + np.pi / 2) / np.pi)
    cross = t[1:][np.diff(k) < 0]
    halfturn = float(-(len(cross) - 1) * np.pi / (cross[-1] - cross[0])) if len(cross) >= 2 else float("nan")
    T = r["thermo"]
    # the compute's equivalent ellipsoid (shape volume): in-plane L, B and inclination
    strain_t = T["v_strain"]
    tsel = strain_t >= strain_t[0] + skip * (strain_t[-1] - strain_t[0])
    return dict(nu=nu, f_over_gdot=abs(nu) / (2 * np.pi * gd), ks_over_gdot=ks_mean / (2 * np.pi * gd), turn=turn, body=body,
                body_over_gdot=body / gd, halfturn_over_gdot=halfturn / gd, theta_mean=float((np.degrees(th_u[sel].mean()) + 90.0) % 180.0 - 90.0),
                theta_range=turn, ab=float(ab[sel].mean()), nfar=int(far.sum()),
                omega_over_gdot=float(T["c_c[1][9]"][tsel].mean() / gd),
                a1=float(T["c_c[1][10]"][tsel].mean()), a2=float(T["c_c[1][11]"][tsel].mean()),
                a3=float(T["c_c[1][12]"][tsel].mean()),
                dV=float(T["c_c[1][18]"][-1] / T["c_c[1][18]"][0] - 1))
