"""Every bad argument or set-up of fix bloodlb/morse ends the run with a LAMMPS ERROR line that
names it, and a time step too large for the explicit potential is refused."""
from morsetest import A1, BETA, DE, DT, DX, MU, R0, Checks, flat_patch, parse_args, run_lammps

a = parse_args()
ck = Checks()
mol, X, T = flat_patch(a)


def base(atom_style="bloodlb/membrane", cutoff=2.0, box=3, np_fix=True, dt=DT):
    s = f"""units micro
atom_style {atom_style}
boundary p p p
atom_modify map array
region box block -{box} {box} -{box} {box} -2 2
"""
    if atom_style == "bloodlb/membrane":
        s += f"""create_box 2 box angle/types 1 extra/angle/per/atom 8 extra/special/per/atom 4
molecule patch {mol}
create_atoms 0 single 0 0 0 mol patch 1 rotate 0 0 0 1 units box
angle_style zero
angle_coeff *
"""
    else:
        s += "create_box 2 box\ncreate_atoms 1 single 0 0 0 units box\n"
    s += f"""mass * 1.0
create_atoms 2 single 0.1 0.1 0.2 units box
group mem type 1
group np type 2
comm_modify cutoff {cutoff}
timestep {dt!r}
"""
    if np_fix:
        s += f"""fix fl all bloodlb/fluid dx {DX!r} viscosity {MU} density 1.0
fix np np bloodlb/np fluid fl temp 310 seed 7 radius {A1}
"""
    return s


M = "fix m np bloodlb/morse "
OK = f"membrane mem De {DE!r} beta {BETA} r0 {R0!r}"
cases = [
    ("no_membrane", base() + M + f"De 1 beta 1 r0 0.06\n", "missing 'membrane <group-ID>'"),
    ("no_De", base() + M + "membrane mem beta 1 r0 0.06\n", "missing 'De <energy>'"),
    ("no_beta", base() + M + "membrane mem De 1 r0 0.06\n", "missing 'beta <1/length>'"),
    ("no_r0", base() + M + "membrane mem De 1 beta 1\n", "missing 'r0 <length>'"),
    ("value_missing", base() + M + "membrane mem De\n", "'De' expects 1 value, got nothing"),
    ("group_missing", base() + M + OK.replace("membrane mem", "membrane cells") + "\n",
     "membrane group 'cells' does not exist"),
    ("same_group", base() + M + OK.replace("membrane mem", "membrane np") + "\n",
     "the NP group and the membrane group are both 'np'"),
    ("De_text", base() + M + OK.replace(f"De {DE!r}", "De deep") + "\n", "'De' expects a positive number, got 'deep'"),
    ("De_zero", base() + M + OK.replace(f"De {DE!r}", "De 0") + "\n", "'De' expects a positive number, got '0'"),
    ("beta_negative", base() + M + OK.replace(f"beta {BETA}", "beta -3") + "\n", "'beta' expects a positive number, got '-3'"),
    ("r0_zero", base() + M + OK.replace(f"r0 {R0!r}", "r0 0") + "\n", "'r0' expects a positive number, got '0'"),
    ("lmax_text", base() + M + OK + " lmax long\n", "'lmax' expects a positive number, got 'long'"),
    ("skin_text", base() + M + OK + " skin thin\n", "'skin' expects a number >= 0, got 'thin'"),
    ("implicit_word", base() + M + OK + " implicit maybe\n", "'implicit' expects yes or no, got 'maybe'"),
    ("unknown_keyword", base() + M + OK + " colour red\n", "unknown keyword 'colour'"),
    ("inside_word", base() + M + OK + " inside maybe\n", "'inside' expects error or move, got 'maybe'"),
    ("np_missing", base() + M + OK + " np nope\nrun 0\n", "np fix 'nope' does not exist"),
    ("np_wrong_style", base() + "fix nv mem nve\n" + M + OK + " np nv\nrun 0\n", "fix 'nv' is a nve, not a bloodlb/np"),
    ("implicit_without_np", base(np_fix=False) + M + OK + "\nrun 0\n",
     "'implicit yes' needs the fix bloodlb/np moving the NPs"),
    ("atom_style", base(atom_style="atomic", np_fix=False) + M + OK + " implicit no\nrun 0\n",
     "needs molecule IDs (one per cell)"),
    ("ghost_cutoff", base(cutoff=1.0) + M + OK + "\nrun 0\n", "exceeds the ghost atom cutoff"),
    ("box_too_small", base(cutoff=4.0) + M + OK + " lmax 2.9\nrun 0\n", "must be wider than twice r0 + lmax + skin"),
    ("timestep_explicit", base() + M + OK + " implicit no\nrun 0\n",
     "is too large for the Morse potential with 'implicit no'"),
    ("edge_too_long", base() + M + OK + " lmax 0.5\nrun 0\n", "more than lmax = 0.5"),
    ("overlapping_groups", base() + "group half id 1\n" + M.replace(" np ", " all ") +
     OK.replace("membrane mem", "membrane half") + "\nrun 0\n", "atoms are in both the NP group 'all'"),
    ("np_not_moved", base() + "create_atoms 2 single -0.5 0.3 0.3 units box\ngroup nps type 2\n" +
     M.replace(" np ", " nps ") + OK + "\nrun 0\n", "atom 38 of NP group 'nps' is not moved by fix np"),
]
for name, body, expect in cases:
    ck.error(a.lmp, a.workdir, body, name, expect)

# the same input with a valid set-up runs (the cases above fail for their own reason only)
out = run_lammps(a.lmp, a.workdir, base() + M + OK + "\nrun 0\n", "valid")
ck.check("ERROR" not in out, "the valid input runs")
ck.finish()
