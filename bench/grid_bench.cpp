// The fluid step on an MPI processor grid without LAMMPS: DistributedLattice's halo and
// Lees-Edwards exchange and the sweep, each grid given on the command line built in the same
// process and the grids alternating round by round, so that they see the same load. Per grid it
// prints the step split into its parts (wall seconds per step, the slowest rank's, and the
// sweep's thread CPU time), e.g. to see why one split is slower than another.
// Usage: mpirun -np P grid_bench nx ny nz steps rounds precision AxBxC [AxBxC ...]
// (precision fp64|fp32|fp32x; every grid must have A*B*C = P); numbers in doc/benchmarks.rst.
#include "bloodlb_grid.h"
#include "cpu_time.h"

#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

using namespace bloodlb;

namespace {

struct Result {
  double step = 1e300, sweep = 0, sweep_cpu = 0, self = 0, pack = 0, wait = 0, unpack = 0;
};

Decomposition make_decomposition(const int N[3], const int P[3], int me)
{
  Decomposition dec;
  for (int d = 0; d < 3; ++d) {
    dec.N[d] = N[d];
    dec.P[d] = P[d];
    dec.cut[d].resize(P[d] + 1);
    for (int c = 0; c <= P[d]; ++c) dec.cut[d][c] = (int) ((long) c * N[d] / P[d]);
  }
  dec.rank.resize((std::size_t) P[0] * P[1] * P[2]);
  for (std::size_t r = 0; r < dec.rank.size(); ++r) dec.rank[r] = (int) r;
  dec.loc[0] = me % P[0];
  dec.loc[1] = (me / P[0]) % P[1];
  dec.loc[2] = me / (P[0] * P[1]);
  return dec;
}

}    // namespace

int main(int argc, char **argv)
{
  MPI_Init(&argc, &argv);
  int me, np;
  MPI_Comm_rank(MPI_COMM_WORLD, &me);
  MPI_Comm_size(MPI_COMM_WORLD, &np);
  auto fail = [&](const char *msg) {
    if (me == 0) std::fprintf(stderr, "grid_bench: %s\n", msg);
    MPI_Finalize();
    return 1;
  };
  if (argc < 8) return fail("usage: grid_bench nx ny nz steps rounds fp64|fp32|fp32x|fp16 AxBxC [AxBxC ...]");
  const int N[3] = {std::atoi(argv[1]), std::atoi(argv[2]), std::atoi(argv[3])};
  const int steps = std::atoi(argv[4]), rounds = std::atoi(argv[5]);
  if (N[0] < 1 || N[1] < 1 || N[2] < 1 || steps < 1 || rounds < 1)
    return fail("nx ny nz steps rounds must be positive integers");
  Precision prec;
  if (!std::strcmp(argv[6], "fp64"))
    prec = Precision::FP64;
  else if (!std::strcmp(argv[6], "fp32"))
    prec = Precision::FP32;
  else if (!std::strcmp(argv[6], "fp32x"))
    prec = Precision::FP32X;
  else if (!std::strcmp(argv[6], "fp16"))
    prec = Precision::FP16;
  else
    return fail("precision must be fp64, fp32, fp32x or fp16");
  std::vector<std::string> names;
  std::vector<std::unique_ptr<DistributedLattice>> grids;
  for (int a = 7; a < argc; ++a) {
    int P[3];
    if (std::sscanf(argv[a], "%dx%dx%d", &P[0], &P[1], &P[2]) != 3 || P[0] < 1 || P[1] < 1 || P[2] < 1 ||
        P[0] * P[1] * P[2] != np || P[0] > N[0] || P[1] > N[1] || P[2] > N[2])
      return fail("a grid must be AxBxC with A*B*C = the number of ranks and at most one rank per node");
    names.push_back(argv[a]);
    grids.push_back(std::make_unique<DistributedLattice>(MPI_COMM_WORLD, make_decomposition(N, P, me), prec));
  }
  Forcing fc;
  fc.omega = 1.0 / 0.8;
  // a sheared box as in bench/run_fluid.py: image offset growing by U per step
  const double U = 0.0005 * N[1];
  std::vector<Result> best(grids.size());
  double offset = 0.3;
  for (int r = 0; r < rounds; ++r)
    for (std::size_t g = 0; g < grids.size(); ++g) {
      DistributedLattice &dl = *grids[g];
      dl.exchange(offset, U, &fc);    // warm-up
      dl.lattice().stream_collide(fc);
      dl.reset_times();
      MPI_Barrier(MPI_COMM_WORLD);
      double t_sweep = 0, c_sweep = 0;
      const double t0 = MPI_Wtime();
      for (int s = 0; s < steps; ++s) {
        offset += U;
        dl.exchange(offset, U, &fc);
        const double ts = MPI_Wtime(), cs = cpu_seconds();
        dl.lattice().stream_collide(fc);
        c_sweep += cpu_seconds() - cs;
        t_sweep += MPI_Wtime() - ts;
      }
      MPI_Barrier(MPI_COMM_WORLD);
      const double t_step = (MPI_Wtime() - t0) / steps;
      const ExchangeTimes &et = dl.times();
      // the slowest rank's parts
      double loc[6] = {t_sweep / steps, c_sweep / steps, et.self / steps, et.pack / steps, et.wait / steps,
                       et.unpack / steps},
             mx[6];
      MPI_Allreduce(loc, mx, 6, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
      if (t_step < best[g].step) best[g] = Result{t_step, mx[0], mx[1], mx[2], mx[3], mx[4], mx[5]};
    }
  if (me == 0) {
    const double nodes = (double) N[0] * N[1] * N[2];
    for (std::size_t g = 0; g < grids.size(); ++g) {
      const Result &b = best[g];
      std::printf("grid %dx%dx%d %s %s: mlups=%.1f step_ms=%.3f sweep_ms=%.3f sweep_cpu_ms=%.3f self_ms=%.3f "
                  "pack_ms=%.3f wait_ms=%.3f unpack_ms=%.3f\n",
                  N[0], N[1], N[2], argv[6], names[g].c_str(), nodes / b.step / 1e6, 1e3 * b.step, 1e3 * b.sweep,
                  1e3 * b.sweep_cpu, 1e3 * b.self, 1e3 * b.pack, 1e3 * b.wait, 1e3 * b.unpack);
    }
  }
  MPI_Finalize();
  return 0;
}
