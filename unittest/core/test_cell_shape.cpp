// cell_shape: equivalent ellipsoid, Taylor deformation and inclination of affinely deformed
// sphere meshes, rigid rotation rate, and area/volume of icospheres against exact values.
#include "cell_shape.h"
#include "rbc_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace bloodlb;
using cell_shape::Moments;
using cell_shape::ShapeFrom;

namespace {

// icosphere scaled to semi-axes (a, b, c), turned by phi about z, then about x by psi
Moments ellipsoid(const mesh::TriMesh &m, double a, double b, double c, double phi,
                  double psi = 0.0, const double omega[3] = nullptr)
{
  const int nv = m.nv();
  std::vector<double> x(3 * nv);
  for (int v = 0; v < nv; v++) {
    const double *p = m.pos(v);
    const double s[3] = {a * p[0], b * p[1], c * p[2]};
    const double r1[3] = {std::cos(phi) * s[0] - std::sin(phi) * s[1],
                          std::sin(phi) * s[0] + std::cos(phi) * s[1], s[2]};
    x[3 * v] = r1[0];
    x[3 * v + 1] = std::cos(psi) * r1[1] - std::sin(psi) * r1[2];
    x[3 * v + 2] = std::sin(psi) * r1[1] + std::cos(psi) * r1[2];
  }
  Moments mo;
  for (int v = 0; v < nv; v++) {
    const double *r = &x[3 * v];
    double u[3] = {0, 0, 0};
    if (omega) {
      u[0] = omega[1] * r[2] - omega[2] * r[1];
      u[1] = omega[2] * r[0] - omega[0] * r[2];
      u[2] = omega[0] * r[1] - omega[1] * r[0];
    }
    mo.add_vertex(1.5, r, u);
  }
  for (int t = 0; t < m.nt(); t++)
    mo.add_triangle(&x[3 * m.tri[3 * t]], &x[3 * m.tri[3 * t + 1]], &x[3 * m.tri[3 * t + 2]]);
  return mo;
}

}    // namespace

// The icosphere's vertex set has icosahedral symmetry, so its second-moment tensor is exactly
// isotropic (no other symmetric tensor is invariant under that group): an affine image of it
// has <r r^T> = A A^T / 3 exactly, and the axes, D and inclination come out to round-off.
TEST(CellShape, EllipsoidFromVerticesExact)
{
  const mesh::TriMesh m = mesh::icosphere(6);
  const double a = 4.0, b = 2.5, c = 1.5;
  for (double deg : {-80.0, -30.0, 0.0, 17.0, 45.0, 89.0}) {
    const double phi = deg * M_PI / 180.0;
    const Moments mo = ellipsoid(m, a, b, c, phi);
    const cell_shape::Shape s = cell_shape::shape(mo, ShapeFrom::VERTICES);
    EXPECT_NEAR(s.axes[0], a, 1e-12);
    EXPECT_NEAR(s.axes[1], b, 1e-12);
    EXPECT_NEAR(s.axes[2], c, 1e-12);
    EXPECT_NEAR(s.L, a, 1e-12);
    EXPECT_NEAR(s.B, b, 1e-12);
    EXPECT_NEAR(s.D, (a - b) / (a + b), 1e-13);
    EXPECT_NEAR(s.inclination, phi, 1e-12) << deg;
  }
}

// The solid: the icosphere polyhedron's second moment per volume is isotropic too, but equals
// rho^2/5 with rho < 1: for a star-shaped solid with radial function R(u) <= 1,
// int r^2 dV / V = (3/5) int R^5 / int R^3 <= 3/5, and >= 3/5 r_in^2 when it contains the ball
// of its inradius r_in. So the axes are a rho, b rho, c rho with r_in <= rho < 1, and D and the
// inclination are exact.
TEST(CellShape, EllipsoidFromVolume)
{
  const mesh::TriMesh m = mesh::icosphere(6);
  const double a = 4.0, b = 2.5, c = 1.5, phi = 0.3;
  const Moments mo = ellipsoid(m, a, b, c, phi);
  const cell_shape::Shape s = cell_shape::shape(mo, ShapeFrom::VOLUME);
  const Moments unit = ellipsoid(m, 1, 1, 1, 0);
  const double rho = cell_shape::shape(unit, ShapeFrom::VOLUME).axes[0];
  double r_in = 1.0;
  for (int t = 0; t < m.nt(); t++) {
    const double *p = m.pos(m.tri[3 * t]), *q = m.pos(m.tri[3 * t + 1]), *r = m.pos(m.tri[3 * t + 2]);
    const double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, v[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
    const double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    r_in = std::min(r_in, (n[0] * p[0] + n[1] * p[1] + n[2] * p[2]) / std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
  }
  EXPECT_LT(rho, 1.0);
  EXPECT_GE(rho, r_in);
  EXPECT_NEAR(s.axes[0], a * rho, 1e-12);
  EXPECT_NEAR(s.axes[1], b * rho, 1e-12);
  EXPECT_NEAR(s.axes[2], c * rho, 1e-12);
  EXPECT_NEAR(s.D, (a - b) / (a + b), 1e-13);
  EXPECT_NEAR(s.inclination, phi, 1e-12);
  // volume of the affine image: a b c times the unit polyhedron's
  EXPECT_NEAR(mo.volume, a * b * c * unit.volume, 1e-12 * mo.volume);
}

// A tilt out of the xy plane: the 3D axes are still a, b, c; the xy block is the projection's
TEST(CellShape, OutOfPlaneTilt)
{
  const mesh::TriMesh m = mesh::icosphere(4);
  const double a = 3.0, b = 2.0, c = 1.0, psi = 0.4;
  const cell_shape::Shape s = cell_shape::shape(ellipsoid(m, a, b, c, 0.0, psi), ShapeFrom::VERTICES);
  EXPECT_NEAR(s.axes[0], a, 1e-12);
  EXPECT_NEAR(s.axes[1], b, 1e-12);
  EXPECT_NEAR(s.axes[2], c, 1e-12);
  // turned about x: the xy section's y semi-axis is sqrt(b^2 cos^2 + c^2 sin^2)
  EXPECT_NEAR(s.L, a, 1e-12);
  EXPECT_NEAR(s.B, std::sqrt(b * b * std::cos(psi) * std::cos(psi) + c * c * std::sin(psi) * std::sin(psi)), 1e-12);
  EXPECT_NEAR(s.inclination, 0.0, 1e-12);
}

TEST(CellShape, SphereHasNoDeformation)
{
  const cell_shape::Shape s = cell_shape::shape(ellipsoid(mesh::icosphere(3), 2, 2, 2, 0.7), ShapeFrom::VERTICES);
  EXPECT_NEAR(s.D, 0.0, 1e-14);
  EXPECT_NEAR(s.L, 2.0, 1e-12);
  EXPECT_EQ(s.inclination, 0.0);
}

// Rigid rotation about any axis: omega recovered to round-off, for any shape
TEST(CellShape, RigidRotationExact)
{
  const mesh::TriMesh m = mesh::icosphere(5);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int k = 0; k < 5; k++) {
    const double w[3] = {U(rng), U(rng), U(rng)};
    const Moments mo = ellipsoid(m, 4.0, 2.0, 1.0, U(rng), U(rng), w);
    double omega[3];
    ASSERT_TRUE(cell_shape::rotation_rate(mo, omega));
    for (int d = 0; d < 3; d++) EXPECT_NEAR(omega[d], w[d], 1e-13);
  }
  // no motion: zero; collinear points: refused
  double omega[3];
  ASSERT_TRUE(cell_shape::rotation_rate(ellipsoid(m, 1, 1, 1, 0), omega));
  EXPECT_EQ(omega[2], 0.0);
  Moments line;
  const double r1[3] = {1, 0, 0}, r2[3] = {-1, 0, 0}, u[3] = {0, 1, 0};
  line.add_vertex(1, r1, u);
  line.add_vertex(1, r2, u);
  EXPECT_FALSE(cell_shape::rotation_rate(line, omega));
}

// Icosahedron inscribed in the unit sphere: area 5 sqrt(3) e^2, volume 5 (3 + sqrt 5) e^3 / 12
// with edge e = 4 / sqrt(10 + 2 sqrt 5); finer icospheres converge to 4 pi and 4 pi / 3 at
// second order in the edge length (error ratio ~4 per doubled frequency).
TEST(CellShape, IcosphereAreaVolume)
{
  const mesh::TriMesh ico = mesh::icosphere(1);
  double A, V;
  cell_shape::area_volume(ico.x.data(), ico.nv(), ico.tri.data(), ico.nt(), A, V);
  const double e = 4.0 / std::sqrt(10.0 + 2.0 * std::sqrt(5.0));
  EXPECT_NEAR(A, 5.0 * std::sqrt(3.0) * e * e, 1e-13);
  EXPECT_NEAR(V, 5.0 * (3.0 + std::sqrt(5.0)) * e * e * e / 12.0, 1e-13);
  double prevA = 0.0, prevV = 0.0;
  for (int n : {4, 8, 16}) {
    const mesh::TriMesh m = mesh::icosphere(n);
    cell_shape::area_volume(m.x.data(), m.nv(), m.tri.data(), m.nt(), A, V);
    const double eA = 4.0 * M_PI - A, eV = 4.0 * M_PI / 3.0 - V;
    EXPECT_GT(eA, 0.0);
    EXPECT_GT(eV, 0.0);
    if (prevA > 0.0) {
      EXPECT_NEAR(prevA / eA, 4.0, 0.2) << n;
      EXPECT_NEAR(prevV / eV, 4.0, 0.2) << n;
    }
    prevA = eA;
    prevV = eV;
  }
  // inverted triangles: negative volume
  mesh::TriMesh inv = ico;
  for (int t = 0; t < inv.nt(); t++) std::swap(inv.tri[3 * t + 1], inv.tri[3 * t + 2]);
  cell_shape::area_volume(inv.x.data(), inv.nv(), inv.tri.data(), inv.nt(), A, V);
  EXPECT_LT(V, 0.0);
}

TEST(CellShape, EigenOfGeneralMatrix)
{
  const double s[6] = {2.0, 3.0, 5.0, 0.7, -0.4, 1.1};
  double lam[3], vec[9];
  cell_shape::symmetric_eigen(s, lam, vec);
  const double A[3][3] = {{s[0], s[3], s[4]}, {s[3], s[1], s[5]}, {s[4], s[5], s[2]}};
  EXPECT_GE(lam[0], lam[1]);
  EXPECT_GE(lam[1], lam[2]);
  EXPECT_NEAR(lam[0] + lam[1] + lam[2], 10.0, 1e-13);
  for (int k = 0; k < 3; k++)
    for (int i = 0; i < 3; i++) {
      double av = 0.0;
      for (int j = 0; j < 3; j++) av += A[i][j] * vec[3 * j + k];
      EXPECT_NEAR(av, lam[k] * vec[3 * i + k], 1e-13);
    }
}
