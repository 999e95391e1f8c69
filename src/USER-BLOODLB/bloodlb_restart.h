/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: the layout of the package's own restart data (the global sections of fix
   bloodlb/fluid and of the store of compute msd/nonaffine, the coefficients of the bond, angle
   and dihedral styles), written and checked in one place.

   A section is doubles: a header {magic, version, n_meta, n_payload, checksum}, then n_meta
   values describing what the state belongs to (grid, dx, dt, ...) and n_payload values of
   state. The checksum is FNV-1a 64 over the bytes of meta and payload, so a flipped byte or a
   section cut short is an ERROR before any value is used. LAMMPS broadcasts the section to
   every rank, so every check here gives the same answer on all ranks.
------------------------------------------------------------------------- */

#ifndef LMP_BLOODLB_RESTART_H
#define LMP_BLOODLB_RESTART_H

#include "checksum.h"
#include "error.h"
#include "utils.h"

#include <mpi.h>

#include <climits>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <string>
#include <vector>

namespace LAMMPS_NS {
namespace bloodlb_restart {

constexpr int HEADER = 5;

// bytes of a section with these counts (what write() stores before it, as LAMMPS expects)
inline double section_bytes(std::size_t n_meta, std::size_t n_payload)
{
  return (double) (HEADER + n_meta + n_payload) * sizeof(double);
}

// rank 0 only: the int size LAMMPS reads back, then the section
inline void write(FILE *fp, double magic, double version, const std::vector<double> &meta,
                  const double *payload, std::size_t n_payload)
{
  uint64_t h = bloodlb::fnv1a64(meta.data(), meta.size() * sizeof(double));
  h = bloodlb::fnv1a64(payload, n_payload * sizeof(double), h);
  double sum;
  std::memcpy(&sum, &h, sizeof(double));
  const double head[HEADER] = {magic, version, (double) meta.size(), (double) n_payload, sum};
  const int bytes = (int) section_bytes(meta.size(), n_payload);
  fwrite(&bytes, sizeof(int), 1, fp);
  fwrite(head, sizeof(double), HEADER, fp);
  // an empty vector's data() may be null, which fwrite must not get even for 0 items
  if (!meta.empty()) fwrite(meta.data(), sizeof(double), meta.size(), fp);
  if (n_payload) fwrite(payload, sizeof(double), n_payload, fp);
}

struct Section {
  const double *meta;
  std::size_t n_meta;
  const double *payload;
  std::size_t n_payload;
};

// Check magic, version and meta count; `who` starts every message (e.g. "Fix bloodlb/fluid
// fl"). The payload is not touched: its length and checksum are checked by verify().
inline Section open(Error *error, const std::string &who, const char *buf, double magic,
                    double version, std::size_t n_meta)
{
  const double *h = reinterpret_cast<const double *>(buf);
  if (h[0] != magic)
    error->all(FLERR, "{}: the restart section is not this style's state (the file is corrupted "
                      "or the fix ID belonged to another style)", who);
  if (h[1] != version)
    error->all(FLERR, "{}: the restart section has format version {}, this build reads version {}",
               who, h[1], version);
  if (h[2] != (double) n_meta || !(h[3] >= 0.0 && h[3] < 1e18))
    error->all(FLERR, "{}: the restart section's header is corrupted", who);
  return {h + HEADER, n_meta, h + HEADER + n_meta, (std::size_t) h[3]};
}

// the payload holds `expected` values and the checksum matches
inline void verify(Error *error, const std::string &who, const char *buf, const Section &s,
                   std::size_t expected)
{
  if (s.n_payload != expected)
    error->all(FLERR, "{}: the restart section holds {} values where this input needs {}", who,
               s.n_payload, expected);
  uint64_t h = bloodlb::fnv1a64(s.meta, s.n_meta * sizeof(double));
  h = bloodlb::fnv1a64(s.payload, s.n_payload * sizeof(double), h);
  uint64_t stored;
  std::memcpy(&stored, reinterpret_cast<const double *>(buf) + 4, sizeof(double));
  if (h != stored)
    error->all(FLERR, "{}: checksum mismatch in the restart section (stored {:016x}, computed "
                      "{:016x}): the restart file is corrupted", who, stored, h);
}

/* ----------------------------------------------------------------------
   Coefficient sections of the bond, angle and dihedral styles: LAMMPS hands the styles the
   file itself, so the arrays are followed by a trailer {magic, checksum} that read_coeffs
   checks on rank 0 and reports on all ranks.
------------------------------------------------------------------------- */

struct Block {
  void *data;
  std::size_t bytes;
};

inline void write_coeffs(FILE *fp, double magic, std::initializer_list<Block> blocks)
{
  uint64_t h = bloodlb::FNV1A64_OFFSET;
  for (const Block &b : blocks) {
    fwrite(b.data, 1, b.bytes, fp);
    h = bloodlb::fnv1a64(b.data, b.bytes, h);
  }
  double trailer[2] = {magic, 0.0};
  std::memcpy(&trailer[1], &h, sizeof(double));
  fwrite(trailer, sizeof(double), 2, fp);
}

inline void read_coeffs(Error *error, MPI_Comm world, int me, const std::string &who, FILE *fp,
                        double magic, std::initializer_list<Block> blocks)
{
  int bad = 0;
  if (me == 0) {
    uint64_t h = bloodlb::FNV1A64_OFFSET;
    for (const Block &b : blocks) {
      utils::sfread(FLERR, b.data, 1, b.bytes, fp, nullptr, error);
      h = bloodlb::fnv1a64(b.data, b.bytes, h);
    }
    double trailer[2];
    utils::sfread(FLERR, trailer, sizeof(double), 2, fp, nullptr, error);
    uint64_t stored;
    std::memcpy(&stored, &trailer[1], sizeof(double));
    bad = trailer[0] != magic ? 1 : (stored != h ? 2 : 0);
  }
  MPI_Bcast(&bad, 1, MPI_INT, 0, world);
  if (bad == 1)
    error->all(FLERR, "{}: the coefficients in the restart file are not this style's (the file is "
                      "corrupted or from an older version)", who);
  if (bad == 2)
    error->all(FLERR, "{}: checksum mismatch in the coefficients of the restart file: the file is "
                      "corrupted", who);
  for (const Block &b : blocks) MPI_Bcast(b.data, (int) b.bytes, MPI_BYTE, 0, world);
}

}    // namespace bloodlb_restart
}    // namespace LAMMPS_NS

#endif
