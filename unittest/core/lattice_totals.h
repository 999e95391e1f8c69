// Test helpers: a block's total mass and momentum, from the lattice's own moments; and a random
// state near rest with a non-equilibrium part, so that collisions do real work.
#pragma once

#include "lattice.h"

#include <random>

inline void totals(const bloodlb::Lattice &L, double &m, double p[3])
{
  m = p[0] = p[1] = p[2] = 0.0;
  for (int k = 0; k < L.nz(); ++k)
    for (int j = 0; j < L.ny(); ++j)
      for (int i = 0; i < L.nx(); ++i) {
        double rho, jj[3];
        L.moments(L.idx(i, j, k), rho, jj);
        m += rho;
        for (int d = 0; d < 3; ++d) p[d] += jj[d];
      }
}

// equilibrium at density 1 + 0.05 U and velocity 0.05 U per component (U uniform in [-1, 1]),
// plus 1e-3 U on every moving population; any storage precision
inline void randomise_nonequilibrium(bloodlb::Lattice &L, unsigned seed)
{
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < L.nz(); ++k)
    for (int j = 0; j < L.ny(); ++j)
      for (int i = 0; i < L.nx(); ++i) {
        const double u[3] = {0.05 * U(gen), 0.05 * U(gen), 0.05 * U(gen)};
        L.set_equilibrium(i, j, k, 1.0 + 0.05 * U(gen), u);
        const std::size_t id = L.idx(i, j, k);
        for (int q = 1; q < bloodlb::Lattice::Q; ++q) L.set_population(q, id, L.population(q, id) + 1e-3 * U(gen));
      }
}
