"""Every bad argument of bond wlc/pow, angle bloodlb/area, dihedral bloodlb/bending and
fix bloodlb/cell ends the run with a LAMMPS ERROR line naming it; so do a missing reference
(an atom style without x0), a mesh with inward-facing triangles, and a bond stretched beyond
l_max (on 1 and 2 ranks: one ERROR from every rank at once, not error->one)."""
import os

from mbtest import Checks, cell_input, make_mesh, parse_args, run_lammps

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4)
BASE = cell_input(mol)
B = "bond_coeff 1 "
cases = [
    ("bond_short", B + "mu0 6.3e-3\n", "expected 'bond_coeff N mu0 G temp T"),
    ("bond_mu0_text", B + "mu0 abc temp 310\n", "Bond wlc/pow: 'mu0' expects a positive number, got 'abc'"),
    ("bond_mu0_negative", B + "mu0 -1 temp 310\n", "Bond wlc/pow: 'mu0' expects a positive number, got '-1'"),
    ("bond_temp_zero", B + "mu0 6.3e-3 temp 0\n", "Bond wlc/pow: 'temp' expects a positive number, got '0'"),
    ("bond_kBT_text", B + "mu0 6.3e-3 kBT warm\n", "Bond wlc/pow: 'kBT' expects a positive number, got 'warm'"),
    ("bond_x0_above_1", B + "mu0 6.3e-3 temp 310 x0 1.2\n", "Bond wlc/pow: 'x0' expects a number in (0, 1) (l0/l_max), got '1.2'"),
    ("bond_m_1", B + "mu0 6.3e-3 temp 310 m 1\n", "Bond wlc/pow: 'm' expects a number > 1, got '1'"),
    ("bond_l0_negative", B + "mu0 6.3e-3 temp 310 l0 -0.5\n", "Bond wlc/pow: 'l0' expects a positive number, got '-0.5'"),
    ("bond_no_value", B + "mu0 6.3e-3 temp 310 x0\n", "Bond wlc/pow: 'x0' expects 1 value, got nothing"),
    ("bond_unknown", B + "mu0 6.3e-3 temp 310 colour red\n", "Bond wlc/pow: unknown keyword 'colour'"),
    ("bond_no_mu0", B + "temp 310 x0 0.4 m 2\n", "Bond wlc/pow: missing 'mu0'"),
    ("bond_no_temp", B + "mu0 6.3e-3 x0 0.4 m 2\n", "Bond wlc/pow: missing 'temp' or 'kBT'"),
    ("angle_short", "angle_coeff 1 kd\n", "expected 'angle_coeff N kd K [A0 A]'"),
    ("angle_kd_text", "angle_coeff 1 kd x\n", "Angle bloodlb/area: 'kd' expects a number >= 0, got 'x'"),
    ("angle_kd_negative", "angle_coeff 1 kd -2\n", "Angle bloodlb/area: 'kd' expects a number >= 0, got '-2'"),
    ("angle_A0_zero", "angle_coeff 1 kd 1 A0 0\n", "Angle bloodlb/area: 'A0' expects a positive number, got '0'"),
    ("angle_no_kd", "angle_coeff 1 A0 1\n", "Angle bloodlb/area: missing 'kd'"),
    ("angle_unknown", "angle_coeff 1 kd 1 area 3\n", "Angle bloodlb/area: unknown keyword 'area'"),
    ("dihedral_short", "dihedral_coeff 1 kc\n", "expected 'dihedral_coeff N kc K [theta0 DEG|sphere|reference] [law cos|tan]'"),
    ("dihedral_law", "dihedral_coeff 1 kc 1e-4 law harmonic\n", "Dihedral bloodlb/bending: 'law' expects cos or tan, got 'harmonic'"),
    ("dihedral_kc_text", "dihedral_coeff 1 kc q\n", "Dihedral bloodlb/bending: 'kc' expects a number >= 0, got 'q'"),
    ("dihedral_kc_negative", "dihedral_coeff 1 kc -1e-4\n", "Dihedral bloodlb/bending: 'kc' expects a number >= 0, got '-1e-4'"),
    ("dihedral_theta0_range", "dihedral_coeff 1 kc 1e-4 theta0 200\n", "'theta0' expects a number in (-180, 180] (degrees, sphere or reference), got '200'"),
    ("dihedral_unknown", "dihedral_coeff 1 kb 1\n", "Dihedral bloodlb/bending: unknown keyword 'kb'"),
    ("dihedral_no_kc", "dihedral_coeff 1 theta0 10\n", "Dihedral bloodlb/bending: missing 'kc'"),
    ("fix_no_args", "fix c2 all bloodlb/cell\n", "expected 'fix ID group bloodlb/cell ka K_A kv K_V'"),
    ("fix_ka_negative", "fix c2 all bloodlb/cell ka -1 kv 1\n", "Fix bloodlb/cell: 'ka' expects a number >= 0, got '-1'"),
    ("fix_kv_text", "fix c2 all bloodlb/cell ka 1 kv big\n", "Fix bloodlb/cell: 'kv' expects a number >= 0, got 'big'"),
    ("fix_no_value", "fix c2 all bloodlb/cell ka 1 kv\n", "Fix bloodlb/cell: 'kv' expects 1 value, got nothing"),
    ("fix_unknown", "fix c2 all bloodlb/cell ka 1 kw 2\n", "Fix bloodlb/cell: unknown keyword 'kw'"),
    ("fix_fused_value", "fix c2 all bloodlb/cell ka 1 fused maybe\n", "Fix bloodlb/cell: 'fused' expects no or yes, got 'maybe'"),
    ("fix_fused_style", "angle_style zero\nangle_coeff *\nfix c2 all bloodlb/cell ka 1 fused yes\n",
     "Fix bloodlb/cell: 'fused yes' takes over the local area term of angle_style bloodlb/area, but the angle style is zero"),
    ("fix_fused_group", "group half id <= 10\nfix c2 half bloodlb/cell ka 1 fused yes\n",
     "Fix bloodlb/cell: 'fused yes' needs every atom with angles in group half"),
]
for name, body, expect in cases:
    ck.error(a.lmp, a.workdir, BASE + body + "run 0\n", name, expect)

# references need x0: atom_style full (no x0) without the uniform-reference keywords
FULL = BASE.replace("atom_style bloodlb/membrane", "atom_style full")
for name, drop, expect in [
        ("full_bond", ["angle", "dihedral", "fix"], "Bond wlc/pow: bond type 1 takes its rest lengths from reference positions x0"),
        ("full_angle", ["bond", "dihedral", "fix"], "Angle bloodlb/area: angle type 1 takes its rest areas from reference positions x0"),
        ("full_dihedral", ["bond", "angle", "fix"], "Dihedral bloodlb/bending: dihedral type 1 takes its rest angles from reference positions x0"),
        ("full_fix", ["bond", "angle", "dihedral"], "Fix bloodlb/cell takes each cell's rest area and volume from reference positions x0")]:
    s = FULL
    for d in drop:    # keep one membrane term, make the others zero
        if d == "fix":
            s = s.replace("fix cell all bloodlb/cell", "#").replace("fix_modify cell", "#")
        else:
            st = {"bond": "wlc/pow", "angle": "bloodlb/area", "dihedral": "bloodlb/bending"}[d]
            s = "\n".join(f"{d}_style zero" if l.startswith(f"{d}_style {st}") else
                          f"{d}_coeff *" if l.startswith(f"{d}_coeff 1") else l for l in s.splitlines()) + "\n"
    ck.error(a.lmp, a.workdir, s + "run 0\n", name, expect)

# 'theta0 sphere' needs one vertex count per dihedral type: a 162- and a 252-vertex cell share type 1
mol5, _ = make_mesh(a, n=5)
s = BASE.replace("mass 1", f"molecule rbc5 {mol5}\ncreate_atoms 0 single 5 5 5 mol rbc5 77 remap yes units box\nmass 1")
ck.error(a.lmp, a.workdir, s + "dihedral_coeff 1 kc 2.4e-4 theta0 sphere\nrun 0\n", "dihedral_sphere_two_meshes",
         "'theta0 sphere' needs one vertex count per dihedral type, but cell (molecule) 1 has 480 edges of type 1 and "
         "cell 2 has 750")

# inward-facing triangles (the Angles reversed) give a negative rest volume
txt = open(os.path.join(a.workdir, mol)).read()
head, rest_ = txt.split("\nAngles\n")
angles, tail = rest_.split("\nDihedrals\n")
flipped = "\n".join(" ".join([w[0], w[1], w[4], w[3], w[2]]) if len(w := l.split()) == 5 else l
                    for l in angles.splitlines())
open(os.path.join(a.workdir, "inward.mol"), "w").write(head + "\nAngles\n" + flipped + "\nDihedrals\n" + tail)
out = run_lammps(a.lmp, a.workdir, cell_input("inward.mol", ("cell",)) + "run 0\n", "inward", expect_fail=True)
err = [l for l in out.splitlines() if l.startswith("ERROR")]
ck.check(bool(err) and "cell (molecule) 1 has rest volume" in err[0] and "counter-clockwise" in err[0],
         f"inward: {err[0] if err else 'no ERROR; tail ' + out[-300:]!r}")
# a bond beyond l_max is one ERROR from every rank at once, naming the bond, its cell and the
# step: the vertices right of x = 2 are pulled 1.5 um away, so the stretched bonds lie on the
# rank holding x > 0 only (processors 2 1 1); a one-rank error->one would print 'ERROR on proc 1'
# and abort the others
for np_ in (1, 2):
    s = BASE.replace("boundary p p p", "boundary p p p\nprocessors * 1 1") + \
        "region right block 2 INF INF INF INF INF\ngroup right region right\ndisplace_atoms right move 1.5 0 0\nrun 0\n"
    out = run_lammps(a.lmp, a.workdir, s, f"lmax_np{np_}", np_=np_, expect_fail=True)
    err = [l for l in out.splitlines() if l.startswith("ERROR")]
    ok = bool(err) and err[0].startswith("ERROR: Bond wlc/pow: bond ") and " of cell 1 reached l = " in err[0] \
        and ">= l_max" in err[0] and " at step 0: the time step is too large" in err[0]
    ck.check(ok and "ERROR on proc" not in out and "MPI_ABORT" not in out,
             f"l_max on {np_} rank(s): one ERROR from every rank: {err[0] if err else 'no ERROR; tail ' + out[-300:]!r}")
ck.finish()
