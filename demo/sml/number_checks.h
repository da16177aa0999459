// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_NUMBER_CHECKS_H
#define SML_DEMO_NUMBER_CHECKS_H

// Validators for the numeric options of the program (and their --config keys,
// which CLI11 parses through the same options). CLI11's own Range and
// PositiveNumber let NaN through (every comparison with NaN is false) and print
// the largest double in full when a bound is open; these reject NaN and
// infinities and say the accepted range in a few digits: a failed check is a
// usage error (exit 2) reading "--mu1: expected a finite number >= 0, found 'nan'".

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace sml::cli {

namespace internal {

inline std::string short_number(double x)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

inline std::string range_text(double lo, double hi, bool lo_open, const char* what)
{
  const bool has_hi = hi < std::numeric_limits<double>::max();
  std::string s = std::string("expected ") + what;
  if (has_hi) return s + " in " + (lo_open ? "(" : "[") + short_number(lo) + ", " + short_number(hi) + "]";
  return s + (lo_open ? " > " : " >= ") + short_number(lo);
}

} // namespace internal

/// A finite number in [lo, hi] (or (lo, hi] when `lo_open`); hi = max: no upper bound.
inline CLI::Validator finite_number(double lo, double hi = std::numeric_limits<double>::max(), bool lo_open = false)
{
  const std::string expected = internal::range_text(lo, hi, lo_open, "a finite number");
  return CLI::Validator(
    [=](std::string& text) -> std::string {
      double x = 0.0;
      if (!CLI::detail::lexical_cast(text, x) || !std::isfinite(x) || x > hi || (lo_open ? !(x > lo) : !(x >= lo)))
        return expected + ", found '" + text + "'";
      return std::string();
    },
    lo_open ? "FINITE > " + internal::short_number(lo) : "FINITE >= " + internal::short_number(lo));
}

/// A finite number > 0 (a length, a scale), at most `hi`.
inline CLI::Validator positive_number(double hi = std::numeric_limits<double>::max())
{
  return finite_number(0.0, hi, true);
}

/// An integer in [lo, hi].
inline CLI::Validator whole_number(long long lo, long long hi)
{
  const std::string expected = "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
    [=](std::string& text) -> std::string {
      long long x = 0;
      if (!CLI::detail::lexical_cast(text, x) || x < lo || x > hi) return expected + ", found '" + text + "'";
      return std::string();
    },
    "INT in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

/// The weights of the energy: finite, >= 0 and at most this, so that a weight
/// times a cost stays far from float overflow (costs are at most about 1e3).
constexpr double max_energy_weight = 1e6;

/// A direction (--up): three finite numbers, not all (nearly) zero. Called
/// after parsing, on the whole vector; throws CLI::ValidationError (exit 2).
inline void check_direction(const char* option, const std::vector<double>& v)
{
  double largest = 0.0;
  for (double x : v) {
    if (!std::isfinite(x))
      throw CLI::ValidationError(option, "expected three finite numbers, found '" + internal::short_number(x) + "'");
    largest = std::max(largest, std::abs(x));
  }
  // Below 1e-150 the squared norm underflows; such a vector is zero for every purpose.
  if (v.size() != 3 || !(largest >= 1e-150))
    throw CLI::ValidationError(option, "expected a direction (three finite numbers, not all zero), found " +
                                         internal::short_number(v.size() > 0 ? v[0] : 0.0) + " " +
                                         internal::short_number(v.size() > 1 ? v[1] : 0.0) + " " +
                                         internal::short_number(v.size() > 2 ? v[2] : 0.0));
}

} // namespace sml::cli

#endif // SML_DEMO_NUMBER_CHECKS_H
