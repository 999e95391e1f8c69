"""BloodLB's Python helpers, in one place for the test drivers, the examples, the tools and the
benchmarks: the LAMMPS launcher with its MPI environment, readers for LAMMPS's screen output
(thermo blocks) and dump files, the pass/fail collector of the test drivers, shared constants.

The tests find this module through the PYTHONPATH that unittest/CMakeLists.txt sets; scripts
that users run directly (examples/*/run.py, bench/*.py, tools/*.py) add this folder with one
sys.path line relative to their own file."""
import argparse
import os
import subprocess
import sys

import numpy as np

TOP = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
# the tools (vti, msd_diffusion, ...) come with this module: whoever can import it can import them
TOOLS = os.path.join(TOP, "tools")
if TOOLS not in sys.path:
    sys.path.append(TOOLS)

# Open MPI refuses to start as root without these (harmless otherwise), and more ranks than
# cores without OVERSUBSCRIBE. Values already set in the environment win.
MPI_ENV = {"OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1"}
OVERSUBSCRIBE = {"OMPI_MCA_rmaps_base_oversubscribe": "1"}

# Hasimoto (1959): a point force in a periodic cube of side L, net force balanced by a uniform
# pressure gradient, has its mobility lowered by HASIMOTO / (6 pi eta L)
HASIMOTO = 2.837297


# the start of the test drivers' lattice-unit inputs, and their box of nx x ny x nz spacings
HEADER = """units lj
atom_style atomic
boundary p p p
comm_modify cutoff 1.0
"""


def grid_input(procs, data="atoms.data"):
    """The start of an input on the processor grid `procs` (e.g. "2 1 1") reading the particles of
    `data`, timestep 1, neighbour checks every step; and the number of ranks it needs."""
    nranks = 1
    for v in procs.split():
        nranks *= int(v)
    return (HEADER.replace("boundary p p p\n", f"boundary p p p\nprocessors {procs}\n")
            + f"read_data {data}\ntimestep 1.0\nneigh_modify every 1 delay 0 check yes\n"), nranks


def box(nx, ny, nz, dx=1.0, tilt=0.0):
    return (f"region box prism 0 {nx*dx} 0 {ny*dx} 0 {nz*dx} {tilt} 0 0\n"
            "create_box 1 box\nmass 1 1.0\n")


def mpi_env(oversubscribe=True, **defaults):
    """os.environ with MPI_ENV (and OVERSUBSCRIBE) and `defaults` filled in where not set. The
    benchmarks pass oversubscribe=False: a timed run must not share cores unnoticed."""
    env = dict(os.environ)
    for k, v in {**MPI_ENV, **(OVERSUBSCRIBE if oversubscribe else {}), **defaults}.items():
        env.setdefault(k, v)
    return env


def lammps_cmd(lmp, args, np_=1, mpirun="mpirun", mpi_args=("--oversubscribe",)):
    """The command line for `lmp args...` on np_ ranks (mpirun only for more than one). A path
    to lmp is made absolute, since the run may start in another folder."""
    lmp = str(lmp)
    cmd = [os.path.abspath(lmp) if os.sep in lmp else lmp] + [str(v) for v in args]
    if np_ > 1:
        cmd = [mpirun, "-np", str(np_)] + list(mpi_args) + cmd
    return cmd


def launch(cmd, cwd=None, timeout=None, env=None):
    """Run a command with the MPI environment; returns the CompletedProcess with stdout and
    stderr together in .stdout (text)."""
    return subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=timeout, env=mpi_env() if env is None else env)


def run_input(lmp, inp, cwd, log="none", np_=1, variables=(), expect_fail=False, timeout=None,
              echo="none", show=False):
    """Run the LAMMPS input file `inp` in `cwd` on np_ ranks, with -var name value... for each
    (name, value...) in `variables`; returns the screen output. A failed run raises
    RuntimeError (after printing the output's tail) unless expect_fail. echo None: LAMMPS's
    default (commands echoed to the log). show: print the command first."""
    args = ["-in", inp, "-log", log] + (["-echo", echo] if echo else [])
    for v in variables:
        args += ["-var"] + [str(x) for x in v]
    cmd = lammps_cmd(lmp, args, np_)
    if show:
        print("running:", " ".join(cmd), flush=True)
    p = launch(cmd, cwd=cwd, timeout=timeout)
    if not expect_fail and p.returncode != 0:
        sys.stdout.write(p.stdout[-4000:])
        raise RuntimeError(f"LAMMPS run of {inp} failed with exit code {p.returncode}")
    return p.stdout


def run_lammps(lmp, workdir, script, name, np_=1, expect_fail=False, timeout=1200):
    """Write `script` to workdir/in.<name>, run it there on np_ ranks (log workdir/log.<name>),
    return the screen output."""
    inp = os.path.join(workdir, f"in.{name}")
    with open(inp, "w") as f:
        f.write(script)
    try:
        return run_input(lmp, inp, workdir, log=os.path.join(workdir, f"log.{name}"), np_=np_,
                         expect_fail=expect_fail, timeout=timeout)
    except RuntimeError:
        raise RuntimeError(f"LAMMPS run '{name}' failed") from None


def thermo(output):
    """All thermo blocks of a LAMMPS screen output or log as a list of dicts of numpy columns."""
    blocks, lines = [], output.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].strip().startswith("Step"):
            cols = lines[i].split()
            rows = []
            i += 1
            while i < len(lines) and not lines[i].startswith("Loop time"):
                parts = lines[i].split()
                if len(parts) == len(cols):
                    try:
                        rows.append([float(v) for v in parts])
                    except ValueError:
                        pass
                i += 1
            arr = np.array(rows)
            blocks.append({c: arr[:, k] for k, c in enumerate(cols)})
        i += 1
    return blocks


def read_dump(path):
    """A LAMMPS text dump whose first column is the atom id: steps (T,) and the other columns
    (T, N, ncols - 1), atoms in id order in every frame."""
    steps, frames = [], []
    with open(path) as f:
        while True:
            line = f.readline()
            if not line:
                break
            if line.startswith("ITEM: TIMESTEP"):
                steps.append(int(f.readline()))
            elif line.startswith("ITEM: NUMBER OF ATOMS"):
                n = int(f.readline())
            elif line.startswith("ITEM: ATOMS"):
                rows = np.array([f.readline().split() for _ in range(n)], dtype=float).reshape(n, -1)
                rows = rows[np.argsort(rows[:, 0])]
                frames.append(rows[:, 1:])
    return np.array(steps), np.array(frames)


def dump_columns(path):
    """The last snapshot of a LAMMPS text dump as a dict of numpy columns, rows in id order."""
    with open(path) as f:
        lines = f.read().splitlines()
    i = max(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    cols = lines[i].split()[2:]
    data = np.array([[float(v) for v in line.split()] for line in lines[i + 1:] if line.strip()])
    data = data[np.argsort(data[:, cols.index("id")])]
    return {c: data[:, k] for k, c in enumerate(cols)}


def winding_number(P, X, T):
    """Winding number of the closed outward-oriented mesh (X, T) around each point of P: 1
    inside, 0 outside (van Oosterom & Strackee solid angles)."""
    a = X[T[:, 0]][None, :, :] - P[:, None, :]
    b = X[T[:, 1]][None, :, :] - P[:, None, :]
    c = X[T[:, 2]][None, :, :] - P[:, None, :]
    la, lb, lc = (np.linalg.norm(v, axis=-1) for v in (a, b, c))
    num = np.sum(a * np.cross(b, c), -1)
    den = la * lb * lc + np.sum(a * b, -1) * lc + np.sum(a * c, -1) * lb + np.sum(b * c, -1) * la
    return (2.0 * np.arctan2(num, den)).sum(axis=1) / (4.0 * np.pi)


def write_atoms_data(path, n, L, seed, title="particles"):
    """n atoms uniform in a cube of side L from a data file, so that atom IDs do not depend on the
    processor grid (create_atoms random numbers them rank by rank)."""
    x = np.random.default_rng(seed).uniform(0, L, size=(n, 3))
    write_particles(path, x, (L, L, L), 0, title)


def write_particles(path, pos, n, tilt=0, title="particles"):
    """A data file (atom_style atomic, one type of mass 1) of the points pos in the box [0, n)
    with the xy tilt."""
    with open(path, "w") as f:
        f.write(f"{title}\n\n{len(pos)} atoms\n1 atom types\n\n0 {n[0]} xlo xhi\n0 {n[1]} ylo yhi\n"
                f"0 {n[2]} zlo zhi\n{tilt} 0 0 xy xz yz\n\nMasses\n\n1 1.0\n\nAtoms # atomic\n\n")
        for i, r in enumerate(pos):
            f.write(f"{i + 1} 1 {r[0]!r} {r[1]!r} {r[2]!r}\n")


def kernel_weights(stencil, s):
    """A reference of the immersed-boundary kernels independent of the package's C++: the first
    node and the weights along one axis at node coordinate s (nodes at integer s), for stencil
    "2" (linear) or "4" (Peskin's 4-point)."""
    if stencil == "2":
        i0 = int(np.floor(s))
        t = s - i0
        return i0, [1 - t, t]
    i0 = int(np.floor(s)) - 1
    out = []
    for i in range(i0, i0 + 4):
        r = abs(s - i)
        out.append((3 - 2 * r + np.sqrt(1 + 4 * r - 4 * r * r)) / 8 if r <= 1 else
                   (5 - 2 * r - np.sqrt(-7 + 12 * r - 4 * r * r)) / 8)
    return i0, out


def sheared_stencil(p, stencil, n, tilt):
    """The nodes of point p's kernel stencil in a periodic box of n nodes (node i at (i + 1/2) dx)
    whose y boundary is sheared by the xy tilt: yields (k, j, w, xs, side), w the kernel weight,
    xs the (x node, weight) pairs that make the node's value (one node inside the box; beyond y
    the image row, x + tilt below and x - tilt above, between two nodes) and side -1 below, +1
    above, 0 inside. An independent reference of the package's halo geometry for the tests."""
    n_off, s_off = int(np.floor(tilt)), tilt - np.floor(tilt)
    s = np.asarray(p) - 0.5
    (ix, wx), (iy, wy), (iz, wz) = (kernel_weights(stencil, v) for v in s)
    for a_, w1 in enumerate(wx):
        for b_, w2 in enumerate(wy):
            for c_, w3 in enumerate(wz):
                i, j, k, w = ix + a_, iy + b_, (iz + c_) % n[2], w1 * w2 * w3
                if 0 <= j < n[1]:
                    yield k, j, w, ((i % n[0], 1.0),), 0
                    continue
                if j < 0:
                    j, at, wa, side = j + n[1], i + n_off, 1 - s_off, -1
                else:
                    j, at, wa, side = j - n[1], i - n_off - 1, s_off, 1
                yield k, j, w, ((at % n[0], wa), ((at + 1) % n[0], 1 - wa)), side


def parse_args(*extra):
    """--lmp and --workdir (created), plus (flag, help) pairs of other required paths; paths are
    made absolute."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--lmp", required=True)
    ap.add_argument("--workdir", required=True)
    for flag, help_ in extra:
        ap.add_argument(flag, required=True, help=help_)
    a = ap.parse_args()
    for k, v in vars(a).items():
        if k == "workdir" or os.path.exists(v):    # (a bare command name stays as given)
            setattr(a, k, os.path.abspath(v))
    os.makedirs(a.workdir, exist_ok=True)
    return a


class Checks:
    """Collects named pass/fail results and prints a closing 'N passed, N failed' line."""

    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, ok, what):
        print(("PASS " if ok else "FAIL ") + what, flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1

    def error(self, lmp, workdir, script, name, expect, np_=1):
        """Run `script`, which must fail; pass if its first ERROR line contains `expect`."""
        out = run_lammps(lmp, workdir, script, name, np_=np_, expect_fail=True)
        err = [line for line in out.splitlines() if line.startswith("ERROR")]
        self.check(bool(err) and expect in err[0],
                   f"{name}: {err[0] if err else 'no ERROR line; output tail: ' + out[-300:]!r}")
        return err[0] if err else None

    def finish(self):
        print(f"{self.passed} passed, {self.failed} failed")
        sys.exit(1 if self.failed or not self.passed else 0)
