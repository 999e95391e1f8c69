"""Corrupted restart data of the package's styles other than the fluid (unittest/fluid/
test_restart.py covers that one): the coefficients of bond wlc/pow, angle bloodlb/area and
dihedral bloodlb/bending and the global section of compute msd/nonaffine's store. A flipped
byte in the values, or in the marker that ends them, is one ERROR naming the style, on 1 and 2
ranks; the untouched file reads back and runs."""
import os
import struct

from mbtest import Checks, cell_input, make_mesh, parse_args, run_lammps  # noqa: E402

a = parse_args()
ck = Checks()
w = a.workdir
mol, _ = make_mesh(a, n=2)
run_lammps(a.lmp, w, cell_input(mol) + "run 2\nwrite_restart cell.restart\n", "write_cell")
run_lammps(a.lmp, w, """units lj
atom_style atomic
region box block 0 4 0 4 0 4
create_box 1 box
create_atoms 1 random 20 7 NULL
mass 1 1.0
velocity all create 1.0 5
fix nve all nve
compute msd all msd/nonaffine
run 10
write_restart msd.restart
""", "write_msd")

# (what, file, marker of the section, offset of the byte to flip from the marker, style text)
MARK = {"bond": 4.2431e9, "angle": 4.2432e9, "dihedral": 4.2433e9, "msd": 4.2429e9}
cases = [("bond", "cell.restart", -8 * 3 - 2, "Bond wlc/pow: checksum mismatch"),
         ("angle", "cell.restart", -5, "Angle bloodlb/area: checksum mismatch"),
         ("dihedral", "cell.restart", -1, "Dihedral bloodlb/bending: checksum mismatch"),
         ("bond_marker", "cell.restart", 2, "Bond wlc/pow: the coefficients in the restart file are not"),
         ("msd", "msd.restart", 8 * 5 + 3, "checksum mismatch in the restart section"),
         ("msd_marker", "msd.restart", 1, "the restart section is not this style's state")]
READ_CELL = "read_restart {f}\nrun 1\n"
READ_MSD = "read_restart {f}\ncompute msd all msd/nonaffine\nfix nve all nve\nrun 1\n"
for name, f, off, expect in cases:
    raw = open(os.path.join(w, f), "rb").read()
    at = raw.find(struct.pack("=d", MARK[name.split("_")[0]]))
    ck.check(at > 0, f"{name}: marker found at byte {at}")
    bad = bytearray(raw)
    bad[at + off] ^= 0x04
    open(os.path.join(w, f"bad_{name}.restart"), "wb").write(bytes(bad))
    script = (READ_MSD if f == "msd.restart" else READ_CELL).format(f=f"bad_{name}.restart")
    for np_ in (1, 2):
        out = run_lammps(a.lmp, w, script, f"read_{name}_np{np_}", np_=np_, expect_fail=True)
        err = [l for l in out.splitlines() if l.startswith("ERROR")]
        ck.check(len(err) == 1 and expect in err[0] and "Step" not in out,
                 f"{name} on {np_} rank(s): {err[0] if err else out[-300:]!r}")
for f, script in [("cell.restart", READ_CELL), ("msd.restart", READ_MSD)]:
    out = run_lammps(a.lmp, w, script.format(f=f), f"read_ok_{f}", np_=2)
    ck.check("ERROR" not in out and "Loop time" in out, f"untouched {f} reads back and runs on 2 ranks")
ck.finish()
