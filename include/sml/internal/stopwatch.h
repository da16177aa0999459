// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_STOPWATCH_H
#define SML_INTERNAL_STOPWATCH_H

/// \file stopwatch.h
/// Internal: the wall-clock stopwatch of the stages' and commands' timings.

#include <chrono>

namespace sml::internal {

/// Wall-clock (steady) stopwatch, started when made.
class Stopwatch
{
public:
  /// Seconds since the start or the last lap().
  double seconds() const { return std::chrono::duration<double>(Clock::now() - m_start).count(); }
  /// seconds(), then starts again.
  double lap()
  {
    const Clock::time_point now = Clock::now();
    const double s = std::chrono::duration<double>(now - m_start).count();
    m_start = now;
    return s;
  }

private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point m_start = Clock::now();
};

} // namespace sml::internal

#endif // SML_INTERNAL_STOPWATCH_H
