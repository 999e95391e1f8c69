"""Every bad argument of fix bloodlb/fluid ends the run with a LAMMPS ERROR line that names it;
unstable parameters are detected (error) or flagged (warning) with where they happened."""
from lbtest import HEADER, Checks, box, parse_args, run_lammps

a = parse_args()
ck = Checks()
BOX = HEADER + box(4, 6, 4) + "timestep 1.0\n"
FIX = "fix fl all bloodlb/fluid "
cases = [
    # (name, input after the header, expected text of the ERROR line)
    ("no_dx", FIX + "tau 0.8\n", "expected 'fix ID group bloodlb/fluid dx <spacing>"),
    ("dx_missing_value", FIX + "dx\n", "expected 'fix ID group bloodlb/fluid dx <spacing>"),
    ("dx_text", FIX + "dx abc tau 0.8\n", "'dx' expects a positive number, got 'abc'"),
    ("dx_negative", FIX + "dx -1 tau 0.8\n", "'dx' expects a positive number, got '-1'"),
    ("dx_not_dividing_x", FIX + "dx 0.7 tau 0.8\n", "box length along x (4) is not a whole number of lattice spacings dx = 0.7"),
    ("no_viscosity", FIX + "dx 1.0\n", "missing 'viscosity <mu>' (or 'tau <tau>')"),
    ("viscosity_and_tau", FIX + "dx 1.0 viscosity 0.1 tau 0.8\n", "give either 'viscosity' or 'tau', not both"),
    ("viscosity_no_value", FIX + "dx 1.0 viscosity\n", "'viscosity' expects 1 value (mu), got nothing"),
    ("viscosity_zero", FIX + "dx 1.0 viscosity 0\n", "'viscosity' expects a positive number, got '0'"),
    ("density_negative", FIX + "dx 1.0 tau 0.8 density -2\n", "'density' expects a positive number, got '-2'"),
    ("tau_half", FIX + "dx 1.0 tau 0.5\n", "tau = 0.5 is at or below 1/2"),
    ("tau_below_half", FIX + "dx 1.0 tau 0.3\n", "tau = 0.3 is at or below 1/2"),
    ("tau_text", FIX + "dx 1.0 tau x\n", "'tau' expects a positive number, got 'x'"),
    ("force_short", FIX + "dx 1.0 tau 0.8 force 1 2\n", "'force' expects 3 values (fx fy fz), got only 2"),
    ("force_text", FIX + "dx 1.0 tau 0.8 force 1 y 0\n", "'force fy' expects a number, got 'y'"),
    ("init_unknown", FIX + "dx 1.0 tau 0.8 init swirl\n", "'init' expects rest, couette, wave or random, got 'swirl'"),
    ("init_wave_short", FIX + "dx 1.0 tau 0.8 init wave 0.1\n", "'init wave' expects 2 values"),
    ("init_wave_mode", FIX + "dx 1.0 tau 0.8 init wave 0.1 0\n", "'init wave mode number' expects a positive integer, got '0'"),
    ("init_random_amp", FIX + "dx 1.0 tau 0.8 init random 0.1 1.5 3\n", "'init random density amplitude' expects a number in [0, 1), got '1.5'"),
    ("init_random_seed", FIX + "dx 1.0 tau 0.8 init random 0.1 0.1 -3\n", "'init random seed' expects a positive integer, got '-3'"),
    ("vtk_short", FIX + "dx 1.0 tau 0.8 vtk 10\n", "'vtk' expects 2 values (N prefix), got only 1"),
    ("vtk_zero", FIX + "dx 1.0 tau 0.8 vtk 0 out\n", "'vtk' expects a positive integer, got '0'"),
    ("mach_negative", FIX + "dx 1.0 tau 0.8 mach -1\n", "'mach' expects a positive number, got '-1'"),
    ("velocity_word", FIX + "dx 1.0 tau 0.8 velocity dense\n", "'velocity' expects auto, sweep or points, got 'dense'"),
    ("unknown_keyword", FIX + "dx 1.0 tau 0.8 colour red\n", "unknown keyword 'colour'"),
    ("duplicate_keyword", FIX + "dx 1.0 tau 0.8 density 1 density 2\n", "'density' is given twice"),
    ("dx_trailing", FIX + "dx 1.0x tau 0.8\n", "'dx' expects a positive number, got '1.0x'"),
]
box_cases = [
    ("nonperiodic", HEADER.replace("boundary p p p", "boundary p f p") + box(4, 6, 4) + FIX + "dx 1.0 tau 0.8\n",
     "requires a box periodic in x, y and z"),
    ("xz_tilt", HEADER + "region box prism 0 4 0 6 0 4 0 1 0\ncreate_box 1 box\n" + FIX + "dx 1.0 tau 0.8\n",
     "only the xy tilt (Lees-Edwards shear) is supported"),
    ("y_not_whole", HEADER + "region box prism 0 4 0 6.5 0 4 0 0 0\ncreate_box 1 box\n" + FIX + "dx 1.0 tau 0.8\n",
     "box length along y (6.5) is not a whole number"),
    ("z_not_whole", HEADER + "region box prism 0 4 0 6 0 4.25 0 0 0\ncreate_box 1 box\n" + FIX + "dx 1.0 tau 0.8\n",
     "box length along z (4.25) is not a whole number"),
    ("deform_length", BOX + FIX + "dx 1.0 tau 0.8\nfix d all deform 1 x erate 0.01\nrun 1\n",
     "the box may only be sheared in xy"),
    ("respa", BOX + "run_style respa 2 2\n" + FIX + "dx 1.0 tau 0.8\nrun 1\n", "requires run_style verlet"),
    ("unstable", BOX + FIX + "dx 1.0 tau 0.5001 init random 0.3 0.1 3\nrun 2000\n",
     "density became NaN or non-positive at step"),
]
for name, body, expect in [(n, BOX + b, e) for n, b, e in cases] + box_cases:
    ck.error(a.lmp, a.workdir, body, name, expect)

# processor grid with a rank that would own no nodes (2 ranks along x, 1 node)
out = run_lammps(a.lmp, a.workdir, HEADER + "processors 2 1 1\n" + box(1, 6, 4) + FIX + "dx 1.0 tau 0.8\n",
                 "empty_rank", np_=2, expect_fail=True)
ck.check("leaves a rank with no lattice nodes along x" in out, "empty_rank: ERROR names the direction")

# warnings: close to tau = 1/2, and lattice Mach number, with step and node
out = run_lammps(a.lmp, a.workdir, BOX + FIX + "dx 1.0 tau 0.505\nrun 1\n", "tau_close")
ck.check("WARNING: Fix bloodlb/fluid: tau = 0.505 is close to 1/2" in out, "tau close to 1/2 is warned")
out = run_lammps(a.lmp, a.workdir, BOX + FIX + "dx 1.0 tau 1.0 init wave 0.2 1\nrun 2\n", "mach")
ck.check("lattice Mach number" in out and "at step 1, node (" in out, "high lattice Mach is warned with step and node")
out = run_lammps(a.lmp, a.workdir, BOX + FIX + "dx 1.0 tau 1.0\nfix d all deform 1 xy erate 0.05 remap v\nrun 1\n",
                 "mach_shear")
ck.check("Lees-Edwards velocity jump" in out, "a velocity jump above the Mach limit is warned at init")
ck.finish()
