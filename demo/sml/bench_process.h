// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_BENCH_PROCESS_H
#define SML_DEMO_BENCH_PROCESS_H

// What the benchmarks measure about processes: a child's wall, CPU and peak
// memory (wait4), this process's CPU and peak, medians, the load average.

#include <sys/resource.h>

#include <filesystem>
#include <string>
#include <vector>

namespace sml::cli {

/// User plus system seconds of a rusage.
double cpu_seconds(const rusage& u);

/// VmHWM of this process in MiB (the peak resident set so far).
double peak_rss_mib();

/// What wait4 reports about a child.
struct Child_usage
{
  int exit_code = -1;
  double wall = 0, cpu = 0, max_rss_mib = 0;
};

/// Runs `args` (args[0] an absolute path), stderr to `log_file`, stdout to /dev/null.
Child_usage run_child(const std::vector<std::string>& args, const std::filesystem::path& log_file);

/// The median (NaN for none).
double median(std::vector<double> v);

/// /proc/loadavg's three figures.
std::string load_average();

/// A whole file (empty when it cannot be read).
std::string read_text(const std::filesystem::path& p);

} // namespace sml::cli

#endif // SML_DEMO_BENCH_PROCESS_H
