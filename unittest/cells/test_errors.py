"""Every bad argument of compute bloodlb/cell and dump bloodlb/vtp ends the run with one LAMMPS
ERROR line naming it; so do an atom style without molecules or angles, a group without cells,
a ghost cutoff too short for the triangles (on 1 and 2 ranks), a cell count changed after the compute
was defined, and a dump file that cannot be opened."""
from celltest import Checks, ellipsoid, header, icosphere, parse_args, write_data

a = parse_args()
ck = Checks()
unit, tri = icosphere(2)
BOX = ((16.0, 16.0, 16.0), 3.0)
write_data(f"{a.workdir}/cells.data", [dict(x=ellipsoid(unit, (3, 2, 2), 10, (8, 0.2, 8)), tri=tri),
                                       dict(x=ellipsoid(unit, (2, 2, 2), 0, (3, 8, 8)), tri=tri)], BOX)
BASE = header("cells.data")
C = "compute c all bloodlb/cell"
D = "dump d all bloodlb/vtp 1"
ATOMIC = "units lj\natom_style atomic\nregion box block 0 4 0 4 0 4\ncreate_box 1 box\n" \
         "create_atoms 1 single 1 1 1\nmass 1 1.0\n"
BOND = ATOMIC.replace("atomic", "bond").replace("create_box 1 box", "create_box 1 box bond/types 1")
cases = [
    ("shape_no_value", BASE + C + " shape\n", "Compute bloodlb/cell: 'shape' expects 1 value, got nothing"),
    ("shape_bad", BASE + C + " shape sphere\n", "Compute bloodlb/cell: 'shape' expects vertices or volume, got 'sphere'"),
    ("shape_twice", BASE + C + " shape volume shape vertices\n", "Compute bloodlb/cell: 'shape' is given twice"),
    ("compute_unknown", BASE + C + " colour red\n", "Compute bloodlb/cell: unknown keyword 'colour' (expected shape)"),
    ("compute_no_cell", BASE + "group nobody id 100000\ncompute c nobody bloodlb/cell\n",
     "Compute bloodlb/cell: group 'nobody' has no atom with a molecule ID > 0"),
    ("compute_atomic", ATOMIC + C + "\n", "Compute bloodlb/cell: needs molecule IDs"),
    ("compute_no_angles", BOND + C + "\n", "Compute bloodlb/cell: needs the cells' triangles as angles"),
    ("cells_changed", BASE + C + "\nset atom 1 mol 5\nthermo_style custom step c_c[1][15]\nrun 0\n",
     "Compute bloodlb/cell: the largest molecule ID in group 'all' is now 5, was 2"),
    ("dump_no_star", BASE + D + " cells.vtp\n", "Dump bloodlb/vtp: 'file' expects a name with one '*' for the step"),
    ("dump_not_vtp", BASE + D + " cells.*.vtu\n", "Dump bloodlb/vtp: 'file' expects a name with one '*' for the step, no '%', ending in .vtp"),
    ("dump_two_stars", BASE + D + " c*.*.vtp\n", "Dump bloodlb/vtp: 'file' expects a name with exactly one '*', got 'c*.*.vtp'"),
    ("dump_format_bad", BASE + D + " c.*.vtp format hex\n", "Dump bloodlb/vtp: 'format' expects binary or ascii, got 'hex'"),
    ("dump_format_none", BASE + D + " c.*.vtp format\n", "Dump bloodlb/vtp: 'format' expects 1 value, got nothing"),
    ("dump_pvd_bad", BASE + D + " c.*.vtp pvd maybe\n", "Dump bloodlb/vtp: 'pvd' expects yes or no, got 'maybe'"),
    ("dump_unknown", BASE + D + " c.*.vtp colour red\n", "Dump bloodlb/vtp: unknown keyword 'colour' (expected format or pvd)"),
    ("dump_sort", BASE + D + " c.*.vtp\ndump_modify d sort id\nrun 0\n", "Dump bloodlb/vtp: points are always sorted by atom ID"),
    ("dump_atomic", ATOMIC + D + " c.*.vtp\n", "Dump bloodlb/vtp: needs molecule IDs"),
    ("dump_no_dir", BASE + D + " no/such/dir/c.*.vtp\nrun 0\n", "Dump bloodlb/vtp: cannot open file 'no/such/dir/c.0.vtp'"),
]
for name, script, expect in cases:
    ck.error(a.lmp, a.workdir, script, name, expect)
# every rank stops on the same ERROR line: a ghost cutoff below the membrane's edges, 2 ranks
# (no angle style: with one, LAMMPS's own topology check would stop the run first)
short = BASE.replace("comm_modify cutoff 3.0", "comm_modify cutoff 0.3").replace(
    "angle_style zero\nangle_coeff *\n", "") + C + \
    "\nthermo_style custom step c_c[1][15]\nrun 0\n"
line = ck.error(a.lmp, a.workdir, short.replace("read_data", "processors 2 1 1\nread_data"),
                "ghost_cutoff", "triangles have a vertex missing on the rank of their middle atom "
                "at step 0", np_=2)
# "ERROR: ", not "ERROR on proc N": error->all on every rank after the reduction
ck.check(bool(line) and line.startswith("ERROR: Compute bloodlb/cell: "), "ghost_cutoff: error->all")
# 1 rank: the vertex across the periodic boundary is there, but as the owned atom a box length
# away, not as the ghost image next to the triangle
ck.error(a.lmp, a.workdir, short, "ghost_cutoff_1rank",
         "triangles have a vertex missing on the rank of their middle atom at step 0")
ck.error(a.lmp, a.workdir, BASE + D + " no/such/dir/c.*.vtp\nrun 0\n", "dump_no_dir_2ranks",
         "ERROR: Dump bloodlb/vtp: cannot open file", np_=2)
ck.finish()
