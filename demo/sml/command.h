// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_COMMAND_H
#define SML_DEMO_COMMAND_H

// The subcommands of the sml program. Each registers its options on the CLI11
// app and returns the function that runs it; main() maps exceptions to the
// documented exit codes (sml/error.h).

#include <sml/error.h>
#include <sml/internal/stopwatch.h>

#include <CLI/CLI.hpp>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>
#include <memory>
#include <utility>
#include <vector>
#include <string>

namespace sml::internal {
struct Tile_job;
}

namespace sml::cli {

using Run = std::function<int()>;

Run add_synth_command(CLI::App& app);
Run add_label_command(CLI::App& app);
Run add_evaluate_command(CLI::App& app);
Run add_demo_command(CLI::App& app);
Run add_bench_command(CLI::App& app);
Run add_render_command(CLI::App& app);
Run add_segment_command(CLI::App& app);
Run add_tiles_command(CLI::App& app);

/// The program's parser: the global switches, --config and every subcommand
/// (main.cpp), with the function that runs each. `sml tiles` parses the label
/// options it stores with it.
struct Program
{
  CLI::App app{"sml: semantic mesh labeling (Romanoni & Matteucci, 3DV 2018)", "sml"};
  std::vector<std::pair<CLI::App*, Run>> commands;
};
/// The parser of the whole program (with_tiles) or of `sml label` alone.
std::unique_ptr<Program> make_program(bool with_tiles = true);

/// The step of `sml tiles` that the next `sml label` run is (internal/tile_jobs.h);
/// null: a whole labeling.
std::shared_ptr<sml::internal::Tile_job>& label_tile_job();

/// Global switches shared by every subcommand.
struct Global_options
{
  int threads = 0;      ///< 0: all cores
  bool quiet = false;
  bool verbose = false;
};
Global_options& global_options();

/// Log lines go to stderr (results and tables to stdout).
void log(const std::string& line);
void log_verbose(const std::string& line);

/// Wall-clock stopwatch (the library's, include/sml/internal/stopwatch.h).
using internal::Stopwatch;

/// Creates `dir` (and parents) or throws Output_error naming it.
void make_output_dir(const std::filesystem::path& dir);
/// Writes `json` to `path` atomically, pretty-printed.
void write_json(const std::filesystem::path& path, const nlohmann::json& json);

} // namespace sml::cli

#endif // SML_DEMO_COMMAND_H
