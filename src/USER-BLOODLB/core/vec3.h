// The 3-vector arithmetic shared by the core and the membrane/NP styles, on plain double[3]
// (the layout of LAMMPS's x and f rows). Header-only and inline: each function is the same
// expression, in the same order, as the copies it replaced, so results are bitwise unchanged.
#pragma once

#include <cmath>

namespace bloodlb {
namespace vec3 {

inline void sub(const double a[3], const double b[3], double r[3])
{
  r[0] = a[0] - b[0];
  r[1] = a[1] - b[1];
  r[2] = a[2] - b[2];
}
inline double dot(const double a[3], const double b[3])
{
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline void cross(const double a[3], const double b[3], double r[3])
{
  r[0] = a[1] * b[2] - a[2] * b[1];
  r[1] = a[2] * b[0] - a[0] * b[2];
  r[2] = a[0] * b[1] - a[1] * b[0];
}
inline void scale(double s, const double a[3], double r[3])
{
  r[0] = s * a[0];
  r[1] = s * a[1];
  r[2] = s * a[2];
}
inline double norm(const double a[3]) { return std::sqrt(dot(a, a)); }
// |a - b|
inline double distance(const double a[3], const double b[3])
{
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}
// (b - a) x (c - a): twice the area vector of the triangle (a, b, c)
inline void tri_cross(const double a[3], const double b[3], const double c[3], double w[3])
{
  double u[3], v[3];
  sub(b, a, u);
  sub(c, a, v);
  cross(u, v, w);
}
// a / |a| in place (no guard: the callers normalise non-zero vectors)
inline void normalise(double a[3])
{
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  a[0] /= n;
  a[1] /= n;
  a[2] /= n;
}

}    // namespace vec3
}    // namespace bloodlb
