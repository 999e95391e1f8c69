// rbc_mesh: biconcave red-blood-cell membrane mesh -> LAMMPS molecule template + rest values.
//
//   rbc_mesh --n 8 --out rbc642.mol [--scale 1.0] [--smooth 20] [--rest rbc642.rest]
//   rbc_mesh --nv 613 --out rbc.mol          (frequency with the nearest vertex count)
//   rbc_mesh --mesh spread --nv 613 --out rbc613.mol   (exactly 613 spread vertices)
//
// The mesh itself comes from the package core (src/USER-BLOODLB/core/rbc_mesh.h). Eigen is
// used here only for the report: an independent recomputation of the geometry and the
// principal axes of the cell (diameter and thickness along them).
//
// Molecule file (LAMMPS 29 Sep 2021 `molecule` format): Coords, Types (all 1), Bonds = mesh
// edges, Angles = triangles (i j k) counter-clockwise seen from outside, Dihedrals = the
// edge-sharing triangle pairs (i j k l) = triangles (i,j,k) and (k,j,l) with j-k the shared
// edge; every section has type 1. The companion file lists each bond's rest length, each
// triangle's rest area and each dihedral's rest angle theta0 in the same order.
#include "membrane.h"
#include "rbc_mesh.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

using namespace bloodlb;

namespace {
void usage(FILE *f)
{
  std::fprintf(f,
               "usage: rbc_mesh [--mesh icosphere|spread] (--n N | --nv NV) --out FILE.mol "
               "[--rest FILE] [--scale S] [--smooth SWEEPS] [--iterations K] [--seed S]\n"
               "  --mesh M     icosphere (default): mapped geodesic sphere; spread: NV points\n"
               "               spread by repulsion over the cell, Delaunay-triangulated\n"
               "  --n N        geodesic frequency: 10 N^2 + 2 vertices (4: 162, 8: 642, 16: 2562)\n"
               "  --nv NV      icosphere: the frequency whose vertex count is nearest to NV;\n"
               "               spread: exactly NV vertices (>= 12)\n"
               "  --out FILE   LAMMPS molecule template to write\n"
               "  --rest FILE  rest lengths/areas/angles (default: FILE.mol with .rest)\n"
               "  --scale S    multiply all coordinates by S (default 1: R0 = 3.91 um)\n"
               "  --smooth K   tangential relaxation sweeps for more even edges (default 20\n"
               "               for icosphere, 0 for spread)\n"
               "  --iterations K  spread: repulsion steps (default 4000)\n"
               "  --seed S     spread: seed of the annealing kicks (default 1)\n");
}

struct Report {
  double area = 0, volume = 0;
  double emean = 0, emin = 0, emax = 0, estd = 0;
  double diameter = 0, thickness = 0;
  Eigen::Vector3d centre;
};

Report report_geometry(const mesh::TriMesh &m)
{
  using V3 = Eigen::Vector3d;
  const int nv = m.nv();
  Eigen::Map<const Eigen::Matrix<double, 3, Eigen::Dynamic>> X(m.x.data(), 3, nv);
  Report r;
  r.centre = X.rowwise().mean();
  const Eigen::Matrix3Xd Y = X.colwise() - r.centre;
  for (int t = 0; t < m.nt(); ++t) {
    const V3 a = Y.col(m.tri[3 * t]), b = Y.col(m.tri[3 * t + 1]), c = Y.col(m.tri[3 * t + 2]);
    r.area += 0.5 * (b - a).cross(c - a).norm();
    r.volume += a.dot(b.cross(c)) / 6.0;
  }
  Eigen::ArrayXd l(m.ne());
  for (int e = 0; e < m.ne(); ++e) l[e] = (Y.col(m.edge[2 * e]) - Y.col(m.edge[2 * e + 1])).norm();
  r.emean = l.mean();
  r.emin = l.minCoeff();
  r.emax = l.maxCoeff();
  r.estd = std::sqrt((l - r.emean).square().mean());
  // principal axes of the vertex cloud: the smallest eigenvalue is the disc's axis
  const Eigen::Matrix3d G = Y * Y.transpose() / nv;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(G);
  const Eigen::Matrix3Xd P = es.eigenvectors().transpose() * Y;    // rows: axis (small) .. large
  r.thickness = P.row(0).maxCoeff() - P.row(0).minCoeff();
  r.diameter = 2.0 * P.bottomRows(2).colwise().norm().maxCoeff();
  return r;
}

bool write_molecule(const std::string &path, const mesh::TriMesh &m, const std::string &how,
                    double scale, int sweeps)
{
  FILE *f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  std::fprintf(f, "# RBC membrane (bloodlb rbc_mesh): Evans-Fung biconcave disc, %s, "
                  "scale %g, %d smoothing sweeps\n\n", how.c_str(), scale, sweeps);
  std::fprintf(f, "%d atoms\n%d bonds\n%d angles\n%d dihedrals\n", m.nv(), m.ne(), m.nt(), m.ne());
  std::fprintf(f, "\nCoords\n\n");
  for (int v = 0; v < m.nv(); ++v)
    std::fprintf(f, "%d %.12g %.12g %.12g\n", v + 1, m.x[3 * v], m.x[3 * v + 1], m.x[3 * v + 2]);
  std::fprintf(f, "\nTypes\n\n");
  for (int v = 0; v < m.nv(); ++v) std::fprintf(f, "%d 1\n", v + 1);
  std::fprintf(f, "\nBonds\n\n");
  for (int e = 0; e < m.ne(); ++e)
    std::fprintf(f, "%d 1 %d %d\n", e + 1, m.edge[2 * e] + 1, m.edge[2 * e + 1] + 1);
  std::fprintf(f, "\nAngles\n\n");
  for (int t = 0; t < m.nt(); ++t)
    std::fprintf(f, "%d 1 %d %d %d\n", t + 1, m.tri[3 * t] + 1, m.tri[3 * t + 1] + 1, m.tri[3 * t + 2] + 1);
  std::fprintf(f, "\nDihedrals\n\n");
  for (int e = 0; e < m.ne(); ++e) {
    const int *q = &m.dihedral[4 * e];
    std::fprintf(f, "%d 1 %d %d %d %d\n", e + 1, q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1);
  }
  return std::fclose(f) == 0;
}

bool write_rest(const std::string &path, const std::string &mol, const mesh::TriMesh &m,
                const mesh::MeshStats &st)
{
  FILE *f = std::fopen(path.c_str(), "w");
  if (!f) return false;
  const std::vector<double> l = mesh::edge_lengths(m), a = mesh::triangle_areas(m),
                            th = mesh::dihedral_angles(m);
  std::fprintf(f, "# Rest values for %s, in the order (and with the ids) of its sections.\n", mol.c_str());
  std::fprintf(f, "# bonds: rest length; angles: rest triangle area; dihedrals: rest angle theta0 in\n"
                  "# radians, the signed angle between the outward normals of (i,j,k) and (k,j,l),\n"
                  "# > 0 where the surface is convex (= IUPAC phi - pi).\n");
  std::fprintf(f, "# total_area %.12g total_volume %.12g mean_edge %.12g\n", st.area, st.volume, st.edge_mean);
  std::fprintf(f, "bonds %d\n", m.ne());
  for (int e = 0; e < m.ne(); ++e) std::fprintf(f, "%d %.12g\n", e + 1, l[e]);
  std::fprintf(f, "angles %d\n", m.nt());
  for (int t = 0; t < m.nt(); ++t) std::fprintf(f, "%d %.12g\n", t + 1, a[t]);
  std::fprintf(f, "dihedrals %d\n", m.ne());
  for (int e = 0; e < m.ne(); ++e) std::fprintf(f, "%d %.12g\n", e + 1, th[e]);
  return std::fclose(f) == 0;
}

// strict numbers, one wording ("<option> expects <what>, got '<text>'", as the LAMMPS styles):
// "--nv 6x0" or "--scale big" is an error, not 6 or 0
[[noreturn]] void expects(const std::string &opt, const std::string &what, const char *text)
{
  std::fprintf(stderr, "rbc_mesh: %s expects %s, got '%s'\n", opt.c_str(), what.c_str(), text);
  std::exit(2);
}

int int_arg(const std::string &opt, const char *text, long lo)
{
  char *end = nullptr;
  errno = 0;
  const long v = std::strtol(text, &end, 10);
  if (end == text || *end != '\0' || errno == ERANGE || v < lo || v > INT_MAX)
    expects(opt, lo == 0 ? "an integer >= 0" : "a positive integer", text);
  return (int) v;
}

double positive_arg(const std::string &opt, const char *text)
{
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || errno == ERANGE || !std::isfinite(v) || !(v > 0.0))
    expects(opt, "a positive number", text);
  return v;
}

void require(bool ok, const char *what)
{
  if (!ok) {
    std::fprintf(stderr, "rbc_mesh: %s\n", what);
    std::exit(2);
  }
}
}    // namespace

int main(int argc, char **argv)
{
  int n = 0, nv_target = 0, sweeps = -1, iterations = 4000, seed = 1;    // sweeps -1: per mesh
  double scale = 1.0;
  std::string out, rest, kind = "icosphere";
  std::set<std::string> seen;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char * {
      if (i + 1 >= argc) expects(a, "a value", "nothing");
      if (!seen.insert(a).second) {
        std::fprintf(stderr, "rbc_mesh: %s is given twice\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--n") n = int_arg(a, value(), 1);
    else if (a == "--nv") nv_target = int_arg(a, value(), 1);
    else if (a == "--out") out = value();
    else if (a == "--rest") rest = value();
    else if (a == "--scale") scale = positive_arg(a, value());
    else if (a == "--smooth") sweeps = int_arg(a, value(), 0);
    else if (a == "--mesh") kind = value();
    else if (a == "--iterations") iterations = int_arg(a, value(), 0);
    else if (a == "--seed") seed = int_arg(a, value(), 0);
    else if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    } else {
      // one line: the usage is -h
      std::fprintf(stderr, "rbc_mesh: unknown argument '%s' (rbc_mesh -h lists them)\n", a.c_str());
      return 2;
    }
  }
  const bool spread = kind == "spread";
  if (!spread && kind != "icosphere") {
    std::fprintf(stderr, "rbc_mesh: --mesh must be icosphere or spread, not %s\n", kind.c_str());
    return 2;
  }
  if (spread && (n != 0 || nv_target < 12)) {
    std::fprintf(stderr, "rbc_mesh: --mesh spread needs --nv NV with NV >= 12 (not --n)\n");
    return 2;
  }
  require(!out.empty(), "--out FILE.mol is required");
  require(spread || n > 0 || nv_target > 0, "--n N or --nv NV (> 0) is required");
  if (sweeps < 0) sweeps = spread ? 0 : 20;
  if (n == 0 && nv_target > 0) n = mesh::frequency_for_vertices(nv_target);
  if ((!spread && n < 1) || out.empty() || !(scale > 0) || iterations < 0 || seed < 0) {
    usage(stderr);
    return 2;
  }
  const std::string how = spread ? std::to_string(nv_target) + " spread vertices, " +
          std::to_string(iterations) + " repulsion steps, seed " + std::to_string(seed)
                                 : "frequency-" + std::to_string(n) + " geodesic sphere";
  if (rest.empty()) {
    rest = out;
    if (rest.size() > 4 && rest.compare(rest.size() - 4, 4, ".mol") == 0) rest.resize(rest.size() - 4);
    rest += ".rest";
  }

  mesh::TriMesh m;
  mesh::MeshStats st;
  try {
    const mesh::EvansFung ef;
    if (spread) m = mesh::spread_biconcave(nv_target, ef, iterations, (unsigned) seed);
    else {
      m = mesh::icosphere(n);
      mesh::map_biconcave(m, ef);
    }
    mesh::smooth_biconcave(m, ef, sweeps);
    mesh::scale_mesh(m, scale);
    build_topology(m);    // re-check: closed and consistently oriented
    st = mesh::mesh_stats(m);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "rbc_mesh: %s\n", e.what());
    return 1;
  }
  const Report r = report_geometry(m);
  if (!(st.volume > 0)) {
    std::fprintf(stderr, "rbc_mesh: non-positive volume %g: triangles not outward\n", st.volume);
    return 1;
  }
  // the core's and Eigen's geometry must agree: they share no code
  if (std::fabs(r.area - st.area) > 1e-9 * st.area || std::fabs(r.volume - st.volume) > 1e-9 * st.volume) {
    std::fprintf(stderr, "rbc_mesh: geometry mismatch: area %.12g vs %.12g, volume %.12g vs %.12g\n",
                 r.area, st.area, r.volume, st.volume);
    return 1;
  }

  mesh::EvansFung ef;
  double A_s, V_s, T_s, rT;
  ef.area_volume(A_s, V_s);
  ef.max_thickness(T_s, rT);
  A_s *= scale * scale;
  V_s *= scale * scale * scale;
  T_s *= scale;
  const std::vector<double> th = mesh::dihedral_angles(m);
  double thmin = 1e300, thmax = -1e300;
  for (double t : th) {
    thmin = std::min(thmin, t);
    thmax = std::max(thmax, t);
  }
  std::printf("rbc_mesh: %s, %d smoothing sweeps, scale %g\n", how.c_str(), sweeps, scale);
  std::printf("  vertices %d  edges %d  triangles %d  (V - E + F = %d)\n", m.nv(), m.ne(), m.nt(),
              m.nv() - m.ne() + m.nt());
  std::printf("  area      %10.4f   smooth surface %10.4f  (%+.2f%%)\n", r.area, A_s, 100 * (r.area / A_s - 1));
  std::printf("  volume    %10.4f   smooth surface %10.4f  (%+.2f%%)\n", r.volume, V_s, 100 * (r.volume / V_s - 1));
  std::printf("  edge      mean %.5f  min %.5f  max %.5f  std %.5f (%.1f%% of mean, max/min %.2f)\n",
              r.emean, r.emin, r.emax, r.estd, 100 * r.estd / r.emean, r.emax / r.emin);
  const double l_eq = membrane::mean_edge_length(r.area, m.nv());
  // bond wlc/pow maps mu0 with the mean edge; an uneven mesh has less area per edge than an
  // equilateral one with that edge, so its affine shear modulus is mu0 (<l>/l_eq)^2
  std::printf("  edge estimate sqrt(4A/((2Nv-4) sqrt 3)) = %.5f  (affine shear modulus "
              "(mean/estimate)^2 = mu0 x %.4f)\n", l_eq, (r.emean / l_eq) * (r.emean / l_eq));
  std::printf("  diameter  %10.4f   thickness %.4f (smooth surface %.4f)  centre (%.2g %.2g %.2g)\n",
              r.diameter, r.thickness, T_s, r.centre[0], r.centre[1], r.centre[2]);
  std::printf("  theta0    min %+.4f  max %+.4f rad   (Fedosov sphere theta0 for this Nv: %.4f)\n",
              thmin, thmax, membrane::sphere_theta0(m.nv()));
  // the paper's suspension: 208 cells at phi = 0.4 in a 128 x 128 x 80 lattice of 1/3 um
  // (../shared/reference: 42.7 x 42.7 x 26.7 um^3 as printed, so V_RBC ~ 93.6 um^3); a cell of a
  // different volume fills another phi, which a packer must correct with the count or the scale
  {
    const double V_paper = 93.6, n_paper = 208.0, L = 128.0 / 3.0, Lz = 80.0 / 3.0;
    const double box = L * L * Lz, box_printed = 42.7 * 42.7 * 26.7;
    std::printf("  paper     cell volume %.1f um^3 (208 cells at phi 0.4 in the printed 42.7 x 42.7 x 26.7 "
                "um^3): this mesh %+.2f%%\n", V_paper, 100 * (r.volume / V_paper - 1));
    std::printf("            208 such cells fill phi = %.4f of that box (%.4f of the lattice's exact "
                "%.2f x %.2f x %.2f = %.0f um^3); --scale %.5f gives %.1f um^3\n",
                n_paper * r.volume / box_printed, n_paper * r.volume / box, L, L, Lz, box,
                scale * std::cbrt(V_paper / r.volume), V_paper);
  }
  std::vector<int> valence(m.nv(), 0);
  for (int e : m.edge) ++valence[e];
  int nval[4] = {0, 0, 0, 0};    // < 5 or > 7, 5, 6, 7
  for (int c : valence) ++nval[c >= 5 && c <= 7 ? c - 4 : 0];
  std::printf("  valence   5: %d  6: %d  7: %d  other: %d\n", nval[1], nval[2], nval[3], nval[0]);
  if (!write_molecule(out, m, how, scale, sweeps) || !write_rest(rest, out, m, st)) {
    std::fprintf(stderr, "rbc_mesh: cannot write %s or %s\n", out.c_str(), rest.c_str());
    return 1;
  }
  std::printf("  wrote %s and %s\n", out.c_str(), rest.c_str());
  return 0;
}
