"""Every bad argument of fix bloodlb/np and compute msd/nonaffine ends the run with a LAMMPS ERROR
line that names it."""
import os

from lbtest import HEADER, Checks, box, parse_args, run_lammps  # noqa: E402

a = parse_args()
ck = Checks()
BOX = HEADER + box(4, 6, 4) + "create_atoms 1 random 10 5 NULL\ntimestep 1.0\n"
FL = "fix fl all bloodlb/fluid dx 1.0 tau 1.0\n"
NP = "fix np all bloodlb/np "
OK = "fluid fl temp 1e-4 seed 5 radius 0.5"
cases = [
    ("no_fluid", FL + NP + "temp 1e-4 seed 5 radius 0.5\n", "missing 'fluid <fix-ID>'"),
    ("no_temp", FL + NP + "fluid fl seed 5 radius 0.5\n", "missing 'temp <T>'"),
    ("no_seed", FL + NP + "fluid fl temp 1e-4 radius 0.5\n", "missing 'seed <integer>'"),
    ("no_radius", FL + NP + "fluid fl temp 1e-4 seed 5\n", "missing 'radius <a>'"),
    ("value_missing", FL + NP + "fluid fl temp\n", "'temp' expects 1 value, got nothing"),
    ("temp_text", FL + NP + "fluid fl temp hot seed 5 radius 0.5\n", "'temp' expects a positive number, got 'hot'"),
    ("temp_negative", FL + NP + "fluid fl temp -1 seed 5 radius 0.5\n", "'temp' expects a positive number, got '-1'"),
    ("seed_zero", FL + NP + "fluid fl temp 1e-4 seed 0 radius 0.5\n", "'seed' expects a positive integer, got '0'"),
    ("seed_text", FL + NP + "fluid fl temp 1e-4 seed 1.5 radius 0.5\n", "'seed' expects a positive integer, got '1.5'"),
    ("radius_zero", FL + NP + "fluid fl temp 1e-4 seed 5 radius 0\n", "'radius' expects a positive number (or 'atom'), got '0'"),
    ("radius_atom_no_sphere", FL + NP + "fluid fl temp 1e-4 seed 5 radius atom\n",
     "'radius atom' needs per-atom radii (atom_style sphere)"),
    ("unknown_keyword", FL + NP + OK + " colour red\n", "unknown keyword 'colour'"),
    ("stencil_value", FL + NP + OK + " stencil 5\n", "'stencil' expects 2, 3, 4 or cos, got '5'"),
    ("fluid_missing", FL + NP + OK.replace("fluid fl", "fluid nope") + "\nrun 1\n", "fluid fix 'nope' does not exist"),
    ("fluid_wrong_style", FL + "fix nv all nve\n" + NP + OK.replace("fluid fl", "fluid nv") + "\nrun 1\n",
     "fix 'nv' is a nve, not a bloodlb/fluid"),
    ("compute_args", FL + "compute m all msd/nonaffine extra\n", "takes no arguments ('compute ID group msd/nonaffine'), got 'extra' (argument 4)"),
]
for name, body, expect in cases:
    ck.error(a.lmp, a.workdir, BOX + body, name, expect)

# any processor grid, but the 4-point stencil's 3 halo layers must come from one neighbour: 2
# layers per rank along y are too few
out = run_lammps(a.lmp, a.workdir, HEADER + "processors 1 2 1\n" + box(4, 4, 4) + FL + NP + OK + " stencil 4\nrun 1\n",
                 "thin_rank", np_=2, expect_fail=True)
ck.check("ERROR: Fix bloodlb/np needs at least 3 fluid layers per rank along y and z; with the processor grid 1x2x1 "
         "the ranks at grid coordinate 0 along y of fix fl have 2" in out, "thin rank: ERROR names the grid and the layers")
ck.finish()
