// The paper's empirical NP diffusion correlation (bloodlb::np_correlation): dimensionless groups
// of the paper's scene by hand, the scalings the paper states (linear in phi Pe~ at low shear,
// linear in Pe~ at fixed Ca_G, dimensional RESID independent of NP size, the phi and Ca_G
// exponents of eqs. corr1-corr3), the branch switch and its continuity, the range flags, the
// dimensional form eq. corr9 with the M tensor of eqs. corr10/corr11, units invariance, and the
// paper's public simulation rows within their scatter about the correlation.
#include "np_correlation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

using namespace bloodlb;

namespace {
constexpr double PI = 3.14159265358979323846;

// paper_scene_si written out again in LAMMPS micro units (um, us, pg), independently of it:
// kB in pg um^2/(us^2 K), mu in pg/(um us),
// G in pg/us^2, rate in 1/us
NPCorrelationInput scene_micro(double rate_per_s, double phi)
{
  NPCorrelationInput in;
  in.shear_rate = rate_per_s * 1e-6;
  in.phi = phi;
  in.a1 = 0.05;
  in.a2 = 2.9;
  in.T = 310.0;
  in.kB = 1.380649e-8;
  in.mu = 1.2;
  in.G = 6.3e-3;
  in.time_unit_s = 1e-6;
  return in;
}

double resid(const NPCorrelationResult &r, int c)
{
  const double d[4] = {r.Dxx_B - 1.0, r.Dyy_B - 1.0, r.Dzz_B - 1.0, r.Dxy_B};
  return d[c];
}

// d ln(RESID_c) / d ln(x) by central differences, x changed through `set`
template <class F> double log_slope(NPCorrelationInput in, int c, F set, double x)
{
  const double h = 1e-5;
  set(in, x * std::exp(h));
  const double up = std::log(std::fabs(resid(np_correlation(in), c)));
  set(in, x * std::exp(-h));
  const double dn = std::log(std::fabs(resid(np_correlation(in), c)));
  return (up - dn) / (2.0 * h);
}

bool has_issue(const NPCorrelationResult &r, const std::string &name)
{
  for (const auto &i : r.outside)
    if (i.input == name) return true;
  return false;
}

// The public rows of the paper's table tab:srht (../shared/reference/paper-diffusion-table-public.csv),
// as printed: gamma_dot [1/s], phi, a1/a2, N_RBC, N_NP, Pe, Ca_G, D_xx, D_yy, D_zz, D_xy (/ D_B).
const char *PUBLIC_ROWS = R"(10,0.0,0.017,0,5000,0.0066,0.0055,1.0,1.0,1.0,0.0
10,0.1,0.017,52,5000,0.0066,0.0055,1.4,1.1,1.1,0.05
10,0.2,0.017,104,5000,0.0066,0.0055,2.5,1.1,1.2,0.03
10,0.3,0.017,156,5000,0.0066,0.0055,2.6,1.1,1.3,0.05
10,0.4,0.017,208,5000,0.0066,0.0055,3.2,1.2,1.4,0.03
30,0.0,0.017,0,5000,0.020,0.017,1.0,1.0,1.0,0.0
30,0.1,0.017,52,5000,0.020,0.017,2.6,1.3,1.2,-0.1
30,0.2,0.017,104,5000,0.020,0.017,4.8,1.6,1.3,-0.2
30,0.3,0.017,156,5000,0.020,0.017,6.7,1.9,1.5,-0.2
30,0.4,0.017,208,5000,0.020,0.017,7.2,2.0,1.8,-0.4
100,0.0,0.017,0,5000,0.066,0.055,1.1,1.0,1.1,0.0
100,0.1,0.017,52,5000,0.066,0.055,7.3,1.9,1.6,-0.6
100,0.2,0.017,104,5000,0.066,0.055,14.5,2.9,2.0,-1.0
100,0.3,0.017,156,5000,0.066,0.055,18.9,3.7,3.1,-1.3
100,0.4,0.017,208,5000,0.066,0.055,29.2,4.1,3.8,-2.0
1000,0.0,0.017,0,5000,0.66,0.55,1.0,1.0,1.0,0.0
1000,0.1,0.017,52,5000,0.66,0.55,73.8,7.0,8.1,-10.1
1000,0.2,0.017,104,5000,0.66,0.55,211.1,12.5,10.5,-14.9
1000,0.3,0.017,156,5000,0.66,0.55,674.2,19.1,16.1,-26.9
1000,0.4,0.017,208,5000,0.66,0.55,2095.9,23.2,18.8,-38.1
10000,0.0,0.017,0,5000,6.60,5.52,1.1,1.0,1.0,0.0
10000,0.1,0.017,52,5000,6.60,5.52,606.7,40.9,77.3,-73.1
10000,0.2,0.017,104,5000,6.60,5.52,1363.7,44.9,86.4,-81.8
10000,0.3,0.017,156,5000,6.60,5.52,2788.5,64.0,110.8,-138.0
10000,0.4,0.017,208,5000,6.60,5.52,7575.6,80.4,120.3,-220.9
)";

std::vector<std::vector<std::string>> public_rows()
{
  std::vector<std::vector<std::string>> rows;
  std::istringstream all(PUBLIC_ROWS);
  std::string line;
  while (std::getline(all, line)) {
    std::vector<std::string> f;
    std::istringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (f.size() == 11) rows.push_back(f);
  }
  return rows;
}

// half a unit in the last printed digit of a decimal string, e.g. "0.0066" -> 5e-5
double half_ulp(const std::string &s)
{
  const auto dot = s.find('.');
  const int decimals = dot == std::string::npos ? 0 : int(s.size() - dot - 1);
  return 0.5 * std::pow(10.0, -decimals);
}
}    // namespace

// D_B = kB T / (6 pi mu a1) = 3.78 um^2/s for the paper's NP (formulas.md), and the table's
// Pe, Ca_G and a1/a2 columns for every row to their printed digits.
TEST(NPCorrelation, SceneGroupsByHand)
{
  const auto r = np_correlation(paper_scene_si(1000.0, 0.2));
  const double DB = 1.380649e-23 * 310.0 / (6.0 * PI * 1.2e-3 * 50e-9);
  EXPECT_NEAR(r.D_B, DB, 1e-15 * DB);
  EXPECT_NEAR(r.D_B * 1e12, 3.78, 0.005);    // um^2/s, as printed in formulas.md
  EXPECT_NEAR(r.Pe_tilde, 1000.0 * 2.9e-6 * 2.9e-6 / DB, 1e-12 * r.Pe_tilde);
  EXPECT_NEAR(r.Pe_tilde / r.Pe, (2.9e-6 / 50e-9) * (2.9e-6 / 50e-9), 1e-9);    // eq. Pemod
  EXPECT_NEAR(r.Ca_G, 1.2e-3 * 1000.0 * 2.9e-6 / 6.3e-6, 1e-15);
  for (const auto &f : public_rows()) {
    const auto q = np_correlation(paper_scene_si(std::stod(f[0]), std::stod(f[1])));
    EXPECT_NEAR(q.size_ratio, std::stod(f[2]), half_ulp(f[2]) * 1.0001) << "a1/a2, row " << f[0] << "," << f[1];
    // the 10^4 1/s rows print Pe = 6.60 for 6.606 (ten times the 1000 1/s value, 0.66):
    // allow 0.2% besides the last digit
    EXPECT_NEAR(q.Pe, std::stod(f[5]), std::max(half_ulp(f[5]) * 1.0001, 2e-3 * q.Pe)) << "Pe, row " << f[0] << "," << f[1];
    EXPECT_NEAR(q.Ca_G, std::stod(f[6]), half_ulp(f[6]) * 1.0001) << "Ca_G, row " << f[0] << "," << f[1];
  }
}

// Table tab:corr evaluated by hand at one point per branch.
TEST(NPCorrelation, ValuesByHand)
{
  // low: 100 1/s, phi = 0.3 -> 1 + C^l phi Pe~
  auto r = np_correlation(paper_scene_si(100.0, 0.3));
  ASSERT_EQ(r.branch, NPBranch::low);
  const double pt = r.Pe_tilde;
  EXPECT_DOUBLE_EQ(r.Dxx_B, 1.0 + 0.281 * 0.3 * pt);
  EXPECT_DOUBLE_EQ(r.Dyy_B, 1.0 + 0.0432 * 0.3 * pt);
  EXPECT_DOUBLE_EQ(r.Dzz_B, 1.0 + 0.0241 * 0.3 * pt);
  EXPECT_EQ(r.Dxy_B, 0.0);
  // high: 1000 1/s, phi = 0.3
  r = np_correlation(paper_scene_si(1000.0, 0.3));
  ASSERT_EQ(r.branch, NPBranch::high);
  const double ca = r.Ca_G, p = r.Pe_tilde;
  EXPECT_NEAR(r.Dxx_B, 1.0 + 2.86 * std::pow(0.3, ca + 0.945) * p * std::pow(ca, 0.8), 1e-12 * r.Dxx_B);
  EXPECT_NEAR(r.Dyy_B, 1.0 + 0.0181 * 0.3 * p / std::pow(ca, 0.3), 1e-12 * r.Dyy_B);
  EXPECT_NEAR(r.Dzz_B, 1.0 + 0.0135 * std::pow(0.3, 1.022 - 0.4 * ca) * p / std::pow(ca, 0.2), 1e-12 * r.Dzz_B);
  EXPECT_NEAR(r.Dxy_B, -0.0332 * 0.3 * p, 1e-12 * std::fabs(r.Dxy_B));
  EXPECT_DOUBLE_EQ(r.Dxx, r.Dxx_B * r.D_B);
  EXPECT_DOUBLE_EQ(r.Dxy, r.Dxy_B * r.D_B);
}

// Eqs. corr1-corr4 with table tab:corr, worked out by hand (python, double precision) for the
// paper's scene (2 a1 = 100 nm, a2 = 2.9 um, 310 K, 1.2 mPa s, G = 6.3 uN/m) at points away from
// the branch switch, written here as numbers: D_xx/D_B, D_yy/D_B, D_zz/D_B, D_xy/D_B.
TEST(NPCorrelation, PointsByHand)
{
  struct Point {
    double rate, phi, d[4];
  };
  const Point pts[] = {
      {10.0, 0.1, {1.624467316, 1.096003516, 1.053557517, 0.0}},                      // Pe~ 22.22, Ca_G 0.0055
      {30.0, 0.25, {5.683504869, 1.720026371, 1.401681378, 0.0}},                     // Pe~ 66.67, Ca_G 0.0166
      {60.0, 0.4, {15.98721558, 3.304084388, 2.285380411, 0.0}},                      // Pe~ 133.3, Ca_G 0.0331
      {300.0, 0.15, {56.03657905, 4.103748314, 3.103609252, -3.320121601}},           // Pe~ 666.7, Ca_G 0.166
      {1000.0, 0.2, {356.0880122, 10.61258858, 10.3063882, -14.756096}},              // Pe~ 2222, Ca_G 0.552
      {1800.0, 0.35, {1487.854811, 26.38453178, 29.07214638, -46.48170241}}};         // Pe~ 4000, Ca_G 0.994
  for (const auto &p : pts) {
    const auto r = np_correlation(scene_micro(p.rate, p.phi));
    const double got[4] = {r.Dxx_B, r.Dyy_B, r.Dzz_B, r.Dxy_B};
    for (int c = 0; c < 4; ++c) {
      // the hand values carry 10 significant digits
      if (p.d[c] == 0.0)
        EXPECT_EQ(got[c], 0.0) << p.rate << " 1/s, phi " << p.phi << ", component " << c;
      else
        EXPECT_NEAR(got[c], p.d[c], 1e-8 * std::fabs(p.d[c])) << p.rate << " 1/s, phi " << p.phi << ", component " << c;
    }
  }
}

// Low shear: every RESID is linear in phi and in the shear rate (eqs. corr1-corr4, first lines).
TEST(NPCorrelation, LowBranchLinearInPhiAndShear)
{
  for (int c = 0; c < 3; ++c) {
    const double base = resid(np_correlation(paper_scene_si(20.0, 0.15)), c);
    EXPECT_NEAR(resid(np_correlation(paper_scene_si(20.0, 0.30)), c), 2.0 * base, 1e-12 * base);
    EXPECT_NEAR(resid(np_correlation(paper_scene_si(40.0, 0.15)), c), 2.0 * base, 1e-12 * base);
    EXPECT_NEAR(resid(np_correlation(paper_scene_si(80.0, 0.30)), c), 8.0 * base, 1e-12 * base);
  }
}

// The paper's central scaling (section "Relevant length scale"): the dimensional RESID
// D_ij - D_B delta_ij ~ phi gdot a2^2 M does not depend on the NP size, in either branch.
TEST(NPCorrelation, DimensionalResidIndependentOfNPSize)
{
  for (double rate : {30.0, 1000.0}) {
    auto in = paper_scene_si(rate, 0.3);
    const auto r0 = np_correlation(in);
    in.a1 = 200e-9;
    const auto r1 = np_correlation(in);
    EXPECT_NEAR(r1.D_B, r0.D_B / 4.0, 1e-12 * r0.D_B);
    EXPECT_NEAR(r1.Dxx - r1.D_B, r0.Dxx - r0.D_B, 1e-12 * r0.Dxx);
    EXPECT_NEAR(r1.Dyy - r1.D_B, r0.Dyy - r0.D_B, 1e-12 * r0.Dyy);
    EXPECT_NEAR(r1.Dzz - r1.D_B, r0.Dzz - r0.D_B, 1e-12 * r0.Dzz);
    EXPECT_NEAR(r1.Dxy, r0.Dxy, 1e-12 * std::fabs(r0.Dxy) + 1e-30);
  }
}

// Fixed Ca_G (G scaled with the shear rate, as in table tab:nexp1): linear in Pe~ (fig. Ca).
TEST(NPCorrelation, LinearInPeAtFixedCa)
{
  auto in = paper_scene_si(1000.0, 0.4);
  const auto r0 = np_correlation(in);
  in.shear_rate = 3000.0;
  in.G = 3.0 * 6.3e-6;
  in.time_unit_s = 0.0;    // 3000 1/s is outside the paper's rates; only Ca_G matters here
  const auto r1 = np_correlation(in);
  ASSERT_NEAR(r1.Ca_G, r0.Ca_G, 1e-14);
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(resid(r1, c), 3.0 * resid(r0, c), 1e-11 * std::fabs(resid(r0, c)));
}

// D^R ~ phi^p1 Pe~ Ca_G^p2 with the exponents printed in eqs. corr1-corr4 (high branch):
// d ln RESID / d ln phi = p1 and d ln RESID / d ln Ca_G (G varied, Pe~ fixed) = p2 + Ca ln(phi) dp1/dCa.
TEST(NPCorrelation, HighBranchExponents)
{
  for (double rate : {300.0, 1000.0, 2000.0}) {
    for (double phi : {0.15, 0.25, 0.35}) {
      const auto in = paper_scene_si(rate, phi);
      const double ca = np_correlation(in).Ca_G;
      auto set_phi = [](NPCorrelationInput &q, double v) { q.phi = v; };
      EXPECT_NEAR(log_slope(in, 0, set_phi, phi), ca + 0.945, 1e-6);
      EXPECT_NEAR(log_slope(in, 1, set_phi, phi), 1.0, 1e-6);
      EXPECT_NEAR(log_slope(in, 2, set_phi, phi), 1.022 - 0.4 * ca, 1e-6);
      EXPECT_NEAR(log_slope(in, 3, set_phi, phi), 1.0, 1e-6);
      // Ca_G through 1/G: d ln Ca = -d ln G
      auto set_invG = [](NPCorrelationInput &q, double v) { q.G = 1.0 / v; };
      const double invG = 1.0 / in.G;
      EXPECT_NEAR(log_slope(in, 0, set_invG, invG), 0.8 + ca * std::log(phi), 1e-6);
      EXPECT_NEAR(log_slope(in, 1, set_invG, invG), -0.3, 1e-6);
      EXPECT_NEAR(log_slope(in, 2, set_invG, invG), -0.2 - 0.4 * ca * std::log(phi), 1e-6);
      EXPECT_NEAR(log_slope(in, 3, set_invG, invG), 0.0, 1e-6);
    }
  }
  // at fixed G, D_yy^R ~ gdot^0.7: the sublinear cross-stream scaling of the conclusions
  auto set_rate = [](NPCorrelationInput &q, double v) { q.shear_rate = v; };
  EXPECT_NEAR(log_slope(paper_scene_si(1000.0, 0.3), 1, set_rate, 1000.0), 0.7, 1e-6);
}

// The switch: 100 1/s is the low branch (fig. corr: "gdot <= 100 1/s"), just above is high; the
// diagonal is continuous across it (C^h Ca_G^p meets C^l to their 3 printed digits, and the
// phi exponents of corr1/corr3 are 1 there); D_xy jumps from C_xy^l = 0 to C_xy^h phi Pe~.
TEST(NPCorrelation, BranchSwitchAndContinuity)
{
  EXPECT_EQ(np_correlation(paper_scene_si(100.0, 0.2)).branch, NPBranch::low);
  EXPECT_EQ(np_correlation(paper_scene_si(100.0 * (1 + 1e-6), 0.2)).branch, NPBranch::high);
  EXPECT_EQ(np_correlation(paper_scene_si(99.0, 0.2)).branch, NPBranch::low);
  EXPECT_NEAR(np_range::ca_switch, 0.055, 0.0005);    // the paper's 0.055, rounded
  for (double phi : {0.1, 0.2, 0.3, 0.4}) {
    const auto lo = np_correlation(paper_scene_si(100.0, phi));
    const auto hi = np_correlation(paper_scene_si(100.0 * (1 + 1e-6), phi));
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(resid(hi, c) / resid(lo, c), 1.0, 0.005) << "component " << c;
    EXPECT_EQ(lo.Dxy_B, 0.0);
    ASSERT_EQ(hi.branch, NPBranch::high);
    EXPECT_NEAR(hi.Dxy_B, -0.0332 * phi * hi.Pe_tilde, 1e-9 * std::fabs(hi.Dxy_B));
  }
  // eq. corr11 prints M_zz^h = C/(phi^(2 Ca + 0.11) Ca)^0.2, i.e. phi^(-0.4 Ca - 0.022), against
  // corr3's phi^(1.022 - 0.4 Ca) / phi: that version jumps by phi^-0.044 (10% at phi = 0.1) at the
  // switch, which is why the code follows corr3
  const double ca = np_range::ca_switch, phi = 0.1;
  const double printed = 0.0135 / std::pow(std::pow(phi, 2 * ca + 0.11) * ca, 0.2);
  EXPECT_GT(printed / 0.0241, 1.08);
  EXPECT_NEAR(0.0135 * std::pow(phi, 0.022 - 0.4 * ca) / std::pow(ca, 0.2) / 0.0241, 1.0, 0.005);
}

// Eq. corr9: D = D_B I + phi gdot a2^2 M^q, with M^l and M^h of eqs. corr10/corr11 (zz as in corr3).
TEST(NPCorrelation, DimensionalFormWithM)
{
  for (double rate : {10.0, 50.0, 100.0, 500.0, 2000.0}) {
    for (double phi : {0.1, 0.25, 0.4}) {
      const auto in = paper_scene_si(rate, phi);
      const auto r = np_correlation(in);
      const double ca = in.mu * rate * in.a2 / in.G;
      double M[4];
      if (rate <= 100.0) {
        M[0] = 0.281, M[1] = 0.0432, M[2] = 0.0241, M[3] = 0.0;
      } else {
        M[0] = 2.86 * std::pow(phi, ca - 0.055) * std::pow(ca, 0.8);
        M[1] = 0.0181 / std::pow(ca, 0.3);
        M[2] = 0.0135 / std::pow(std::pow(phi, 2 * ca - 0.11) * ca, 0.2);
        M[3] = -0.0332;
      }
      const double s = phi * rate * in.a2 * in.a2;
      const double kBT = in.kB * in.T;
      const double DB = kBT / (6 * PI * in.mu * in.a1);
      EXPECT_NEAR(r.Dxx, DB + s * M[0], 1e-9 * r.Dxx) << rate << " " << phi;
      EXPECT_NEAR(r.Dyy, DB + s * M[1], 1e-9 * r.Dyy) << rate << " " << phi;
      EXPECT_NEAR(r.Dzz, DB + s * M[2], 1e-9 * r.Dzz) << rate << " " << phi;
      EXPECT_NEAR(r.Dxy, s * M[3], 1e-9 * r.Dxx) << rate << " " << phi;
    }
  }
}

// D_xy < 0 throughout the high branch (flow-contraction direction, as the paper notes); the
// mirrored flow (gdot -> -gdot) flips D_xy and nothing else.
TEST(NPCorrelation, OffDiagonalSign)
{
  for (double rate = 101.0; rate <= 2000.0; rate *= 1.3)
    for (double phi : {0.1, 0.2, 0.3, 0.4}) EXPECT_LT(np_correlation(paper_scene_si(rate, phi)).Dxy, 0.0);
  const auto p = np_correlation(paper_scene_si(1000.0, 0.3));
  const auto m = np_correlation(paper_scene_si(-1000.0, 0.3));
  EXPECT_EQ(m.Dxy, -p.Dxy);
  EXPECT_EQ(m.Dxx, p.Dxx);
  EXPECT_EQ(m.Dyy, p.Dyy);
  EXPECT_EQ(m.Dzz, p.Dzz);
  EXPECT_EQ(m.Ca_G, p.Ca_G);
  EXPECT_EQ(m.range_message(), p.range_message());
}

// SI and LAMMPS micro units (um, us, pg) give the same groups, the same normalised tensor, the
// dimensional tensor scaled by 1e12 um^2/m^2 * 1e-6 s/us, and the same range verdict.
TEST(NPCorrelation, UnitsInvariance)
{
  for (double rate : {5.0, 30.0, 100.0, 1000.0, 5000.0}) {
    for (double phi : {0.05, 0.2, 0.4}) {
      const auto s = np_correlation(paper_scene_si(rate, phi));
      const auto u = np_correlation(scene_micro(rate, phi));
      EXPECT_NEAR(u.Pe_tilde, s.Pe_tilde, 1e-12 * s.Pe_tilde);
      EXPECT_NEAR(u.Ca_G, s.Ca_G, 1e-12 * s.Ca_G);
      EXPECT_EQ(u.branch, s.branch);
      EXPECT_NEAR(u.Dxx_B, s.Dxx_B, 1e-12 * s.Dxx_B);
      EXPECT_NEAR(u.Dzz_B, s.Dzz_B, 1e-12 * s.Dzz_B);
      EXPECT_NEAR(u.Dxy_B, s.Dxy_B, 1e-12 * s.Dxx_B);
      EXPECT_NEAR(u.Dxx, s.Dxx * 1e6, 1e-12 * u.Dxx);
      EXPECT_NEAR(u.Dyy, s.Dyy * 1e6, 1e-12 * u.Dyy);
      EXPECT_NEAR(u.Dxy, s.Dxy * 1e6, 1e-12 * u.Dxx);
      ASSERT_EQ(u.outside.size(), s.outside.size()) << rate << " " << phi;
      for (std::size_t i = 0; i < u.outside.size(); ++i) EXPECT_EQ(u.outside[i].input, s.outside[i].input);
    }
  }
}

TEST(NPCorrelation, RangeFlags)
{
  // the paper's ends are inside
  for (double rate : {10.0, 100.0, 2000.0})
    for (double phi : {0.1, 0.4}) EXPECT_TRUE(np_correlation(paper_scene_si(rate, phi)).inside()) << rate << " " << phi;
  // phi below and above, with the amount
  auto r = np_correlation(paper_scene_si(1000.0, 0.05));
  ASSERT_EQ(r.outside.size(), 1u);
  EXPECT_EQ(r.outside[0].input, "phi");
  EXPECT_NEAR(r.outside[0].excess(), -0.05, 1e-15);
  EXPECT_NEAR(r.outside[0].relative(), -0.5, 1e-14);
  EXPECT_NE(r.range_message().find("phi = 0.05 is below"), std::string::npos) << r.range_message();
  r = np_correlation(paper_scene_si(1000.0, 0.45));
  ASSERT_EQ(r.outside.size(), 1u);
  EXPECT_NEAR(r.outside[0].excess(), 0.05, 1e-15);
  // shear rate above: both Ca_G and the rate in 1/s; without a time unit only Ca_G
  r = np_correlation(paper_scene_si(2001.0, 0.3));
  EXPECT_TRUE(has_issue(r, "Ca_G"));
  EXPECT_TRUE(has_issue(r, "shear_rate"));
  auto in = paper_scene_si(9.0, 0.3);
  in.time_unit_s = 0.0;
  r = np_correlation(in);
  ASSERT_EQ(r.outside.size(), 1u);
  EXPECT_EQ(r.outside[0].input, "Ca_G");
  EXPECT_LT(r.outside[0].excess(), 0.0);
  // a stiffer membrane keeps Ca_G inside at 3000 1/s, but that rate was never simulated
  in = paper_scene_si(3000.0, 0.3);
  in.G *= 2.0;
  r = np_correlation(in);
  ASSERT_EQ(r.outside.size(), 1u);
  EXPECT_EQ(r.outside[0].input, "shear_rate");
  EXPECT_NEAR(r.outside[0].excess(), 1000.0, 1e-9);
  // NP size outside the tested 50...800 nm diameters
  in = paper_scene_si(1000.0, 0.3);
  in.a1 = 10e-9;
  EXPECT_TRUE(has_issue(np_correlation(in), "a1/a2"));
  in.a1 = 500e-9;
  EXPECT_TRUE(has_issue(np_correlation(in), "a1/a2"));
}

// Below the range: extrapolation by default (continuous, -> D_B I as phi or gdot -> 0), or
// D_B I on request (the paper's suggestion). Above the range only the flag changes.
TEST(NPCorrelation, BelowRange)
{
  auto in = paper_scene_si(5.0, 0.3);
  auto r = np_correlation(in);
  EXPECT_EQ(r.branch, NPBranch::low);
  EXPECT_GT(r.Dxx_B, 1.0);
  in.brownian_below = true;
  r = np_correlation(in);
  EXPECT_EQ(r.branch, NPBranch::brownian);
  EXPECT_EQ(r.Dxx, r.D_B);
  EXPECT_EQ(r.Dzz, r.D_B);
  EXPECT_EQ(r.Dxy, 0.0);
  in = paper_scene_si(1000.0, 0.0);
  in.brownian_below = true;
  EXPECT_EQ(np_correlation(in).branch, NPBranch::brownian);
  in.brownian_below = false;
  r = np_correlation(in);    // phi = 0: no cells, Brownian in any branch
  EXPECT_EQ(r.Dxx_B, 1.0);
  EXPECT_EQ(r.Dxy_B, 0.0);
  r = np_correlation(paper_scene_si(0.0, 0.3));
  EXPECT_EQ(r.Dxx_B, 1.0);
  EXPECT_EQ(r.Dxy_B, 0.0);
  // far above, phi = 0 would be phi^(negative) in zz: still finite
  in = paper_scene_si(1e5, 0.0);
  r = np_correlation(in);
  EXPECT_EQ(r.Dzz_B, 1.0);
  // above the range with brownian_below: still the correlation
  in = paper_scene_si(5000.0, 0.3);
  in.brownian_below = true;
  EXPECT_EQ(np_correlation(in).branch, NPBranch::high);
}

TEST(NPCorrelation, BadInputNamed)
{
  const char *names[] = {"a1", "a2", "T", "kB", "mu", "G"};
  for (int k = 0; k < 6; ++k) {
    for (double bad : {0.0, -1.0, std::nan("")}) {
      auto in = paper_scene_si(1000.0, 0.2);
      double *field[] = {&in.a1, &in.a2, &in.T, &in.kB, &in.mu, &in.G};
      *field[k] = bad;
      try {
        np_correlation(in);
        ADD_FAILURE() << names[k] << " = " << bad << " accepted";
      } catch (const std::invalid_argument &e) {
        EXPECT_NE(std::string(e.what()).find(std::string(names[k]) + " must be"), std::string::npos) << e.what();
      }
    }
  }
  for (double bad : {-0.1, 1.0, 1.5}) {
    auto in = paper_scene_si(1000.0, bad);
    EXPECT_THROW(np_correlation(in), std::invalid_argument);
  }
  auto in = paper_scene_si(INFINITY, 0.2);
  EXPECT_THROW(np_correlation(in), std::invalid_argument);
}

// The paper's public rows against the correlation. Tolerance: the measured value gets 2 sigma,
// sigma = 5% (the table's stated standard deviation) + 0.05 (half its last printed digit); the
// RBC-enhanced part D_ij/D_B - delta_ij must then lie within a factor 2 of the correlation's,
// which is the scatter of these rows about the paper's own fit (worst raw: D_xx at 1000 1/s,
// phi = 0.4, measured/correlation = 2.09; at phi = 0.1, 0.58). Where C_xy^l = 0 ("small
// magnitude"), |D_xy/D_B| must stay below 10% of the D_xx RESID (+2 sigma). Rows outside the
// range (phi = 0, 10^4 1/s) must be flagged; phi = 0 must be Brownian within 2 sigma.
namespace {
struct TableCheck {
  int inside_rows = 0, failures = 0;
  double worst = 1.0;    // worst RESID factor where the correlation's RESID >= 1 D_B
};

TableCheck check_public_rows(const NPCorrelationConstants &k, bool print)
{
  const char *comp[] = {"xx", "yy", "zz", "xy"};
  TableCheck t;
  if (print) std::printf("  gdot  phi branch | D/D_B measured, correlation, RESID ratio (xx yy zz xy)\n");
  for (const auto &f : public_rows()) {
    const double rate = std::stod(f[0]), phi = std::stod(f[1]);
    const auto r = np_correlation(paper_scene_si(rate, phi), k);
    const double pred[4] = {r.Dxx_B, r.Dyy_B, r.Dzz_B, r.Dxy_B};
    if (print) std::printf("%6.0f %4.1f %6s |", rate, phi, branch_name(r.branch));
    for (int c = 0; c < 4; ++c) {
      const double m = std::stod(f[7 + c]), delta = c < 3 ? 1.0 : 0.0;
      const double sig = 0.05 * std::fabs(m) + 0.05;
      const double rm = m - delta, rp = pred[c] - delta;
      if (print) std::printf(" %8.2f %8.2f %6.2f", m, pred[c], rp != 0 ? rm / rp : NAN);
      bool ok = true;
      if (phi == 0.0) {
        ok = std::fabs(m - pred[c]) <= 2 * sig;
      } else if (!r.inside()) {
        continue;
      } else if (rp == 0.0) {
        ok = std::fabs(m) <= 0.1 * (r.Dxx_B - 1.0) + 2 * sig;
      } else {
        const double lo = std::min(rp / 2.0, rp * 2.0), hi = std::max(rp / 2.0, rp * 2.0);
        ok = rm >= lo - 2 * sig && rm <= hi + 2 * sig;
        if (std::fabs(rp) >= 1.0) t.worst = std::max(t.worst, std::max(rm / rp, rp / rm));
      }
      if (!ok) {
        ++t.failures;
        if (print) ADD_FAILURE() << "row " << rate << " 1/s, phi " << phi << ": D" << comp[c] << "/D_B measured " << m
                                 << ", correlation " << pred[c];
      }
    }
    if (print) std::printf("  %s\n", r.inside() ? "" : "(outside)");
    if (phi > 0.0 && r.inside()) ++t.inside_rows;
    if (print && rate > 2000.0) {
      EXPECT_TRUE(has_issue(r, "Ca_G"));
      EXPECT_TRUE(has_issue(r, "shear_rate"));
    }
    if (print && phi == 0.0) {
      EXPECT_TRUE(has_issue(r, "phi"));
    }
  }
  return t;
}
}    // namespace

TEST(NPCorrelation, PublicTableRows)
{
  const auto t = check_public_rows(NPCorrelationConstants(), true);
  EXPECT_EQ(t.inside_rows, 16);    // 10, 30, 100, 1000 1/s x phi = 0.1 ... 0.4
  EXPECT_EQ(t.failures, 0);
  // the rows scatter about the paper's own fit by up to this factor; the constants themselves are
  // pinned by PointsByHand, and PublicTableRejectsWrongConstants shows the band still has teeth
  std::printf("  worst RESID factor inside the range (RESID >= 1 D_B): %.2f\n", t.worst);
}

// The tolerance has teeth: any one constant of table tab:corr (but C_xy^l = 0) off by a factor 3
// either way fails some public row.
TEST(NPCorrelation, PublicTableRejectsWrongConstants)
{
  const NPCorrelationConstants k0;
  double NPCorrelationConstants::*members[] = {
      &NPCorrelationConstants::xx_l, &NPCorrelationConstants::xx_h, &NPCorrelationConstants::yy_l,
      &NPCorrelationConstants::yy_h, &NPCorrelationConstants::zz_l, &NPCorrelationConstants::zz_h,
      &NPCorrelationConstants::xy_h};
  for (auto m : members) {
    for (double f : {3.0, 1.0 / 3.0}) {
      NPCorrelationConstants k = k0;
      k.*m *= f;
      EXPECT_GT(check_public_rows(k, false).failures, 0) << "constant " << (k0.*m) << " times " << f;
    }
  }
}
