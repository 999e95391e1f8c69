// The fluid kernel alone (core, no MPI, no LAMMPS), FP64 against FP32 storage (double arithmetic),
// FP32X (float arithmetic) and FP16 (binary16 storage, float arithmetic), alternating in one process and timed in thread CPU time, so a shared machine's time slicing drops out (memory
// contention does not). A block that fits in the caches gives the kernel's compute ceiling; a
// large one adds the memory traffic. The "sweep" line times stream_collide alone, without the
// periodic halo fill (which dominates small blocks). Usage: kernel_bench nx ny nz steps rounds; by hand
// (build/kernel_bench), numbers in doc/benchmarks.rst.
#include "cpu_time.h"
#include "lattice.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>

using namespace bloodlb;

int main(int argc, char **argv)
{
  if (argc != 6) {
    std::fprintf(stderr, "usage: kernel_bench nx ny nz steps rounds\n");
    return 1;
  }
  const int nx = std::atoi(argv[1]), ny = std::atoi(argv[2]), nz = std::atoi(argv[3]);
  const int steps = std::atoi(argv[4]), rounds = std::atoi(argv[5]);
  if (nx < 1 || ny < 1 || nz < 1 || steps < 1 || rounds < 1) {
    std::fprintf(stderr, "kernel_bench: every argument must be a positive integer\n");
    return 1;
  }
  constexpr int NP = 4;
  Lattice fp64(nx, ny, nz), fp32(nx, ny, nz, Precision::FP32), fp32x(nx, ny, nz, Precision::FP32X),
      fp16(nx, ny, nz, Precision::FP16);
  Lattice *lat[NP] = {&fp64, &fp32, &fp32x, &fp16};
  Forcing fc;
  fc.omega = 1.0 / 0.8;
  double best[NP] = {}, best_sweep[NP] = {};
  for (int r = 0; r < rounds; ++r)
    for (int p = 0; p < NP; ++p) {
      Lattice &L = *lat[p];
      L.set_x_wrap(true);    // one block holding the periodic x extent, as on one rank
      L.stream_collide(fc);
      const double t0 = cpu_seconds();
      double t_sweep = 0.0;    // the sweep alone, without the halo fill
      for (int s = 0; s < steps; ++s) {
        L.periodic_self(1);
        L.periodic_self(2);
        const double ts = cpu_seconds();
        L.stream_collide(fc);
        t_sweep += cpu_seconds() - ts;
      }
      const double updates = (double) nx * ny * nz * steps / 1e6;
      best[p] = std::max(best[p], updates / (cpu_seconds() - t0));
      best_sweep[p] = std::max(best_sweep[p], updates / t_sweep);
    }
  // ratio: fp32 / fp64, ratio_x: fp32x / fp64, ratio_h: fp16 / fp64, ratio_h_x: fp16 / fp32x
  std::printf("kernel %dx%dx%d: fp64_cpu_mlups=%.1f fp32_cpu_mlups=%.1f fp32x_cpu_mlups=%.1f fp16_cpu_mlups=%.1f "
              "ratio=%.2f ratio_x=%.2f ratio_h=%.2f ratio_h_x=%.2f streaming_stores=%d/%d/%d/%d\n",
              nx, ny, nz, best[0], best[1], best[2], best[3], best[1] / best[0], best[2] / best[0], best[3] / best[0],
              best[3] / best[2], (int) fp64.streaming_stores(), (int) fp32.streaming_stores(),
              (int) fp32x.streaming_stores(), (int) fp16.streaming_stores());
  std::printf("sweep %dx%dx%d: fp64_cpu_mlups=%.1f fp32_cpu_mlups=%.1f fp32x_cpu_mlups=%.1f fp16_cpu_mlups=%.1f "
              "ratio=%.2f ratio_x=%.2f ratio_h=%.2f ratio_h_x=%.2f\n",
              nx, ny, nz, best_sweep[0], best_sweep[1], best_sweep[2], best_sweep[3], best_sweep[1] / best_sweep[0],
              best_sweep[2] / best_sweep[0], best_sweep[3] / best_sweep[0], best_sweep[3] / best_sweep[2]);
  return 0;
}
