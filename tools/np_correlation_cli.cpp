// np_correlation_cli: evaluate bloodlb::np_correlation from the command line (SI defaults =
// the paper's scene) and print every result as key=value, one per line. Used by
// tools/np_correlation.py --cli and by the python-vs-C++ cross-check test.
// Exit status: 0 ok, 1 bad input, 3 outside the fitted range with --strict.
#include "np_correlation.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

using bloodlb::NPCorrelationInput;
using bloodlb::paper_scene_si;

static void usage()
{
  std::fprintf(stderr,
               "usage: np_correlation_cli --shear-rate G --phi P [--a1 m] [--a2 m] [--T K] [--kB J/K]\n"
               "                          [--mu Pa.s] [--G N/m] [--time-unit-s s] [--brownian-below] [--strict]\n");
}

int main(int argc, char **argv)
{
  NPCorrelationInput in = paper_scene_si();
  bool strict = false, have_rate = false, have_phi = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](double &dst) {
      if (i + 1 >= argc) throw std::invalid_argument("missing value after " + a);
      char *end = nullptr;
      dst = std::strtod(argv[++i], &end);
      if (end == argv[i] || *end != '\0') throw std::invalid_argument("bad number for " + a + ": " + argv[i]);
    };
    try {
      if (a == "--shear-rate") value(in.shear_rate), have_rate = true;
      else if (a == "--phi") value(in.phi), have_phi = true;
      else if (a == "--a1") value(in.a1);
      else if (a == "--a2") value(in.a2);
      else if (a == "--T") value(in.T);
      else if (a == "--kB") value(in.kB);
      else if (a == "--mu") value(in.mu);
      else if (a == "--G") value(in.G);
      else if (a == "--time-unit-s") value(in.time_unit_s);
      else if (a == "--brownian-below") in.brownian_below = true;
      else if (a == "--strict") strict = true;
      else if (a == "-h" || a == "--help") { usage(); return 0; }
      else throw std::invalid_argument("unknown argument " + a);
    } catch (const std::exception &e) {
      std::fprintf(stderr, "ERROR: %s\n", e.what());
      usage();
      return 1;
    }
  }
  if (!have_rate || !have_phi) {
    std::fprintf(stderr, "ERROR: --shear-rate and --phi are required\n");
    usage();
    return 1;
  }
  bloodlb::NPCorrelationResult r;
  try {
    r = bloodlb::np_correlation(in);
  } catch (const std::exception &e) {
    std::fprintf(stderr, "ERROR: %s\n", e.what());
    return 1;
  }
  std::printf("D_B=%.17g\nPe=%.17g\nPe_tilde=%.17g\nCa_G=%.17g\na1_over_a2=%.17g\nbranch=%s\n", r.D_B, r.Pe,
              r.Pe_tilde, r.Ca_G, r.size_ratio, bloodlb::branch_name(r.branch));
  std::printf("Dxx=%.17g\nDyy=%.17g\nDzz=%.17g\nDxy=%.17g\n", r.Dxx, r.Dyy, r.Dzz, r.Dxy);
  std::printf("Dxx_over_DB=%.17g\nDyy_over_DB=%.17g\nDzz_over_DB=%.17g\nDxy_over_DB=%.17g\n", r.Dxx_B, r.Dyy_B,
              r.Dzz_B, r.Dxy_B);
  std::printf("inside=%d\n", r.inside() ? 1 : 0);
  for (const auto &i : r.outside) {
    std::printf("outside=%s %.17g %.17g %.17g\n", i.input.c_str(), i.value, i.lo, i.hi);
    std::fprintf(stderr, "WARNING: %s\n", i.describe().c_str());
  }
  return (strict && !r.inside()) ? 3 : 0;
}
