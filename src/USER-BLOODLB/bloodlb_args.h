/* -*- c++ -*- ----------------------------------------------------------
   BloodLB: the one argument parser of every style of the package (fix bloodlb/fluid, np,
   morse, cell, bond wlc/pow, angle bloodlb/area, dihedral bloodlb/bending).

   Every bad argument is one LAMMPS ERROR in one wording,
     <Style>: '<keyword>' expects <what>, got '<text>'
   and style arguments are the same on every rank, so error->all is safe here.
   Numbers are strict: the whole word must parse, be finite and in range; integers are
   integers ("1.5" and "2x" are errors, not 1 and 2).
------------------------------------------------------------------------- */

#ifndef LMP_BLOODLB_ARGS_H
#define LMP_BLOODLB_ARGS_H

#include "error.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <set>
#include <string>

namespace LAMMPS_NS {
namespace bloodlb_args {

// an interval of admissible values; the description is what the message says is expected
struct Range {
  double lo, hi;
  bool lo_open, hi_open;
  std::string what() const
  {
    const double inf = std::numeric_limits<double>::infinity();
    auto num = [](double v) { return fmt::format("{}", v); };
    if (lo == -inf && hi == inf) return "a number";
    if (hi == inf) {
      if (lo == 0.0 && lo_open) return "a positive number";
      return "a number " + std::string(lo_open ? "> " : ">= ") + num(lo);
    }
    if (lo == -inf) return "a number " + std::string(hi_open ? "< " : "<= ") + num(hi);
    return "a number in " + std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) +
        (hi_open ? ")" : "]");
  }
  bool contains(double v) const
  {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};

constexpr double INF = std::numeric_limits<double>::infinity();
inline Range any() { return {-INF, INF, true, true}; }
inline Range positive() { return {0.0, INF, true, true}; }
inline Range nonnegative() { return {0.0, INF, false, true}; }
inline Range above(double lo) { return {lo, INF, true, true}; }
inline Range between(double lo, double hi, bool lo_open, bool hi_open)
{
  return {lo, hi, lo_open, hi_open};
}

class Parser {
 public:
  // style as the message starts, e.g. "Fix bloodlb/fluid"
  Parser(Error *error, std::string style) : error_(error), style_(std::move(style)) {}

  [[noreturn]] void fail(const std::string &msg) const { error_->all(FLERR, style_ + ": " + msg); }

  // <key> expects <what>, got '<text>'
  [[noreturn]] void expects(const std::string &key, const std::string &what, const char *text) const
  {
    fail(fmt::format("'{}' expects {}, got '{}'", key, what, text));
  }

  double real(const std::string &key, const char *s, const Range &r = any(),
              const char *note = nullptr) const
  {
    char *end = nullptr;
    errno = 0;
    const double v = std::strtod(s, &end);
    // strtod accepts "nan", "inf" and hex floats; the first two are refused by isfinite
    if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v) || !r.contains(v))
      expects(key, note ? r.what() + " (" + note + ")" : r.what(), s);
    return v;
  }

  int integer(const std::string &key, const char *s, long lo, long hi = INT_MAX) const
  {
    char *end = nullptr;
    errno = 0;
    const long v = std::strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
      if (hi == INT_MAX)
        expects(key, lo == 1 ? std::string("a positive integer") : fmt::format("an integer >= {}", lo), s);
      expects(key, fmt::format("an integer in [{}, {}]", lo, hi), s);
    }
    return (int) v;
  }

  // index of s in words, or the error listing them
  int choice(const std::string &key, const char *s, std::initializer_list<const char *> words) const
  {
    int i = 0;
    for (const char *w : words) {
      if (strcmp(s, w) == 0) return i;
      ++i;
    }
    expects(key, join(words, "or"), s);
  }

  // keyword arg[iarg] needs n values after it (names: what they are, for the message); each
  // keyword may be given once
  void need(int iarg, int narg, char **arg, int n, const char *names = nullptr)
  {
    const std::string key = arg[iarg];
    if (!seen_.insert(key).second) fail(fmt::format("'{}' is given twice", key));
    const int have = narg - iarg - 1;
    if (have < n)
      fail(fmt::format("'{}' expects {} value{}{}, got {}", key, n, n > 1 ? "s" : "",
                       names ? std::string(" (") + names + ")" : std::string(),
                       have > 0 ? fmt::format("only {}", have) : std::string("nothing")));
  }

  [[noreturn]] void unknown(const char *key, std::initializer_list<const char *> keywords) const
  {
    fail(fmt::format("unknown keyword '{}' (expected {})", key, join(keywords, "or")));
  }

  // a style that takes no arguments (command: how it is written, for the message)
  void none(int narg, char **arg, int first, const char *command) const
  {
    if (narg > first)
      fail(fmt::format("takes no arguments ('{}'), got '{}' (argument {})", command, arg[first],
                       first + 1));
  }

  bool given(const std::string &key) const { return seen_.count(key) > 0; }

  static std::string join(std::initializer_list<const char *> words, const char *last)
  {
    std::string s;
    int i = 0;
    const int n = (int) words.size();
    for (const char *w : words) {
      if (i > 0) s += (i == n - 1) ? std::string(" ") + last + " " : std::string(", ");
      s += w;
      ++i;
    }
    return s;
  }

 private:
  Error *error_;
  std::string style_;
  std::set<std::string> seen_;
};

}    // namespace bloodlb_args
}    // namespace LAMMPS_NS

#endif
