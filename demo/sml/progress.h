// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_PROGRESS_H
#define SML_DEMO_PROGRESS_H

// Progress of a long stage on stderr: a bar redrawn in place when stderr is a
// terminal, plain log lines (at most one per 10 %) when it is not, nothing
// with --quiet.

#include <cstddef>
#include <string>

namespace sml::cli {

class Progress
{
public:
  explicit Progress(std::string stage);
  /// `done` of `total` steps finished; `detail` is appended (e.g. the energy).
  void update(std::size_t done, std::size_t total, const std::string& detail = "");
  /// Ends the bar's line (a terminal) so that the next log line starts clean.
  void finish();
  ~Progress() { finish(); }

private:
  std::string m_stage;
  bool m_tty;
  bool m_open = false;
  int m_last_decile = -1;
};

} // namespace sml::cli

#endif // SML_DEMO_PROGRESS_H
