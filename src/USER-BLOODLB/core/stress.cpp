#include "stress.h"

#include "lattice.h"

namespace bloodlb {

using namespace d3q19;

void node_viscous_stress(const double (&f)[Q], double omega, const double F[3], double sigma[6])
{
  static constexpr int A[6] = {0, 1, 2, 0, 0, 1}, B[6] = {0, 1, 2, 1, 2, 2};
  double rho = 0.0, j[3] = {0.0, 0.0, 0.0}, pi[6] = {0, 0, 0, 0, 0, 0};
  for (int q = 0; q < Q; ++q) {
    rho += f[q];
    for (int d = 0; d < 3; ++d) j[d] += f[q] * c[q][d];
    for (int m = 0; m < 6; ++m) pi[m] += f[q] * (c[q][A[m]] * c[q][B[m]]);
  }
  double u[3];
  for (int d = 0; d < 3; ++d) u[d] = (j[d] + 0.5 * F[d]) / rho;
  const double pref = -(1.0 - 0.5 * omega);
  for (int m = 0; m < 6; ++m) {
    const int a = A[m], b = B[m];
    const double eq = (a == b ? rho * cs2 : 0.0) + rho * u[a] * u[b];
    sigma[m] = pref * (pi[m] - eq + 0.5 * (u[a] * F[b] + u[b] * F[a]));
  }
}

void sum_viscous_stress(const Lattice &L, const Forcing &fc, double sum[6])
{
  for (int m = 0; m < 6; ++m) sum[m] = 0.0;
  double f[Q], s[6];
  for (int k = 0; k < L.nz(); ++k)
    for (int j = 0; j < L.ny(); ++j)
      for (int i = 0; i < L.nx(); ++i) {
        const std::size_t id = L.idx(i, j, k);
        for (int q = 0; q < Q; ++q) f[q] = L.population(q, L.idx(i - c[q][0], j - c[q][1], k - c[q][2]));
        double F[3];
        for (int d = 0; d < 3; ++d) F[d] = node_force(fc, L, d, i, j, k);    // uniform, field or chunks
        const double omega = fc.phase && fc.phase[id] ? fc.omega_in : fc.omega;
        node_viscous_stress(f, omega, F, s);
        for (int m = 0; m < 6; ++m) sum[m] += s[m];
      }
}

}    // namespace bloodlb
