"""Table runner (tools/blood_table.py) on two tiny rows: a phi = 0 row (NPs alone in the sheared
fluid) run uninterrupted, and again killed with SIGKILL (the runner and LAMMPS) after its first
restart file and rerun: the rerun continues from the restart (two LAMMPS segments) and gives
the uninterrupted run's tensor; a finished row is skipped on a third run. At phi = 0 the
non-affine D of one-way tracers in the affine shear is D_B: every component within 4 error bars
of the identity. A phi = 0.1 row (5 packed cells, 0.2 strain) runs on 2 ranks. The CSV has its columns,
the paper's values of the rows run, and the repository's copy of the public table equals the
reference set's (when that is beside the repository)."""
import csv
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time

import bloodlb
from bloodlb import Checks

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool"))
_c = Checks()


class _C:
    """check(what, ok, detail) over Checks.check(ok, what)."""
    def check(self, what, ok, detail=""):
        _c.check(bool(ok), f"{what}" + (f" ({detail})" if detail != "" else ""))


c = _C()
runner = os.path.join(bloodlb.TOP, "tools", "blood_table.py")
sys.path.insert(0, os.path.join(bloodlb.TOP, "tools"))
import blood_table as bt  # noqa: E402
import bloodlb_plan as bpl  # noqa: E402

ROW0 = ["--row", "1000,0", "--setting", "tiny", "--strains", "1.0", "--skip", "0.2", "--nps", "1000",
        "--np", "1", "--no-chart", "--progress-every", "0.5"]


def cmd(out, extra):
    return [sys.executable, runner, "--lmp", a.lmp, "--rbc-mesh", a.rbc_mesh, "--out", out] + extra


def table(out):
    with open(os.path.join(out, "table.csv")) as f:
        return list(csv.DictReader(f))


def result(out, row):
    with open(os.path.join(out, row, "result.json")) as f:
        return json.load(f)


name0 = bt.row_name(bt.parse_row("1000,0")) + "_tiny"
A, B = os.path.join(a.workdir, "A"), os.path.join(a.workdir, "B")
for d in (A, B):
    shutil.rmtree(d, ignore_errors=True)

# uninterrupted
p = subprocess.run(cmd(A, ROW0), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
print(p.stdout[-1500:])
c.check("uninterrupted phi = 0 run succeeds", p.returncode == 0, f"exit {p.returncode}")
rA = result(A, name0)
c.check("uninterrupted run is one LAMMPS segment", rA["segments"] == 1, rA["segments"])

# killed after its first restart file, then rerun
proc = subprocess.Popen(cmd(B, ROW0), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                        start_new_session=True)
rowdir, killed_at = os.path.join(B, name0), None
t0 = time.time()
while proc.poll() is None and time.time() - t0 < 300:
    rs = bt.restarts(rowdir) if os.path.isdir(rowdir) else []
    if len(rs) >= 2:              # the older one complete; LAMMPS is past it (frames to cut back)
        killed_at = rs[0][0]
        os.killpg(proc.pid, signal.SIGKILL)
        break
    time.sleep(0.005)
proc.wait()
c.check("the runner was killed mid-row (a restart file, no result yet)",
        killed_at is not None and not os.path.exists(os.path.join(rowdir, "result.json")), killed_at)
p = subprocess.run(cmd(B, ROW0), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
print(p.stdout[-1500:])
c.check("rerun after the kill succeeds", p.returncode == 0, f"exit {p.returncode}")
c.check("the rerun printed progress lines with an ETA", "ETA" in p.stdout)
rB = result(B, name0)
seg1 = [f for f in sorted(os.listdir(rowdir)) if f.startswith("log.")][-1]
first = bloodlb.thermo(open(os.path.join(rowdir, seg1)).read())[0]["Step"][0]
c.check("the last segment started past step 0, from a restart", first > 0, first)
c.check("frames: the resumed dump has the uninterrupted run's count", rB["frames"] == rA["frames"],
        (rB["frames"], rA["frames"]))
dev = max(abs(x - y) / e for x, y, e in zip(rA["D"] + rA["err"], rB["D"] + rB["err"], rA["err"] * 2))
c.check("resumed D and errors equal the uninterrupted run's (to 1e-6 of an error bar)", dev < 1e-6, f"{dev:.3g}")
logs = len([f for f in os.listdir(rowdir) if f.startswith("log.")])
p = subprocess.run(cmd(B, ROW0), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
c.check("a third run skips the finished row (no new LAMMPS log)",
        p.returncode == 0 and len([f for f in os.listdir(rowdir) if f.startswith("log.")]) == logs)

# physics at phi = 0: D = D_B I
z = [(rA["D"][j] - (1.0 if j < 3 else 0.0)) / rA["err"][j] for j in range(6)]
c.check("phi = 0: D_ij / D_B = identity within 4 error bars", max(map(abs, z)) < 4.0,
        " ".join(f"{v:+.2f}" for v in z))
c.check("phi = 0: error bars below 10% of D_B (a test that can fail)", max(rA["err"][:3]) < 0.1, rA["err"][:3])

# a phi > 0 row on 2 ranks
p = subprocess.run(cmd(A, ["--row", "1000,0.1", "--setting", "tiny", "--strains", "0.2", "--skip", "0.02",
                           "--np", "2"]), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
print(p.stdout[-1500:])
c.check("phi = 0.1 row runs", p.returncode == 0, f"exit {p.returncode}")
rows = table(A)
r3 = rows[0] if rows else {}
c.check("CSV has the runner's columns", rows and list(r3.keys()) == bt.COLUMNS)
import bloodlb_pack as bpk  # noqa: E402
d3 = os.path.join(A, bt.row_name(bt.parse_row("1000,0.1")) + "_tiny")
X, topo = bpk.read_molecule(os.path.join(d3, "rbc.mol"))
v_mesh = bpk.mesh_volume(X - X.mean(axis=0), topo["angles"][:, 1:])
V = (33 * 0.5) ** 3
n3 = int(float(r3.get("N_RBC", 0)))
c.check("phi = 0.1 row: the cell count is the whole number nearest phi V_box / V_mesh",
        n3 > 0 and abs(n3 * v_mesh / V - 0.1) <= 0.5 * v_mesh / V, (n3, 0.1 * V / v_mesh))
c.check("phi = 0.1 row: finite D and errors", r3 and all(
    math.isfinite(float(r3[k])) for k in r3 if k.startswith(("D", "err_"))))
png = os.path.exists(os.path.join(A, "table.png"))
c.check("chart written", png)

# the paper's columns against the paper's table (the reference set when present, else the copy)
ref = os.path.join(bloodlb.TOP, "..", "shared", "reference", "paper-diffusion-table-public.csv")
paper = bpl.paper_table(ref) if os.path.exists(ref) else bpl.paper_table()
for out, gdot, phi in ((A, 1000.0, 0.1), (B, 1000.0, 0.0)):
    rr = [r for r in table(out) if float(r["gamma_dot_per_s"]) == gdot and float(r["phi"]) == phi]
    pr = [r for r in paper if r["gamma_dot_per_s"] == gdot and r["phi"] == phi][0]
    ok = len(rr) == 1 and all(float(rr[0][f"paper_D{k}_over_DB"]) == pr[f"D{k}_over_DB"] for k in ("xx", "yy", "zz", "xy"))
    c.check(f"CSV paper columns of {gdot:g}/s, phi = {phi:g} are the paper's", ok)
if os.path.exists(ref):
    c.check("repository copy of the public table equals the reference set's", bpl.paper_table() == paper)

# bad rows name the argument
p = subprocess.run(cmd(A, ["--row", "1000,0.7"]), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
c.check("bad --row is refused, naming it", p.returncode != 0 and "--row" in p.stdout, p.stdout[-200:])
for n in ("0", "1"):
    p = subprocess.run(cmd(os.path.join(a.workdir, "N"), ["--row", "1000,0.1", "--setting", "tiny", "--nps", n]),
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    c.check(f"--nps {n} is refused with one line naming it (no traceback)", p.returncode != 0
            and "--nps must be at least 2" in p.stdout and "Traceback" not in p.stdout, p.stdout[-300:])

# a finished row run by another binary: the table runner keeps it and says so (stamp.json)
lmp2 = os.path.join(a.workdir, "lmp_copy")
shutil.copy2(a.lmp, lmp2)
p = subprocess.run(cmd(B, ROW0) + ["--lmp", lmp2], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
c.check("another binary: the finished row is kept, with a note naming the binary",
        p.returncode == 0 and "note:" in p.stdout and "lmp_copy" in p.stdout
        and len([f for f in os.listdir(rowdir) if f.startswith("log.")]) == logs, p.stdout[-400:])
_c.finish()
