"""fix bloodlb/cell, instability checks (keywords check N, vlimit F): an inverted triangle and a
cell volume drifting beyond vlimit stop the run with one collective ERROR naming the cell, the
triangle's atoms or the volume, the step, and what to change.

Provoked by prescribed motions (fix nve, no forces: bond/angle/dihedral zero, ka = kv = 0), so
the step at which each check must fire is known independently:
1. volume: every vertex moves radially, x(t) = c + (1 + e t) (x0 - c), so V(t) = V0 (1 + e t)^3
   exactly; with check every 10 steps the run must stop at the first multiple of 10 where
   (1 + e t)^3 - 1 > vlimit, not before. On 2 ranks (processors 1 2 1, the cell across the
   split), the same single ERROR line.
2. inverted triangle: one vertex on the healthy cell's rim moves along z, tangent to the
   surface there, at constant speed until it has crossed its ring and folded the triangles
   beyond it over (pushing a vertex inward along its normal only makes a pit: its triangles
   turn together with their vertex normals, which is no inversion). numpy evaluates the criterion (each triangle's normal against the sum of the normals
   at its three vertices) at every step of the same straight-line motion; the run must stop at
   the first multiple of the check interval where numpy finds a negative cosine, naming a
   triangle that contains the moving vertex. Also on 2 ranks (normals summed across the split).
3. no false alarm: the healthy biconcave cell at rest (numpy: smallest cosine well above 0;
   the cosine of a triangle's normal to the direction from the centroid, a star-shape test,
   falls to about 0.06 on the dimple flanks) runs with check 1; check 0 lets the inverted
   motion run through.
4. bad values: check and vlimit are refused with the parser's messages.
"""
import numpy as np

from mbtest import Checks, cell_input, make_mesh, parse_args, run_lammps

a = parse_args()
ck = Checks()
mol, rest = make_mesh(a, n=4)    # 162 vertices


def read_mesh(path):
    lines = open(path).read().splitlines()

    def section(name, cols):
        i = lines.index(name) + 2
        rows = []
        while i < len(lines) and lines[i].strip():
            rows.append([float(v) for v in lines[i].split()][cols])
            i += 1
        return np.array(rows)
    return section("Coords", slice(1, 4)), section("Angles", slice(2, 5)).astype(int) - 1


x0, tri = read_mesh(f"{a.workdir}/{mol}")
centre = x0.mean(0)


def cosines(x):
    """Per triangle: cosine of its normal to the summed normals at its vertices."""
    n = np.cross(x[tri[:, 1]] - x[tri[:, 0]], x[tri[:, 2]] - x[tri[:, 0]])
    vn = np.zeros_like(x)
    for k in range(3):
        np.add.at(vn, tri[:, k], n)
    s = vn[tri].sum(1)
    return np.einsum("ij,ij->i", n, s) / np.linalg.norm(n, axis=1) / np.linalg.norm(s, axis=1)


def scene(procs, cellopts, extra):
    s = cell_input(mol, terms=("cell",), cellopts=cellopts, center=(0.0, 0.0, 0.0), half=8.0)
    s = s.replace("boundary p p p", f"boundary p p p\nprocessors {procs}")
    return s + "timestep 1.0\nfix nve all nve\nthermo 10\n" + extra


def first_error(out):
    err = [l for l in out.splitlines() if l.startswith("ERROR")]
    return err


# 1. volume drift
E, VLIM, EVERY = 2.0e-4, 0.05, 10
t_cross = ((1 + VLIM) ** (1 / 3) - 1) / E    # (1 + e t)^3 = 1 + vlimit
want_step = int(np.ceil(t_cross / EVERY)) * EVERY
inflate = (f"variable vx atom {E}*(x-{centre[0]!r})\nvariable vy atom {E}*(y-{centre[1]!r})\n"
           f"variable vz atom {E}*(z-{centre[2]!r})\nvelocity all set v_vx v_vy v_vz\nrun 400\n")
for procs, np_ in (("1 1 1", 1), ("1 2 1", 2)):
    out = run_lammps(a.lmp, a.workdir, scene(procs, f"ka 0 kv 0 check {EVERY} vlimit {VLIM}", inflate),
                     f"volume_{np_}", np_=np_, expect_fail=True)
    err = first_error(out)
    vol = (1 + E * want_step) ** 3 - 1
    ok = (len(err) == 1 and "cell (molecule) 1 has volume" in err[0] and f"at step {want_step}:" in err[0]
          and "beyond vlimit 5%" in err[0] and "timestep" in err[0] and f"{100 * vol:+.3g}%" in err[0])
    ck.check(ok, f"volume drift on {np_} rank(s): V/V0 - 1 = {vol:.4f} first exceeds {VLIM} at check step "
             f"{want_step} (t = {t_cross:.1f}); got {err}")
# the same motion with a wider limit runs through
out = run_lammps(a.lmp, a.workdir, scene("1 1 1", f"ka 0 kv 0 check {EVERY} vlimit 0.3", inflate), "volume_wide")
ck.check(not first_error(out), "vlimit 0.3: no error over 400 steps (V/V0 - 1 reaches "
         f"{(1 + E * 400) ** 3 - 1:.3f})")

# 2. inverted triangle: the vertex farthest out on the rim (normal in the xy plane) moves along -z
k = int(np.argmax(np.hypot(x0[:, 0] - centre[0], x0[:, 1] - centre[1])))
vn = np.array([0.0, 0.0, 1.0])
SPEED, EVERY = 0.01, 5
steps = np.arange(0, 400)
worst = []
for n in steps:
    x = x0.copy()
    x[k] -= SPEED * n * vn
    worst.append(cosines(x).min())
worst = np.array(worst)
bad = steps[(worst < 0) & (steps % EVERY == 0)]
ck.check(len(bad) > 0 and worst[0] > 0.5, f"numpy: rim vertex {k + 1} inverts a triangle first at check step "
         f"{bad[0] if len(bad) else None} (smallest cosine at rest {worst[0]:.3f})")
push = (f"group one id {k + 1}\nvelocity one set {-SPEED * vn[0]!r} {-SPEED * vn[1]!r} {-SPEED * vn[2]!r}\n"
        "run 400\n")
for procs, np_ in (("1 1 1", 1), ("1 2 1", 2)):
    out = run_lammps(a.lmp, a.workdir, scene(procs, f"ka 0 kv 0 check {EVERY}", push), f"invert_{np_}",
                     np_=np_, expect_fail=True)
    err = first_error(out)
    ok = (len(err) == 1 and "cell (molecule) 1 has an inverted triangle (atoms" in err[0]
          and f"at step {bad[0]}:" in err[0] and "timestep" in err[0])
    if ok:
        ids = [int(v) for v in err[0].split("(atoms ")[1].split(":")[0].split()]
        ok = (k + 1) in ids
    ck.check(ok, f"inverted triangle on {np_} rank(s) at step {bad[0]} with atom {k + 1}: {err}")

# 3. no false alarm at rest (all triangles' cosines well above 0), and check 0 turns it off
star = np.einsum("ij,ij->i", np.cross(x0[tri[:, 1]] - x0[tri[:, 0]], x0[tri[:, 2]] - x0[tri[:, 0]]),
                 x0[tri].mean(1) - centre)
star /= np.linalg.norm(np.cross(x0[tri[:, 1]] - x0[tri[:, 0]], x0[tri[:, 2]] - x0[tri[:, 0]]), axis=1) * \
    np.linalg.norm(x0[tri].mean(1) - centre, axis=1)
ck.check(cosines(x0).min() > 0.5, f"rest cell: smallest normal-to-vertex-normals cosine {cosines(x0).min():.3f} "
         f"(star-shape cosine from the centroid: {star.min():.3f})")
out = run_lammps(a.lmp, a.workdir, scene("1 1 1", "ka 0 kv 0 check 1 vlimit 0.001", "run 20\n"), "rest")
ck.check(not first_error(out), "rest cell with check 1: no error")
out = run_lammps(a.lmp, a.workdir, scene("1 1 1", "ka 0 kv 0 check 0", push), "check_off")
ck.check(not first_error(out), "check 0: the inverting motion runs through")

# 4. bad values
for name, opts, expect in [
        ("check_neg", "ka 0 check -1", "'check' expects an integer >= 0, got '-1'"),
        ("check_frac", "ka 0 check 1.5", "'check' expects an integer >= 0, got '1.5'"),
        ("vlimit_zero", "ka 0 vlimit 0", "'vlimit' expects a positive number, got '0'"),
        ("vlimit_text", "ka 0 vlimit big", "'vlimit' expects a positive number, got 'big'"),
        ("unknown", "ka 0 colour red", "unknown keyword 'colour' (expected ka, kv, check, vlimit or fused)")]:
    ck.error(a.lmp, a.workdir, scene("1 1 1", opts, "run 0\n"), name, expect)
ck.finish()
