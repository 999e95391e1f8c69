"""make demo's rerun (examples/blood_shear/run.py): a finished demo is reprinted without running
LAMMPS again while nothing changed, and started over (saying why) when the binary or the scene
changed: a LAMMPS binary with another modification time, another --strains. A short demo (1.2
strains, 200 NPs, 1 rank) of the demo's scene."""
import os
import shutil
import subprocess
import sys
import time

import bloodlb
from bloodlb import Checks

a = bloodlb.parse_args(("--rbc-mesh", "the mesh tool"))
c = Checks()
run = os.path.join(bloodlb.TOP, "examples", "blood_shear", "run.py")
out = os.path.join(a.workdir, "demo")
shutil.rmtree(out, ignore_errors=True)
lmp = os.path.join(a.workdir, "lmp")
shutil.copy2(a.lmp, lmp)


def demo(strains="1.2"):
    p = subprocess.run([sys.executable, run, "--lmp", lmp, "--rbc-mesh", a.rbc_mesh, "--np", "1", "--strains", strains,
                        "--skip", "0.1", "--nps", "200", "--g21-strain", "0.2", "--out", out],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(p.stdout[-800:])
    rows = [os.path.join(out, d) for d in os.listdir(out)] if os.path.isdir(out) else []
    logs = sorted(f for d in rows if os.path.isdir(d) for f in os.listdir(d) if f.startswith("log."))
    return p, logs


p1, logs1 = demo()
c.check(p1.returncode == 0 and len(logs1) == 1 and "D_yy/D_B" in p1.stdout, f"first demo runs (logs {logs1})")
p2, logs2 = demo()
c.check(p2.returncode == 0 and logs2 == logs1 and "starting over" not in p2.stdout and "D_yy/D_B" in p2.stdout,
        "unchanged rerun: reprinted, no new LAMMPS run")
t = time.time() + 5
os.utime(lmp, (t, t))            # a rebuilt binary
p3, logs3 = demo()
c.check(p3.returncode == 0 and "starting over" in p3.stdout and "lmp (size or modification time)" in p3.stdout,
        f"changed binary: the demo says so and starts over ({[ln for ln in p3.stdout.splitlines() if 'starting' in ln]})")
c.check(len(logs3) == 1, f"the old run's folder was replaced (logs {logs3})")
p4, _ = demo("1.3")
c.check(p4.returncode == 0 and "starting over" in p4.stdout and "setting" in p4.stdout,
        "another --strains: started over, naming the setting")
c.finish()
