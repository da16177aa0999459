// SPDX-License-Identifier: GPL-3.0-or-later
// sml: semantic mesh labeling from calibrated images and their 2D segmentations.
#include "command.h"
#include "command_labels_out.h"
#include "json_config.h"
#include "huge_pages.h"
#include "keep_freed_memory.h"
#include "memory_estimate.h"
#include "signal_handling.h"
#include "number_checks.h"

#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/internal/process_group_launch.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <new>
#include <sstream>

namespace sml::cli {

Global_options& global_options()
{
  static Global_options options;
  return options;
}

void log(const std::string& line)
{
  if (!global_options().quiet) std::cerr << "[sml] " << line << std::endl;
}

void log_verbose(const std::string& line)
{
  if (global_options().verbose && !global_options().quiet) std::cerr << "[sml] " << line << std::endl;
}

void make_output_dir(const std::filesystem::path& dir)
{
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw Output_error(dir.string() + ": cannot create the output folder" + (ec ? " (" + ec.message() + ")" : ""));
}

void write_json(const std::filesystem::path& path, const nlohmann::json& json)
{
  write_file_atomically(path, json.dump(2) + "\n");
}

std::unique_ptr<Program> make_program(bool with_tiles)
{
  auto program = std::make_unique<Program>();
  CLI::App& app = program->app;
  app.set_version_flag("--version", std::string("sml ") + SML_VERSION);
  app.require_subcommand(1);
  Global_options& g = global_options();
  app.add_option("--threads", g.threads, "Worker threads (0: all cores); results do not depend on it")
    ->check(whole_number(0, 4096));
  app.add_flag("--quiet,-q", g.quiet, "Only errors on stderr");
  app.add_flag("--verbose,-v", g.verbose, "More log lines");
  app.set_config("--config", "", "JSON file of parameters: keys are the long option names of the subcommand");
  app.config_formatter(std::make_shared<Json_config>(&app));

  auto add = [&](Run (*adder)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    Run run = adder(app);
    program->commands.emplace_back(app.get_subcommands({})[before], std::move(run));
  };
  if (!with_tiles) {
    add(&add_label_command);
  } else {
    add(&add_synth_command);
    add(&add_label_command);
    add(&add_evaluate_command);
    add(&add_demo_command);
    add(&add_bench_command);
    add(&add_render_command);
    add(&add_segment_command);
    add(&add_transfer_command);
    add(&add_export_command);
    add(&add_tiles_command);
  }
  // Global switches are accepted after the subcommand too.
  for (auto& c : program->commands) c.first->fallthrough();
  return program;
}

} // namespace sml::cli

namespace {

int run_sml(int argc, char** argv)
{
  using namespace sml::cli;
  const std::unique_ptr<Program> program = make_program();
  CLI::App& app = program->app;
  const std::vector<std::pair<CLI::App*, Run>>& commands = program->commands;
  Global_options& g = global_options();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // "sml lable": CLI11 would only say that a subcommand is required.
    const std::vector<std::string> rest = app.remaining();
    if (dynamic_cast<const CLI::RequiredError*>(&e) && app.get_subcommands().empty() && !rest.empty() &&
        !rest.front().empty() && rest.front()[0] != '-') {
      std::string names;
      for (const auto& c : commands) names += (names.empty() ? "" : ", ") + c.first->get_name();
      std::cerr << "sml: error: unknown command '" << rest.front() << "'; the commands are " << names
                << " (sml --help)" << std::endl;
      return sml::exit_usage;
    }
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    // Usage errors read like every other error: "sml: error: --mu1: expected ...".
    std::cerr << "sml: error: " << e.what() << "\nRun with --help for more information." << std::endl;
    return sml::exit_usage;
  }

  // Under mpirun only `sml label` shares its work; another command would run
  // whole on every process, each writing the same files.
  if (sml::internal::current_process_group().size() > 1)
    for (const auto& c : commands)
      if (c.first->parsed() && c.first->get_name() != "label") {
        std::cerr << "sml: error: sml " << c.first->get_name() << " does not run on several processes ("
                  << sml::internal::current_process_group().size() << " started by mpirun); run it without mpirun"
                  << std::endl;
        return sml::exit_usage;
      }

  std::unique_ptr<tbb::global_control> threads;
  if (g.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, g.threads);

  try {
    for (auto& c : commands)
      if (c.first->parsed()) return c.second();
  } catch (const CLI::ValidationError& e) {
    std::cerr << "sml: error: " << e.what() << std::endl;
    return sml::exit_usage;
  } catch (const sml::Option_error& e) {
    // A parameter out of range for these inputs: named by its flag (cell_size -> --cell-size).
    std::string flag = "--" + e.parameter();
    std::replace(flag.begin(), flag.end(), '_', '-');
    std::cerr << "sml: error: " << flag << ": " << e.message() << std::endl;
    return sml::exit_usage;
  } catch (const sml::Input_error& e) {
    std::cerr << "sml: error: " << e.what() << std::endl;
    return sml::exit_bad_input;
  } catch (const sml::Output_error& e) {
    std::cerr << "sml: error: " << e.what() << std::endl;
    return sml::exit_output_error;
  } catch (const sml::cli::Memory_bound_error& e) {
    std::cerr << "sml: error: " << e.what() << std::endl;
    return sml::exit_out_of_memory;
  } catch (const std::bad_alloc&) {
    std::cerr << "sml: error: out of memory" << std::endl;
    return sml::exit_out_of_memory;
  } catch (const std::exception& e) {
    std::cerr << "sml: internal error: " << e.what() << std::endl;
    return sml::exit_failure;
  }
  return sml::exit_failure;
}

} // namespace

int main(int argc, char** argv)
{
  sml::cli::use_transparent_huge_pages();  // before any allocation that matters
  sml::cli::keep_freed_memory();        // before any allocation that matters
  sml::cli::install_signal_handling();  // first: before any thread starts
  // Started by mpirun (or srun): one of its processes (doc/scale_out.md, "MPI").
  std::shared_ptr<sml::internal::Process_group> processes;
  try {
    processes = sml::internal::join_launched_processes(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "sml: error: " << e.what() << std::endl;
    return sml::exit_usage;
  }
  if (!processes || processes->rank() == 0) {
    const int code = run_sml(argc, argv);
    sml::internal::leave_launched_processes(code == 0);
    return code;
  }
  // The other processes log nothing: process 0 speaks for the job. An error
  // is said here too, since it may be this process's alone, unless every
  // process has it: a usage error (exit 2: the same options on every process)
  // or one that came through a collective (failure_is_shared).
  sml::cli::global_options().quiet = true;
  std::ostringstream held;
  std::streambuf* const stderr_buffer = std::cerr.rdbuf(held.rdbuf());
  const int code = run_sml(argc, argv);
  std::cerr.rdbuf(stderr_buffer);
  if (code != 0 && code != sml::exit_usage && !sml::internal::failure_is_shared()) {
    std::istringstream lines(held.str());
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("sml: ", 0) == 0 && line.find("error") != std::string::npos)
        std::cerr << "sml: process " << processes->rank() << " of " << processes->size() << ": " << line.substr(5)
                  << std::endl;
  }
  sml::internal::leave_launched_processes(code == 0);
  return code;
}
