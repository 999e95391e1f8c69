/* ----------------------------------------------------------------------
   BloodLB: dump bloodlb/vtp. Each rank sends its group atoms (ID, molecule, unwrapped position,
   velocity, force) and the triangles it owns (angles whose middle atom it owns, as atom IDs) to
   rank 0, which sorts the points by atom ID, turns the triangles' IDs into point indices
   (dropping triangles with a vertex outside the group) and writes the file: ASCII, or binary
   appended (raw, UInt64 block headers, the byte order of the machine).
------------------------------------------------------------------------- */

#include "dump_bloodlb_vtp.h"

#include "atom.h"
#include "atom_vec.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "update.h"

#include "bloodlb_args.h"
#include "bloodlb_surface.h"
#include "compute_bloodlb_cell.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <numeric>

using namespace LAMMPS_NS;

namespace {
constexpr int PT = 11;    // doubles per point: id cell x y z vx vy vz fx fy fz

bool little_endian()
{
  const uint16_t one = 1;
  unsigned char c;
  std::memcpy(&c, &one, 1);
  return c == 1;
}
}    // namespace

DumpBloodlbVtp::DumpBloodlbVtp(LAMMPS *lmp, int narg, char **arg) :
    Dump(lmp, narg, arg), binary_(true), pvd_(true)
{
  using namespace bloodlb_args;
  Parser p(error, "Dump bloodlb/vtp");
  const std::string file = arg[4];
  if (file.find('*') == std::string::npos || file.find('%') != std::string::npos ||
      file.size() < 5 || file.compare(file.size() - 4, 4, ".vtp") != 0)
    p.expects("file", "a name with one '*' for the step, no '%', ending in .vtp (e.g. cells.*.vtp)",
              arg[4]);
  if (std::count(file.begin(), file.end(), '*') != 1)
    p.expects("file", "a name with exactly one '*'", arg[4]);
  for (int iarg = 5; iarg < narg; iarg += 2) {
    const std::string key = arg[iarg];
    if (key == "format") {
      p.need(iarg, narg, arg, 1);
      binary_ = p.choice(key, arg[iarg + 1], {"binary", "ascii"}) == 0;
    } else if (key == "pvd") {
      p.need(iarg, narg, arg, 1);
      pvd_ = p.choice(key, arg[iarg + 1], {"yes", "no"}) == 0;
    } else
      p.unknown(arg[iarg], {"format", "pvd"});
  }
  if (!atom->molecule_flag) p.fail("needs molecule IDs (one per cell)");
  if (atom->molecular != Atom::MOLECULAR || !atom->avec->angles_allow)
    p.fail("needs the cells' triangles as angles (atom style with angles)");
  if (!atom->tag_enable) p.fail("needs atom IDs");

  // cells.*.vtp -> cells.pvd: drop the '*' with one separator before it, and the extension
  std::string base = file.substr(0, file.size() - 4);
  const size_t star = base.find('*');
  size_t from = star;
  if (from > 0 && std::strchr("._-", base[from - 1])) from--;
  base.erase(from, star + 1 - from);
  pvd_name_ = base + ".pvd";
}

void DumpBloodlbVtp::init_style()
{
  if (sort_flag) error->all(FLERR, "Dump bloodlb/vtp: points are always sorted by atom ID; "
                                   "remove dump_modify sort");
}

std::string DumpBloodlbVtp::step_filename() const
{
  std::string name = filename;
  const size_t star = name.find('*');
  const std::string step = padflag ? fmt::format("{:0{}d}", update->ntimestep, padflag)
                                   : fmt::format("{}", update->ntimestep);
  return name.replace(star, 1, step);
}

void DumpBloodlbVtp::write()
{
  if (delay_flag && update->ntimestep < delaystep) return;
  const int nlocal = atom->nlocal;
  const int *mask = atom->mask;
  const tagint *tag = atom->tag;

  // this rank's points and triangles
  std::vector<double> mine;
  std::vector<tagint> mytri;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    double xu[3], vu[3];
    domain->unmap(atom->x[i], atom->image[i], xu);
    ComputeBloodlbCell::unwrapped_velocity(lmp, i, vu);
    const double row[PT] = {(double) tag[i], (double) atom->molecule[i], xu[0], xu[1], xu[2],
                            vu[0], vu[1], vu[2], atom->f[i][0], atom->f[i][1], atom->f[i][2]};
    mine.insert(mine.end(), row, row + PT);
    BloodlbSurface::owned_triangles(atom, i, [&](tagint a, tagint c) { mytri.insert(mytri.end(), {a, tag[i], c}); });
  }

  // gather to rank 0
  const int n[2] = {(int) mine.size(), (int) mytri.size()};
  std::vector<int> counts(2 * nprocs), dp(nprocs), dt(nprocs), op(nprocs), ot(nprocs);
  MPI_Gather(n, 2, MPI_INT, counts.data(), 2, MPI_INT, 0, world);
  if (me == 0) {
    for (int r = 0; r < nprocs; r++) {
      dp[r] = counts[2 * r];
      dt[r] = counts[2 * r + 1];
    }
    std::exclusive_scan(dp.begin(), dp.end(), op.begin(), 0);
    std::exclusive_scan(dt.begin(), dt.end(), ot.begin(), 0);
    pts_.resize(op.back() + dp.back());
    tris_.resize(ot.back() + dt.back());
  }
  MPI_Gatherv(mine.data(), n[0], MPI_DOUBLE, pts_.data(), dp.data(), op.data(), MPI_DOUBLE, 0,
              world);
  MPI_Gatherv(mytri.data(), n[1], MPI_LMP_TAGINT, tris_.data(), dt.data(), ot.data(),
              MPI_LMP_TAGINT, 0, world);

  const std::string name = step_filename();
  int ok = 1;
  std::string why;
  if (me == 0) {
    const double time = update->atime + (update->ntimestep - update->atimestep) * update->dt;
    // sort by atom ID
    const size_t np = pts_.size() / PT;
    std::vector<size_t> order(np);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return pts_[PT * a] < pts_[PT * b]; });
    std::vector<double> sorted(pts_.size());
    for (size_t k = 0; k < np; k++)
      std::copy(&pts_[PT * order[k]], &pts_[PT * order[k]] + PT, &sorted[PT * k]);
    std::vector<tagint> ids(np);
    for (size_t k = 0; k < np; k++) ids[k] = (tagint) sorted[PT * k];
    // triangle atom IDs -> point indices; triangles reaching outside the group are dropped
    std::vector<tagint> conn;
    conn.reserve(tris_.size());
    for (size_t t = 0; t + 2 < tris_.size(); t += 3) {
      tagint v[3];
      bool in = true;
      for (int k = 0; k < 3 && in; k++) {
        auto it = std::lower_bound(ids.begin(), ids.end(), tris_[t + k]);
        in = it != ids.end() && *it == tris_[t + k];
        if (in) v[k] = (tagint) (it - ids.begin());
      }
      if (in) conn.insert(conn.end(), v, v + 3);
    }
    FILE *test = fopen(name.c_str(), binary_ ? "wb" : "w");
    if (!test) {
      ok = 0;
      why = strerror(errno);
    } else {
      fclose(test);
      write_file(name, sorted, conn, time);
      if (pvd_) {
        const size_t slash = name.find_last_of('/');
        series_.emplace_back(time, slash == std::string::npos ? name : name.substr(slash + 1));
        write_pvd();
      }
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, world);
  if (!ok) {
    // only rank 0 knows why; every rank stops on the same condition
    if (me == 0) utils::logmesg(lmp, "Dump bloodlb/vtp: {}\n", why);
    error->all(FLERR, "Dump bloodlb/vtp: cannot open file '{}' (reason on the line above)", name);
  }
}

void DumpBloodlbVtp::write_file(const std::string &name, const std::vector<double> &pts,
                                const std::vector<tagint> &conn, double time)
{
  const size_t np = pts.size() / PT, nt = conn.size() / 3;
  FILE *fp = fopen(name.c_str(), binary_ ? "wb" : "w");
  // arrays in the order written: force, velocity, cell, id, points, connectivity, offsets
  struct Array {
    const char *name, *type;
    int ncomp;
    size_t count;    // values
  };
  const Array arr[7] = {{"force", "Float64", 3, 3 * np},      {"velocity", "Float64", 3, 3 * np},
                        {"cell", "Int64", 1, np},             {"id", "Int64", 1, np},
                        {"Points", "Float64", 3, 3 * np},     {"connectivity", "Int64", 1, 3 * nt},
                        {"offsets", "Int64", 1, nt}};
  // the k-th value of array a (doubles and int64 share 8 bytes)
  auto fvalue = [&](int a, size_t k) -> double {
    const size_t p = k / 3, d = k % 3;
    switch (a) {
      case 0: return pts[PT * p + 8 + d];
      case 1: return pts[PT * p + 5 + d];
      case 4: return pts[PT * p + 2 + d];
    }
    return 0.0;
  };
  auto ivalue = [&](int a, size_t k) -> int64_t {
    switch (a) {
      case 2: return (int64_t) pts[PT * k + 1];
      case 3: return (int64_t) pts[PT * k];
      case 5: return (int64_t) conn[k];
      case 6: return (int64_t) (3 * (k + 1));
    }
    return 0;
  };
  uint64_t offset[7], off = 0;
  for (int a = 0; a < 7; a++) {
    offset[a] = off;
    off += sizeof(uint64_t) + 8 * arr[a].count;
  }
  auto data_array = [&](int a, const char *indent) {
    std::string s = fmt::format("{}<DataArray type=\"{}\" Name=\"{}\"", indent, arr[a].type, arr[a].name);
    if (arr[a].ncomp > 1) s += fmt::format(" NumberOfComponents=\"{}\"", arr[a].ncomp);
    if (binary_) return s + fmt::format(" format=\"appended\" offset=\"{}\"/>\n", offset[a]);
    s += " format=\"ascii\">\n";
    std::string line;
    for (size_t k = 0; k < arr[a].count; k++) {
      line += arr[a].type[0] == 'F' ? fmt::format("{:.17g}", fvalue(a, k)) : fmt::format("{}", ivalue(a, k));
      line += (k % 9 == 8 || k + 1 == arr[a].count) ? "\n" : " ";
      if (line.size() > 4096) { s += line; line.clear(); }
    }
    return s + line + indent + "</DataArray>\n";
  };
  std::string s = fmt::format(
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"{}\" header_type=\"UInt64\">\n"
      "  <PolyData>\n"
      "    <FieldData>\n"
      "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:.17g}</DataArray>\n"
      "      <DataArray type=\"Int64\" Name=\"Step\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n"
      "    </FieldData>\n"
      "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n"
      "      <PointData Scalars=\"cell\" Vectors=\"force\">\n",
      little_endian() ? "LittleEndian" : "BigEndian", time, update->ntimestep, np, nt);
  for (int a = 0; a < 4; a++) s += data_array(a, "        ");
  s += "      </PointData>\n      <Points>\n";
  s += data_array(4, "        ");
  s += "      </Points>\n      <Polys>\n";
  s += data_array(5, "        ");
  s += data_array(6, "        ");
  s += "      </Polys>\n    </Piece>\n  </PolyData>\n";
  if (!binary_) {
    s += "</VTKFile>\n";
    fwrite(s.data(), 1, s.size(), fp);
    fclose(fp);
    return;
  }
  s += "  <AppendedData encoding=\"raw\">\n_";
  fwrite(s.data(), 1, s.size(), fp);
  std::vector<char> block;
  for (int a = 0; a < 7; a++) {
    const uint64_t bytes = 8 * arr[a].count;
    block.resize(sizeof(bytes) + bytes);
    std::memcpy(block.data(), &bytes, sizeof(bytes));
    char *q = block.data() + sizeof(bytes);
    for (size_t k = 0; k < arr[a].count; k++, q += 8) {
      if (arr[a].type[0] == 'F') {
        const double v = fvalue(a, k);
        std::memcpy(q, &v, 8);
      } else {
        const int64_t v = ivalue(a, k);
        std::memcpy(q, &v, 8);
      }
    }
    fwrite(block.data(), 1, block.size(), fp);
  }
  const char tail[] = "\n  </AppendedData>\n</VTKFile>\n";
  fwrite(tail, 1, sizeof(tail) - 1, fp);
  fclose(fp);
}

void DumpBloodlbVtp::write_pvd()
{
  FILE *fp = fopen(pvd_name_.c_str(), "w");
  if (!fp) {    // rank 0 only: the .vtp files are the output, the collection a convenience
    error->warning(FLERR, "Dump bloodlb/vtp: cannot write '{}': {}", pvd_name_, strerror(errno));
    return;
  }
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
                  "  <Collection>\n";
  for (const auto &e : series_)
    s += fmt::format("    <DataSet timestep=\"{:.17g}\" part=\"0\" file=\"{}\"/>\n", e.first, e.second);
  s += "  </Collection>\n</VTKFile>\n";
  fwrite(s.data(), 1, s.size(), fp);
  fclose(fp);
}
