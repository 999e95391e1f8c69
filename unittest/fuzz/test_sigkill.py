"""A run killed with SIGKILL in the middle continues from its last restart file as if it had
never stopped. Fluid with a body force and Lees-Edwards shear (the box flips at steps 125 and 375),
two-way coupled Brownian particles and compute msd/nonaffine: the run writes `restart 100 r.*`
and is killed once r.300 exists; read_restart of the newest complete file at or before step 300
and `run 400 upto` must give the uninterrupted run's positions, non-affine displacements and fluid at step 400 (to
round-off of the tilt, which fix deform recomputes from the restarted run's first step)."""
import os
import signal
import subprocess
import time

import numpy as np

from lbtest import Checks, read_vti, run_lammps, write_atoms_data  # noqa: E402

from mbtest import parse_args  # noqa: E402

a = parse_args()
ck = Checks()
w = a.workdir
L, N_NP, END = 8, 20, 400
write_atoms_data(os.path.join(w, "data.kill"), N_NP, L, seed=11)


def script(tag, steps, head=None, restart_every=0):
    s = head or "units lj\natom_style atomic\nboundary p p p\nread_data data.kill\n"
    return s + f"""timestep 1.0
neighbor 0.5 bin
neigh_modify every 1 delay 0 check yes
comm_modify cutoff 1.0
fix fl all bloodlb/fluid dx 1.0 tau 0.9 force 2e-6 0 0 init random 0.01 0.01 5 vtk {END} {tag}
fix shear all deform 1 xy erate 4e-3 remap v
fix np all bloodlb/np fluid fl temp 1e-5 seed 2024 radius 0.3 coupling two-way
compute msd all msd/nonaffine
dump p all custom {END} pos.{tag} id x y z c_msd[1] c_msd[2] c_msd[3]
dump_modify p format float %.17g sort id
thermo 100
""" + (f"restart {restart_every} r.*\n" if restart_every else "") + f"run {steps}\n"


def last_snapshot(path):
    lines = open(path).read().splitlines()
    starts = [i for i, l in enumerate(lines) if l.startswith("ITEM: TIMESTEP")]
    k = starts[-1]
    step = int(lines[k + 1])
    box = next(i for i in range(k, len(lines)) if lines[i].startswith("ITEM: BOX BOUNDS"))
    xy = float(lines[box + 1].split()[2])
    first = next(i for i in range(k, len(lines)) if lines[i].startswith("ITEM: ATOMS")) + 1
    return step, xy, np.array([[float(v) for v in l.split()] for l in lines[first:first + N_NP]])


run_lammps(a.lmp, w, script("full", END), "full")

# the run to kill: far longer than it will be allowed to go
for f in os.listdir(w):
    if f.startswith("r."):
        os.remove(os.path.join(w, f))
inp = os.path.join(w, "in.killed")
with open(inp, "w") as f:
    f.write(script("killed", 10**7, restart_every=100))
p = subprocess.Popen([a.lmp, "-in", inp, "-log", os.path.join(w, "log.killed"), "-echo", "none"], cwd=w,
                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
t0 = time.time()
while not os.path.exists(os.path.join(w, "r.300")) and p.poll() is None and time.time() - t0 < 300:
    time.sleep(0.01)
p.send_signal(signal.SIGKILL)
p.wait()
ck.check(p.returncode == -signal.SIGKILL, f"the run was killed in the middle (exit {p.returncode})")
steps = sorted(int(f[2:]) for f in os.listdir(w) if f.startswith("r.") and f[2:].isdigit())
ck.check(steps[:3] == [100, 200, 300], f"restart files written before the kill: steps {steps}")
# the newest may be incomplete; a slow poll may let the run pass step END, so resume from the
# newest complete file at least 100 steps before END
start = max(s for s in steps[:-1] if s <= END - 100)
out = run_lammps(a.lmp, w, script("resumed", f"{END} upto", head=f"read_restart r.{start}\n"), "resumed")
ck.check("Resetting global fix info from restart file" in out, f"state read from r.{start}")

sf, xy, F = last_snapshot(os.path.join(w, "pos.full"))
sr, _, R = last_snapshot(os.path.join(w, "pos.resumed"))
ck.check(sf == sr == END, f"both runs reach step {END} ({sf}, {sr})")
# Stored positions are wrapped only when LAMMPS reneighbours, and the resumed run reneighbours at
# other steps (at its setup, then when its own displacement check fires), so an atom may sit one
# periodic image away: remove whole box vectors (0,0,L), (xy,L,0) and (L,0,0), in that order.
d = R[:, 1:4] - F[:, 1:4]
n = np.round(d[:, 2] / L)
d[:, 2] -= n * L
n = np.round(d[:, 1] / L)
d[:, 1] -= n * L
d[:, 0] -= n * xy
d[:, 0] = (d[:, 0] + L / 2) % L - L / 2    # and a flip may be taken at another step
dpos = np.abs(d).max()
dmsd = np.abs(R[:, 4:] - F[:, 4:]).max() / np.abs(F[:, 4:]).max()
ck.check((R[:, 0] == F[:, 0]).all() and dpos < 1e-12 * L,
         f"positions at step {END} equal the uninterrupted run's (max difference {dpos:.2e})")
ck.check(dmsd < 1e-12, f"non-affine displacements equal (max relative difference {dmsd:.2e})")
A, B = read_vti(os.path.join(w, f"full.{END}.vti")), read_vti(os.path.join(w, f"resumed.{END}.vti"))
du = np.abs(A["velocity"] - B["velocity"]).max() / np.abs(A["velocity"]).max()
dr = np.abs(A["density"] - B["density"]).max()
ck.check(du < 1e-12 and dr < 1e-12, f"fluid at step {END} equal (du {du:.1e}, drho {dr:.1e})")
# the shear must have mattered: particles moved by more than the tolerance many times over
moved = np.abs(F[:, 4]).max()
ck.check(moved > 1e-3, f"non-affine x displacement reached {moved:.3g} (the test can see motion)")
ck.finish()
