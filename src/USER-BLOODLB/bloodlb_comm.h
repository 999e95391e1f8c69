// The one MPI neighbour exchange of the package: a list of messages (peer, tag, buffer) posted
// as non-blocking receives and sends and waited for together. Tags are named here, one per
// kind of message, so that two exchanges in flight between the same ranks cannot be confused.
// MPI, no LAMMPS.
#pragma once

#include <mpi.h>

#include <cstddef>
#include <vector>

namespace bloodlb {

// A message between two ranks travels "up" (to the neighbour of higher grid coordinate) or
// "down"; the direction is part of the tag because with two ranks along a direction the lower
// and the upper neighbour are the same rank.
enum CommTag : int {
  TAG_FACE_UP = 100,               // populations, + 2*dim
  TAG_FACE_DOWN = 101,             // populations, + 2*dim
  TAG_LE_TO_BOTTOM = 200,          // Lees-Edwards image rows of the populations, top -> bottom
  TAG_LE_TO_TOP = 201,             // bottom -> top
  TAG_FIELD_FILL_UP = 300,         // halo-field fill, + 2*dim
  TAG_FIELD_FILL_DOWN = 301,       // + 2*dim
  TAG_FIELD_REDUCE_UP = 320,       // halo-field reduce, + 2*dim
  TAG_FIELD_REDUCE_DOWN = 321,     // + 2*dim
  TAG_FIELD_X_GATHER = 340,        // halo-field rows: each x rank's segment to the others
  TAG_FIELD_X_REDUCE = 341,        // and back to their owners
  TAG_FIELD_NEED_UP = 360,         // halo-field fill of the needed nodes only: the rows asked for, + 2*dim
  TAG_FIELD_NEED_DOWN = 361,       // + 2*dim
  TAG_FIELD_X_NEED = 380,          // the parts of rows asked of another x rank
};

inline int face_tag(int base, int dim) { return base + 2 * dim; }

class NeighbourExchange {
 public:
  explicit NeighbourExchange(MPI_Comm comm) : comm_(comm) {}
  // Buffers must stay valid and unchanged until wait(); n == 0 posts nothing.
  void recv(int peer, int tag, double *buf, std::size_t n)
  {
    if (n) MPI_Irecv(buf, (int) n, MPI_DOUBLE, peer, tag, comm_, next());
  }
  void send(int peer, int tag, const double *buf, std::size_t n)
  {
    if (n) MPI_Isend(buf, (int) n, MPI_DOUBLE, peer, tag, comm_, next());
  }
  void wait()
  {
    MPI_Waitall((int) reqs_.size(), reqs_.data(), MPI_STATUSES_IGNORE);
    reqs_.clear();
  }

 private:
  MPI_Comm comm_;
  std::vector<MPI_Request> reqs_;
  MPI_Request *next()
  {
    reqs_.emplace_back();
    return &reqs_.back();
  }
};

}    // namespace bloodlb
