/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: the layout of the package's own global restart sections (fix bloodlb/fluid, the
   store of compute msd/nonaffine), written and checked in one place.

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

#include <climits>
#include <cstdio>
#include <cstring>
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
  fwrite(meta.data(), sizeof(double), meta.size(), fp);
  fwrite(payload, sizeof(double), n_payload, fp);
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

}    // namespace bloodlb_restart
}    // namespace LAMMPS_NS

#endif
