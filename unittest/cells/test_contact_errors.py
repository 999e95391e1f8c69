"""Every bad argument or set-up of fix bloodlb/contact ends the run with one LAMMPS ERROR line
that names it (on 1 and, for the set-up checks that reduce over ranks, 2 ranks)."""
from contacttest import DX, EPS, Checks, header, parse_args, two_cells

a = parse_args()
ck = Checks()
names, XA, XB, T = two_cells(a, g0=0.1, seed=5)
B = header(names, XA, XB)
F = "fix c mem bloodlb/contact "
OK = f"strength {EPS} range {DX!r}"
cases = [
    ("no_strength", B + F + f"range {DX!r}\n", "missing 'strength <energy>'"),
    ("strength_text", B + F + f"strength hard range {DX!r}\n", "'strength' expects a positive number, got 'hard'"),
    ("strength_negative", B + F + f"strength -1 range {DX!r}\n", "'strength' expects a positive number, got '-1'"),
    ("range_zero", B + F + f"strength {EPS} range 0\n", "'range' expects a positive number, got '0'"),
    ("cutoff_text", B + F + OK + " cutoff far\n", "'cutoff' expects a positive number, got 'far'"),
    ("lmax_zero", B + F + OK + " lmax 0\n", "'lmax' expects a positive number, got '0'"),
    ("skin_negative", B + F + OK + " skin -0.1\n", "'skin' expects a number >= 0, got '-0.1'"),
    # the lists reach the skin farther: the box that fits cutoff + lmax + skin may not fit them
    ("box_too_small_for_skin", B + "comm_modify cutoff 12\n" + F + OK + " lmax 5.4 skin 0.6\nrun 0\n",
     "must be wider than twice cutoff + lmax + skin + search skin"),
    ("value_missing", B + F + f"range {DX!r} strength\n", "'strength' expects 1 value, got nothing"),
    ("twice", B + F + OK + f" range {DX!r}\n", "'range' is given twice"),
    ("unknown_keyword", B + F + OK + " colour red\n", "unknown keyword 'colour'"),
    ("no_range_no_fluid", B + F + f"strength {EPS}\nrun 0\n",
     "missing 'range <length>' (the default, one lattice spacing, needs a fix bloodlb/fluid)"),
    ("atomic", "units micro\nregion box block 0 4 0 4 0 4\ncreate_box 1 box\ncreate_atoms 1 single 1 1 1\n"
     "mass 1 1.0\n" + "fix c all bloodlb/contact " + OK + "\nrun 0\n", "needs molecule IDs"),
    ("ghost_cutoff", B + "comm_modify cutoff 1.0\n" + F + OK + "\nrun 0\n",
     "cutoff + lmax + skin = "),
    ("box_too_small", B + "comm_modify cutoff 12\n" + F + OK + " lmax 7\nrun 0\n",
     "must be wider than twice cutoff + lmax + skin"),
    ("edge_longer_than_lmax", B + F + OK + " lmax 0.2\nrun 0\n", "more than lmax = 0.2"),
]
for name, body, expect in cases:
    ck.error(a.lmp, a.workdir, body, name, expect)
for name, body, expect in cases[-4:-1]:
    ck.error(a.lmp, a.workdir, body, name + "_2ranks", expect, np_=2)
ck.finish()
