"""dump bloodlb/vtp against the dump custom of the same atoms at the same steps, for two
613-vertex cells from the mesh tool (membrane styles on, one cell across the x, the sheared y
and the z boundary of a box under fix deform remap v), on 1 and 2 ranks: the XML parses
(xml.etree), the counts are the atoms and angles, the points are the unwrapped positions, the
velocities those of the unwrapped atoms (stored vx + iy d(xy)/dt), forces, cell and atom IDs
equal, bit for bit in ASCII (%.17g) and in the raw appended binary (decoded from the offsets and
UInt64 block sizes, as a VTK reader does); the triangles close each cell (every edge twice,
once each way), and their volume from the written points equals compute bloodlb/cell's. The
.pvd lists every file with its time. Also logs the compute's cost per vertex (not asserted)."""
import os
import re
import subprocess
import xml.etree.ElementTree as ET

import numpy as np

from celltest import Checks, parse_args, run_lammps, thermo  # noqa: E402
from mbtest import cell_input, read_dump  # noqa: E402

a = parse_args(mesh_tool=True)
ck = Checks()
subprocess.run([a.rbc_mesh, "--mesh", "spread", "--nv", "613", "--out", f"{a.workdir}/rbc613.mol"],
               check=True, stdout=subprocess.PIPE)
ERATE, HALF, DT, EVERY, STEPS = 1e-3, 10.0, 0.25, 10, 20
NV = 613


def script(name):
    s = cell_input("rbc613.mol", tilt=3.0, center=(0.2, 9.3, 9.9), rot=(30, 1, 0, 1), half=HALF)
    s = s.replace("units box\n", "units box\ncreate_atoms 0 single -5 -4 3 mol rbc 99 rotate 70 0 0 1 "
                  "remap yes units box\n", 1)
    s += (f"displace_atoms all random 0.05 0.05 0.05 7 units box\nvelocity all create 1e-3 5 loop geom\n"
          f"fix nve all nve\nfix shear all deform 1 xy erate {ERATE} remap v\ntimestep {DT}\n"
          "compute c all bloodlb/cell\n"
          f"dump va all bloodlb/vtp {EVERY} {name}_a.*.vtp format ascii\n"
          f"dump vb all bloodlb/vtp {EVERY} {name}_b.*.vtp\n"
          f"dump ref all custom {EVERY} {name}.*.dump id mol xu yu zu vx vy vz fx fy fz ix iy iz\n"
          "dump_modify ref sort id format float %.17g\n"
          f"thermo_style custom step c_c[1][18] c_c[2][18] {' '.join(f'c_c[1][{j}]' for j in range(1, 19))}\n"
          "thermo_modify format float %.17g\n"
          f"thermo {EVERY}\nrun {STEPS}\n")
    return s


def parse_vtp(path):
    """(xml root, {array name: numpy values}) of a .vtp, ASCII or raw appended."""
    raw = open(path, "rb").read()
    k = raw.find(b"<AppendedData")
    if k < 0:
        root = ET.fromstring(raw)
        arrays = {d.get("Name"): np.array(d.text.split(), dtype=float if d.get("type") == "Float64" else np.int64)
                  for d in root.iter("DataArray")}
        return root, arrays
    root = ET.fromstring(raw[:k] + b"</VTKFile>")    # the XML part
    app = ET.fromstring(raw[k:raw.find(b"_", k)] + b"</AppendedData>")
    assert app.get("encoding") == "raw"
    base = raw.find(b"_", k) + 1
    order = "<" if root.get("byte_order") == "LittleEndian" else ">"
    assert root.get("header_type") == "UInt64"
    arrays = {}
    for d in root.iter("DataArray"):
        if d.get("format") != "appended":
            arrays[d.get("Name")] = np.array(d.text.split(), dtype=float)
            continue
        p = base + int(d.get("offset"))
        n = int(np.frombuffer(raw[p:p + 8], dtype=order + "u8")[0])
        dt = (order + "f8") if d.get("type") == "Float64" else (order + "i8")
        arrays[d.get("Name")] = np.frombuffer(raw[p + 8:p + 8 + n], dtype=dt)
    return root, arrays


runs = {}
for nproc in (1, 2):
    name = f"np{nproc}"
    s = script(name)
    if nproc == 2:
        s = s.replace("boundary p p p", "boundary p p p\nprocessors 2 1 1")
    out = run_lammps(a.lmp, a.workdir, s, name, np_=nproc)
    t = thermo(out)[0]
    runs[nproc] = t
    for step in range(0, STEPS + 1, EVERY):
        ref = read_dump(f"{a.workdir}/{name}.{step}.dump")
        n = len(ref["id"])
        ra, A = parse_vtp(f"{a.workdir}/{name}_a.{step}.vtp")
        rb, B = parse_vtp(f"{a.workdir}/{name}_b.{step}.vtp")
        piece = ra.find("PolyData/Piece")
        ck.check(ra.get("type") == "PolyData" and int(piece.get("NumberOfPoints")) == n == 2 * NV
                 and int(piece.get("NumberOfPolys")) == 2 * (2 * NV - 4)
                 and rb.find("PolyData/Piece").attrib == piece.attrib,
                 f"{name} step {step}: PolyData, {n} points, {piece.get('NumberOfPolys')} triangles")
        shift = ERATE * 2 * HALF    # d(xy)/dt
        want = {"Points": np.stack([ref["xu"], ref["yu"], ref["zu"]], 1),
                "velocity": np.stack([ref["vx"] + ref["iy"] * shift, ref["vy"], ref["vz"]], 1),
                "force": np.stack([ref["fx"], ref["fy"], ref["fz"]], 1),
                "cell": ref["mol"], "id": ref["id"]}
        bad = [k for k, v in want.items() if k != "velocity" and not np.array_equal(A[k].reshape(v.shape), v)]
        # the shift is fix deform's (tilt_stop - tilt_start) / delt, equal to erate Ly to round-off
        dvel = np.abs(A["velocity"].reshape(-1, 3) - want["velocity"]).max()
        ck.check(not bad and dvel < 1e-15 and np.any(ref["iy"] != 0),
                 f"{name} step {step}: ASCII points, force, cell, id equal the dump custom bit for "
                 f"bit{' (differ: ' + ', '.join(bad) + ')' if bad else ''}, velocity to {dvel:.0e} "
                 f"(with {int(np.sum(ref['iy'] != 0))} atoms in another y image)")
        same = all(np.array_equal(A[k], B[k]) for k in A)
        ck.check(same and set(A) == set(B), f"{name} step {step}: binary appended decodes to the ASCII values")
        conn = A["connectivity"].reshape(-1, 3)
        ok = np.array_equal(A["offsets"], 3 * np.arange(1, len(conn) + 1))
        edges = {}
        for tr in conn:
            for i in range(3):
                e = (tr[i], tr[(i + 1) % 3])
                edges[e] = edges.get(e, 0) + 1
        closed = all(c == 1 and edges.get((e[1], e[0])) == 1 for e, c in edges.items())
        x = A["Points"].reshape(-1, 3)
        cell = A["cell"]
        vols = []
        for m in (1, 2):
            tm = conn[cell[conn[:, 0]] == m]
            p = x[tm] - x[cell == m].mean(0)
            vols.append(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6)
        row = list(t["Step"]).index(step)
        cv = [t["c_c[1][18]"][row], t["c_c[2][18]"][row]]
        dv = max(abs(vols[i] / cv[i] - 1) for i in range(2))
        ck.check(ok and closed and bool(np.all(cell[conn] == cell[conn[:, :1]])),
                 f"{name} step {step}: triangles closed and oriented, each within one cell")
        ck.check(dv < 1e-12 and min(vols) > 80,
                 f"{name} step {step}: volumes from the file {vols[0]:.6f} {vols[1]:.6f} um^3 = compute's "
                 f"to {dv:.1e}")
    pvd = ET.parse(f"{a.workdir}/{name}_a.pvd").getroot()
    ds = [(float(d.get("timestep")), d.get("file")) for d in pvd.iter("DataSet")]
    ck.check(ds == [(st * DT, f"{name}_a.{st}.vtp") for st in range(0, STEPS + 1, EVERY)],
             f"{name}: {name}_a.pvd lists {[f for _, f in ds]} with their times")

# the compute during the sheared run: 1 and 2 ranks agree (trajectories part at round-off)
dev = max(np.abs(runs[2][f"c_c[1][{j}]"] - runs[1][f"c_c[1][{j}]"]).max() /
          max(np.abs(runs[1][f"c_c[1][{j}]"]).max(), 1e-3) for j in range(1, 19))
ck.check(dev < 1e-9, f"cell 1 under shear, every column at steps 0-{STEPS}: 2 ranks vs 1 to {dev:.1e}")

# cost: the compute evaluated every step through thermo against thermo without it, in LAMMPS's
# own timer (Output section); membrane force sections for comparison. Logged, not asserted.
STEPS_COST = 2000


def sections(out):
    return {m.group(1): float(m.group(2)) for m in
            re.finditer(r"^(\w+)\s*\|\s*[\d.e+-]+\s*\|\s*([\d.e+-]+)\s*\|", out, re.M)}


base = cell_input("rbc613.mol", center=(0.2, 0.3, 0.1), half=HALF) + \
    f"compute c all bloodlb/cell\nfix nve all nve\ntimestep {DT}\nthermo 1\n"
tm = {}
for case, ts in (("with", "step c_c[1][15]"), ("without", "step")):
    o = run_lammps(a.lmp, a.workdir, base + f"thermo_style custom {ts}\nrun {STEPS_COST}\n", f"cost_{case}")
    tm[case] = sections(o)
ns = (tm["with"]["Output"] - tm["without"]["Output"]) / (STEPS_COST * NV) * 1e9
mem = (tm["with"]["Bond"] + tm["with"]["Modify"]) / (STEPS_COST * NV) * 1e9
print(f"COST compute bloodlb/cell: {ns:.0f} ns per vertex per evaluation (613-vertex cell, 1 rank); "
      f"membrane forces (Bond + Modify sections) {mem:.0f} ns per vertex per step")
ck.finish()
