// The paper's empirical correlation for the long-time nanoparticle (NP) diffusion tensor in
// sheared blood (section "Empirical correlations", eqs. corr1-corr4 and corr9-corr11, table
// tab:corr): D_ij/D_B as a function of haematocrit phi, rescaled Peclet number
// Pe~ = gdot a2^2 / D_B and RBC capillary number Ca_G = mu gdot a2 / G, with a low- and a
// high-shear branch. All inputs in any consistent units; see doc/np_correlation.rst.
#pragma once

#include <string>
#include <vector>

namespace bloodlb {

// Table tab:corr of the paper: C_ij^l (low shear) and C_ij^h (high shear).
struct NPCorrelationConstants {
  double xx_l = 0.281, xx_h = 2.86;
  double yy_l = 0.0432, yy_h = 0.0181;
  double zz_l = 0.0241, zz_h = 0.0135;
  double xy_l = 0.0, xy_h = -0.0332;
};

// Where the paper fitted the correlation. The paper states the shear-rate range twice: as
// 10 <= gdot <= 2000 1/s (switch at 100 1/s) and as 0.0055 <= Ca_G <= 1.10 (switch at 0.055),
// the Ca_G values being those shear rates for its scene (mu = 1.2 cP, a2 = 2.9 um,
// G = 6.3 uN/m) rounded. The unrounded values are used, so that both statements agree: with the
// rounded 0.055 the paper's own 100 1/s rows (low branch in its fig. corr) would fall in the
// high branch, and with 1.10 its 2000 1/s end would be outside.
namespace np_range {
  constexpr double phi_min = 0.1, phi_max = 0.4;
  constexpr double rate_min = 10.0, rate_switch = 100.0, rate_max = 2000.0;    // 1/s
  constexpr double ca_per_rate = 1.2e-3 * 2.9e-6 / 6.3e-6;    // s, the paper's scene
  constexpr double ca_min = ca_per_rate * rate_min;           // 0.0055238
  constexpr double ca_switch = ca_per_rate * rate_switch;     // 0.055238
  constexpr double ca_max = ca_per_rate * rate_max;           // 1.10476
  // NP sizes the paper tested (2 a1 = 50 ... 800 nm with a2 = 2.9 um, table tab:nexp2)
  constexpr double size_ratio_min = 25e-9 / 2.9e-6, size_ratio_max = 400e-9 / 2.9e-6;
}    // namespace np_range

struct NPCorrelationInput {
  double shear_rate = 0.0;    // gdot (1/time); its sign sets the sign of D_xy
  double phi = 0.0;           // haematocrit (RBC volume fraction), 0 <= phi < 1
  double a1 = 0.0;            // NP radius (length)
  double a2 = 0.0;            // RBC effective radius (length)
  double T = 0.0;             // temperature
  double kB = 0.0;            // Boltzmann constant (energy/temperature); kB T is all that is used
  double mu = 0.0;            // plasma viscosity (mass/(length time))
  double G = 0.0;             // membrane shear modulus (force/length)
  // seconds per time unit (1 for SI, 1e-6 for LAMMPS micro), to check the shear rate against
  // the paper's 10...2000 1/s; <= 0 means unknown, and only the dimensionless ranges are checked
  double time_unit_s = 0.0;
  // below the fitted range (phi < 0.1, or shear rate / Ca_G below it) return D_B I, as the
  // paper suggests for that regime, instead of extrapolating the correlation
  bool brownian_below = false;
};

enum class NPBranch { low, high, brownian };
const char *branch_name(NPBranch b);

// One input outside the range the correlation was fitted on.
struct NPRangeIssue {
  std::string input;       // "phi", "Ca_G", "shear_rate" (1/s) or "a1/a2"
  double value, lo, hi;    // the value and the fitted range
  // signed distance to the violated bound (negative below lo), absolute and relative
  double excess() const { return value < lo ? value - lo : value - hi; }
  double relative() const { return value < lo ? value / lo - 1.0 : value / hi - 1.0; }
  std::string describe() const;
};

struct NPCorrelationResult {
  double D_B = 0.0;         // kB T / (6 pi mu a1)
  double Pe = 0.0;          // |gdot| a1^2 / D_B
  double Pe_tilde = 0.0;    // |gdot| a2^2 / D_B
  double Ca_G = 0.0;        // mu |gdot| a2 / G
  double size_ratio = 0.0;  // a1 / a2
  NPBranch branch = NPBranch::low;
  double Dxx = 0, Dyy = 0, Dzz = 0, Dxy = 0;            // length^2/time
  double Dxx_B = 0, Dyy_B = 0, Dzz_B = 0, Dxy_B = 0;    // normalised by D_B
  std::vector<NPRangeIssue> outside;                     // empty: inside the fitted range
  bool inside() const { return outside.empty(); }
  std::string range_message() const;    // "inside ..." or one line per issue
};

// D_ij/D_B (xx, yy, zz, xy) from the dimensionless groups, for the given branch (low or high),
// shear rate taken positive. phi = 0 gives exactly the Brownian tensor (no cells).
void np_correlation_normalised(double phi, double pe_tilde, double ca_g, NPBranch branch,
                               const NPCorrelationConstants &c, double out[4]);

// The paper's scene in SI units: 100 nm NP (a1 = 50 nm), RBC effective radius 2.9 um, 310 K,
// plasma 1.2 cP, G = 6.3 uN/m; the tool's defaults.
NPCorrelationInput paper_scene_si(double shear_rate = 0.0, double phi = 0.0);

// The full evaluation: groups, branch (low for Ca_G <= ca_switch), tensor, range check.
// Throws std::invalid_argument naming the input if a1, a2, T, kB, mu or G is not positive
// (or not finite), phi is outside [0, 1) or the shear rate is not finite.
NPCorrelationResult np_correlation(const NPCorrelationInput &in,
                                   const NPCorrelationConstants &c = NPCorrelationConstants());

}    // namespace bloodlb
