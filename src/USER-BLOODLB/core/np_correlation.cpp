// Empirical NP diffusion tensor in sheared blood; equations in np_correlation.h and
// doc/np_correlation.rst.
#include "np_correlation.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace bloodlb {

namespace {
constexpr double PI = 3.14159265358979323846;

void require_positive(double v, const char *name)
{
  if (!(v > 0.0) || !std::isfinite(v)) {
    char buf[160];
    std::snprintf(buf, sizeof(buf), "np_correlation: %s must be positive and finite (got %g)",
                  name, v);
    throw std::invalid_argument(buf);
  }
}

// bounds are met within round-off: Ca_G of the paper's 10 1/s computed from mu, gdot, a2, G
// need not equal ca_min to the last bit
constexpr double SLACK = 1e-9;

void check(std::vector<NPRangeIssue> &out, const char *name, double v, double lo, double hi)
{
  if (v < lo * (1.0 - SLACK) || v > hi * (1.0 + SLACK)) out.push_back({name, v, lo, hi});
}
}    // namespace

NPCorrelationInput paper_scene_si(double shear_rate, double phi)
{
  NPCorrelationInput in;
  in.shear_rate = shear_rate;
  in.phi = phi;
  in.a1 = 50e-9;
  in.a2 = 2.9e-6;
  in.T = 310.0;
  in.kB = 1.380649e-23;
  in.mu = 1.2e-3;
  in.G = 6.3e-6;
  in.time_unit_s = 1.0;
  return in;
}

const char *branch_name(NPBranch b)
{
  switch (b) {
    case NPBranch::low: return "low";
    case NPBranch::high: return "high";
    default: return "brownian";
  }
}

std::string NPRangeIssue::describe() const
{
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%s = %.6g is %s the fitted range [%.6g, %.6g] by %.4g (%+.1f%%)",
                input.c_str(), value, value < lo ? "below" : "above", lo, hi, excess(),
                100.0 * relative());
  return buf;
}

std::string NPCorrelationResult::range_message() const
{
  if (outside.empty()) return "inside the fitted range";
  std::string s;
  for (const auto &i : outside) s += (s.empty() ? "" : "\n") + i.describe();
  return s;
}

void np_correlation_normalised(double phi, double pt, double ca, NPBranch branch,
                               const NPCorrelationConstants &c, double d[4])
{
  d[0] = d[1] = d[2] = 1.0;
  d[3] = 0.0;
  // no cells, no RBC-enhanced diffusion; also keeps phi^(negative exponent) of the zz high
  // branch at Ca_G > 2.555 (far outside the range) from producing inf at phi = 0
  if (phi == 0.0 || branch == NPBranch::brownian) return;
  if (branch == NPBranch::low) {
    // eqs. corr1-corr4, first lines: linear in phi Pe~
    d[0] += c.xx_l * phi * pt;
    d[1] += c.yy_l * phi * pt;
    d[2] += c.zz_l * phi * pt;
    d[3] = c.xy_l;
  } else {
    // eqs. corr1-corr4, second lines. The phi exponents equal 1 at Ca_G = 0.055, where the
    // C^h Ca_G^p factors also meet C^l (e.g. 2.86 * 0.055^0.8 = 0.281): the diagonal is
    // continuous across the switch. zz follows eq. corr3 (phi^(1.022 - 0.4 Ca_G)); eq. corr11
    // prints phi^(-0.4 Ca_G - 0.022), inconsistent with corr3 and discontinuous at the switch.
    d[0] += c.xx_h * std::pow(phi, ca + 0.945) * pt * std::pow(ca, 0.8);
    d[1] += c.yy_h * phi * pt * std::pow(ca, -0.3);
    d[2] += c.zz_h * std::pow(phi, 1.022 - 0.4 * ca) * pt * std::pow(ca, -0.2);
    d[3] = c.xy_h * phi * pt;
  }
}

NPCorrelationResult np_correlation(const NPCorrelationInput &in, const NPCorrelationConstants &c)
{
  require_positive(in.a1, "a1");
  require_positive(in.a2, "a2");
  require_positive(in.T, "T");
  require_positive(in.kB, "kB");
  require_positive(in.mu, "mu");
  require_positive(in.G, "G");
  if (!(in.phi >= 0.0 && in.phi < 1.0)) {
    char buf[128];
    std::snprintf(buf, sizeof(buf), "np_correlation: phi must be in [0, 1) (got %g)", in.phi);
    throw std::invalid_argument(buf);
  }
  if (!std::isfinite(in.shear_rate)) throw std::invalid_argument("np_correlation: shear_rate must be finite");

  NPCorrelationResult r;
  const double rate = std::fabs(in.shear_rate);
  r.D_B = in.kB * in.T / (6.0 * PI * in.mu * in.a1);
  r.Pe = rate * in.a1 * in.a1 / r.D_B;
  r.Pe_tilde = rate * in.a2 * in.a2 / r.D_B;
  r.Ca_G = in.mu * rate * in.a2 / in.G;
  r.size_ratio = in.a1 / in.a2;

  check(r.outside, "phi", in.phi, np_range::phi_min, np_range::phi_max);
  check(r.outside, "Ca_G", r.Ca_G, np_range::ca_min, np_range::ca_max);
  if (in.time_unit_s > 0.0)
    check(r.outside, "shear_rate", rate / in.time_unit_s, np_range::rate_min, np_range::rate_max);
  check(r.outside, "a1/a2", r.size_ratio, np_range::size_ratio_min, np_range::size_ratio_max);

  bool below = false;
  for (const auto &i : r.outside)
    if (i.input != "a1/a2" && i.value < i.lo) below = true;

  if (in.brownian_below && below)
    r.branch = NPBranch::brownian;
  else
    r.branch = r.Ca_G <= np_range::ca_switch * (1.0 + SLACK) ? NPBranch::low : NPBranch::high;

  double d[4];
  np_correlation_normalised(in.phi, r.Pe_tilde, r.Ca_G, r.branch, c, d);
  // the flow u = gdot y e_x mirrored (x -> -x) reverses gdot and D_xy, nothing else
  if (in.shear_rate < 0.0) d[3] = -d[3];
  r.Dxx_B = d[0];
  r.Dyy_B = d[1];
  r.Dzz_B = d[2];
  r.Dxy_B = d[3];
  r.Dxx = d[0] * r.D_B;
  r.Dyy = d[1] * r.D_B;
  r.Dzz = d[2] * r.D_B;
  r.Dxy = d[3] * r.D_B;
  return r;
}

}    // namespace bloodlb
