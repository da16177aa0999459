// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_TEST_SML_PROGRAM_RUNNER_H
#define SML_TEST_SML_PROGRAM_RUNNER_H

// Runs the built sml program from a test, as a user's script would.
// The test executable must depend on it: add_dependencies(test_X sml_program).

#include "io/io_test_util.h"

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace sml_test {

inline const std::filesystem::path& sml_program()
{
  static const std::filesystem::path path = std::filesystem::path(SML_BINARY_DIR) / "demo" / "sml";
  return path;
}

struct Run_result
{
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// Runs `sml <arguments>` (already shell-quoted); the output goes through a log file in `scratch`.
/// \param cwd the working folder of the program; empty: the test's
inline Run_result run_sml(const std::string& arguments, const std::filesystem::path& scratch,
                          const std::filesystem::path& cwd = {})
{
  const std::filesystem::path log = scratch / "sml.log";
  const std::string command = (cwd.empty() ? std::string() : "cd '" + cwd.string() + "' && ") + "'" +
                              sml_program().string() + "' " + arguments + " > '" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  Run_result r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read_text(log);
  std::filesystem::remove(log);
  return r;
}

inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

/// Temporaries left below `dir`: Atomic_output_file's hidden siblings
/// ".<stem>.tmp<pid>_<n><ext>", Staged_output_folder's ".sml-staging-*" (plain
/// layout) and ".sml-tmp-*", and any set in ".sml-sets" but the current one.
inline std::vector<std::string> temporary_files(const std::filesystem::path& dir)
{
  std::vector<std::string> found;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp") != std::string::npos || name.rfind(".sml-staging", 0) == 0 ||
        name.rfind(".sml-tmp-", 0) == 0)
      found.push_back(entry.path().string());
    if (entry.path().parent_path().filename() == ".sml-sets") {
      std::error_code ec;
      const std::string current =
        std::filesystem::read_symlink(entry.path().parent_path().parent_path() / ".sml-current", ec).filename().string();
      if (name != ".lock" && name != current && name != current + ".lock") found.push_back(entry.path().string());
    }
  }
  return found;
}

} // namespace sml_test

#endif // SML_TEST_SML_PROGRAM_RUNNER_H
