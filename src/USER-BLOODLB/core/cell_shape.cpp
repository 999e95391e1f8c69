#include "cell_shape.h"

#include "membrane.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace bloodlb {
namespace cell_shape {

static_assert(sizeof(Moments) == MOMENTS_DOUBLES * sizeof(double), "Moments must be plain doubles");

void Moments::add_vertex(double m, const double r[3], const double u[3])
{
  mass += m;
  rr[0] += m * r[0] * r[0];
  rr[1] += m * r[1] * r[1];
  rr[2] += m * r[2] * r[2];
  rr[3] += m * r[0] * r[1];
  rr[4] += m * r[0] * r[2];
  rr[5] += m * r[1] * r[2];
  ang[0] += m * (r[1] * u[2] - r[2] * u[1]);
  ang[1] += m * (r[2] * u[0] - r[0] * u[2]);
  ang[2] += m * (r[0] * u[1] - r[1] * u[0]);
  nvertex += 1.0;
}

void Moments::add_triangle(const double p0[3], const double p1[3], const double p2[3])
{
  area += membrane::triangle_area(p0, p1, p2);
  const double v = membrane::triangle_volume(p0, p1, p2);
  volume += v;
  // tetrahedron (0, p0, p1, p2): integral x_i x_j dV = v/20 (sum_k p_ki p_kj + s_i s_j)
  const double s[3] = {p0[0] + p1[0] + p2[0], p0[1] + p1[1] + p2[1], p0[2] + p1[2] + p2[2]};
  static const int I[6] = {0, 1, 2, 0, 0, 1}, J[6] = {0, 1, 2, 1, 2, 2};
  for (int k = 0; k < 6; k++) {
    const int i = I[k], j = J[k];
    solid[k] += v / 20.0 * (p0[i] * p0[j] + p1[i] * p1[j] + p2[i] * p2[j] + s[i] * s[j]);
  }
}

void symmetric_eigen(const double s[6], double lam[3], double vec[9])
{
  double a[3][3] = {{s[0], s[3], s[4]}, {s[3], s[1], s[5]}, {s[4], s[5], s[2]}};
  double v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int sweep = 0; sweep < 50; sweep++) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-32 * diag || off == 0.0) break;
    for (int p = 0; p < 2; p++)
      for (int q = p + 1; q < 3; q++) {
        if (a[p][q] == 0.0) continue;
        // rotation that zeroes a[p][q] (Golub & Van Loan, symmetric Schur)
        const double tau = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (tau >= 0 ? 1.0 : -1.0) / (std::fabs(tau) + std::sqrt(1.0 + tau * tau));
        const double c = 1.0 / std::sqrt(1.0 + t * t), sn = t * c;
        for (int k = 0; k < 3; k++) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - sn * akq;
          a[k][q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 3; k++) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - sn * aqk;
          a[q][k] = sn * apk + c * aqk;
        }
        for (int k = 0; k < 3; k++) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - sn * vkq;
          v[k][q] = sn * vkp + c * vkq;
        }
      }
  }
  int idx[3] = {0, 1, 2};
  std::sort(idx, idx + 3, [&](int i, int j) { return a[i][i] > a[j][j]; });
  for (int k = 0; k < 3; k++) {
    lam[k] = a[idx[k]][idx[k]];
    for (int i = 0; i < 3; i++) vec[3 * i + k] = v[i][idx[k]];
  }
}

Shape shape(const Moments &m, ShapeFrom from)
{
  Shape sh{{0, 0, 0}, 0, 0, 0, 0};
  const bool vol = from == ShapeFrom::VOLUME;
  const double norm = vol ? m.volume : m.mass;
  if (!(norm > 0.0)) return sh;
  const double factor = vol ? 5.0 : 3.0;
  double s[6];
  for (int k = 0; k < 6; k++) s[k] = (vol ? m.solid[k] : m.rr[k]) / norm;
  double lam[3], vec[9];
  symmetric_eigen(s, lam, vec);
  for (int k = 0; k < 3; k++) sh.axes[k] = std::sqrt(factor * std::max(lam[k], 0.0));
  // xy block: 2x2 eigenproblem in closed form
  const double mean = 0.5 * (s[0] + s[1]), half = 0.5 * (s[0] - s[1]);
  const double rad = std::hypot(half, s[3]);
  sh.L = std::sqrt(factor * std::max(mean + rad, 0.0));
  sh.B = std::sqrt(factor * std::max(mean - rad, 0.0));
  sh.D = (sh.L + sh.B > 0.0) ? (sh.L - sh.B) / (sh.L + sh.B) : 0.0;
  // a round section has no long axis: 0 rather than the direction of round-off
  double th = rad > 1e-12 * mean ? 0.5 * std::atan2(s[3], half) : 0.0;    // in [-pi/2, pi/2]
  if (th <= -0.5 * M_PI) th += M_PI;
  sh.inclination = th;
  return sh;
}

bool rotation_rate(const Moments &m, double omega[3])
{
  const double *r = m.rr;
  const double I[3][3] = {{r[1] + r[2], -r[3], -r[4]},
                          {-r[3], r[0] + r[2], -r[5]},
                          {-r[4], -r[5], r[0] + r[1]}};
  // Cramer's rule; the cofactors are those of a symmetric matrix
  const double c00 = I[1][1] * I[2][2] - I[1][2] * I[2][1];
  const double c01 = I[1][2] * I[2][0] - I[1][0] * I[2][2];
  const double c02 = I[1][0] * I[2][1] - I[1][1] * I[2][0];
  const double c11 = I[0][0] * I[2][2] - I[0][2] * I[2][0];
  const double c12 = I[0][2] * I[1][0] - I[0][0] * I[1][2];
  const double c22 = I[0][0] * I[1][1] - I[0][1] * I[1][0];
  const double det = I[0][0] * c00 + I[0][1] * c01 + I[0][2] * c02;
  const double tr = I[0][0] + I[1][1] + I[2][2];
  if (!(det > 1e-12 * tr * tr * tr)) {
    omega[0] = omega[1] = omega[2] = 0.0;
    return false;
  }
  const double *L = m.ang;
  omega[0] = (c00 * L[0] + c01 * L[1] + c02 * L[2]) / det;
  omega[1] = (c01 * L[0] + c11 * L[1] + c12 * L[2]) / det;
  omega[2] = (c02 * L[0] + c12 * L[1] + c22 * L[2]) / det;
  return true;
}

void area_volume(const double *x, int nv, const int *tri, int nt, double &area, double &volume)
{
  double c[3] = {0, 0, 0};
  for (int v = 0; v < nv; v++)
    for (int d = 0; d < 3; d++) c[d] += x[3 * v + d] / nv;
  Moments m;
  for (int t = 0; t < nt; t++) {
    double p[3][3];
    for (int n = 0; n < 3; n++)
      for (int d = 0; d < 3; d++) p[n][d] = x[3 * tri[3 * t + n] + d] - c[d];
    m.add_triangle(p[0], p[1], p[2]);
  }
  area = m.area;
  volume = m.volume;
}

}    // namespace cell_shape
}    // namespace bloodlb
