// SPDX-License-Identifier: GPL-3.0-or-later
#include "progress.h"

#include "command.h"

#include <unistd.h>

#include <iostream>

namespace sml::cli {

Progress::Progress(std::string stage) : m_stage(std::move(stage)), m_tty(::isatty(STDERR_FILENO) == 1) {}

void Progress::update(std::size_t done, std::size_t total, const std::string& detail)
{
  if (global_options().quiet || total == 0) return;
  const double fraction = double(done) / double(total);
  if (m_tty) {
    constexpr int width = 30;
    const int filled = static_cast<int>(fraction * width + 0.5);
    std::cerr << "\r[sml] " << m_stage << " [" << std::string(filled, '#') << std::string(width - filled, ' ') << "] "
              << done << "/" << total << (detail.empty() ? "" : " " + detail) << "\x1b[K" << std::flush;
    m_open = true;
    return;
  }
  const int decile = static_cast<int>(fraction * 10.0);
  if (decile == m_last_decile && done != total) return;
  m_last_decile = decile;
  log(m_stage + ": " + std::to_string(done) + "/" + std::to_string(total) + (detail.empty() ? "" : " " + detail));
}

void Progress::finish()
{
  if (m_open) std::cerr << std::endl;
  m_open = false;
  m_last_decile = -1;  // a later update() starts a new run of the stage
}

} // namespace sml::cli
