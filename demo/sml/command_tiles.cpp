// SPDX-License-Identifier: GPL-3.0-or-later
// sml tiles plan --work W [sml label options] | run --work W --tile K | merge --work W [--out DIR]
// (sml tiles --help; doc/scale_out.md, "Tile jobs")
#include "command.h"

#include <sml/atomic_file.h>
#include <sml/internal/tile_jobs.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <tuple>

namespace sml::cli {

namespace {

/// The file that keeps the plan's label options (tiles.json, beside it, is the library's).
std::filesystem::path plan_path(const std::filesystem::path& work) { return work / "plan.json"; }

/// 64-bit FNV-1a of the options and the program's version, in hex: the key
/// that ties every tile result to the plan it was made for.
std::string plan_key(const std::vector<std::string>& label_args)
{
  std::uint64_t h = 14695981039346656037ull;
  const auto mix = [&h](const std::string& s) {
    for (const unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xffu) * 1099511628211ull;  // a separator no argument holds
  };
  mix(std::string("sml ") + SML_VERSION);
  for (const std::string& a : label_args) mix(a);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

/// Runs `sml label` with `label_args` as the step `job` (command_label.cpp reads label_tile_job()).
int run_label_step(const std::vector<std::string>& label_args, const std::shared_ptr<sml::internal::Tile_job>& job)
{
  const std::unique_ptr<Program> program = make_program(false);
  std::vector<std::string> words = {"sml", "label"};
  words.insert(words.end(), label_args.begin(), label_args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  try {
    program->app.parse(int(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    throw CLI::ValidationError("the label options of the plan", e.what());
  }
  label_tile_job() = job;
  struct Reset
  {
    ~Reset() { label_tile_job().reset(); }
  } reset;
  return program->commands.front().second();
}

/// The label options and the key of the plan in `work`.
std::tuple<std::vector<std::string>, std::string, std::filesystem::path> read_plan(const std::filesystem::path& work)
{
  const std::filesystem::path path = plan_path(work);
  std::ifstream in(path);
  if (!in) throw Input_error(path, "no tile plan here; make one with: sml tiles plan --work " + work.string() +
                                     " --scene SCENE --out OUT [sml label options]");
  const nlohmann::json plan = nlohmann::json::parse(in, nullptr, false);
  if (plan.is_discarded() || !plan.is_object() || plan.value("format", "") != "sml tiles")
    throw Input_error(path, "not a tile plan of sml (expected a JSON object with \"format\": \"sml tiles\")");
  if (!plan.contains("label_arguments") || !plan["label_arguments"].is_array())
    throw Input_error(path, "field label_arguments: expected an array of strings");
  std::vector<std::string> args;
  for (const nlohmann::json& a : plan["label_arguments"]) {
    if (!a.is_string()) throw Input_error(path, "field label_arguments: expected an array of strings");
    args.push_back(a.get<std::string>());
  }
  if (plan.value("key", "") != plan_key(args))
    throw Input_error(path, "field key: does not match its label_arguments and this program (sml " +
                              std::string(SML_VERSION) + "); make the plan again");
  if (!plan.contains("directory") || !plan["directory"].is_string())
    throw Input_error(path, "field directory: expected the folder the plan was made in, as a string");
  return {args, plan_key(args), std::filesystem::path(plan["directory"].get<std::string>())};
}

} // namespace

std::shared_ptr<sml::internal::Tile_job>& label_tile_job()
{
  static std::shared_ptr<sml::internal::Tile_job> job;
  return job;
}

Run add_tiles_command(CLI::App& app)
{
  struct Args
  {
    std::filesystem::path work, out;
    std::size_t tile = 0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
    "tiles", "Tiled labeling as separate jobs (Slurm job arrays, Kubernetes indexed jobs): plan, run --tile K for "
             "every tile, merge; the same files as sml label with the same options");
  cmd->require_subcommand(1);
  CLI::App* plan = cmd->add_subcommand(
    "plan", "Make the plan in --work from sml label's options (--scene, --out, --tile-size, ...) and print its tiles");
  plan->add_option("--work", a->work, "Work folder of the jobs (shared by every job: plan.json, tiles/K.tile)")->required();
  plan->allow_extras();
  CLI::App* run = cmd->add_subcommand("run", "One tile's job: the data term of the views the plan gives it (each view to one job), written to WORK/tiles/K.tile");
  run->add_option("--work", a->work, "Work folder of the plan")->required();
  run->add_option("--tile", a->tile, "The tile, 0 to tiles - 1 (e.g. $SLURM_ARRAY_TASK_ID, $JOB_COMPLETION_INDEX)")
    ->required();
  CLI::App* merge = cmd->add_subcommand(
    "merge", "Read every tile's result and finish the labeling: sml label's outputs in the plan's --out");
  merge->add_option("--work", a->work, "Work folder of the plan")->required();
  merge->add_option("--out", a->out, "Output folder instead of the plan's --out");
  // plan keeps what it does not know (sml label's options); the others hand
  // the global switches to the program.
  for (CLI::App* c : {run, merge}) c->fallthrough();

  return [a, plan, run, merge]() {
    auto job = std::make_shared<sml::internal::Tile_job>();
    job->work = a->work;
    if (plan->parsed()) {
      const std::vector<std::string> label_args = plan->remaining();
      for (const std::string& arg : label_args)
        for (const char* global : {"--threads", "--quiet", "-q", "--verbose", "-v", "--config"})
          if (arg == global || arg.rfind(std::string(global) + "=", 0) == 0)
            throw CLI::ValidationError(arg, "a switch of the program, not of the plan: put it before the command "
                                            "(sml " + std::string(global) + " ... tiles plan ...); the plan keeps "
                                            "sml label's options only");
      job->step = sml::internal::Tile_job::Step::plan;
      job->key = plan_key(label_args);
      make_output_dir(a->work);
      const int code = run_label_step(label_args, job);
      if (code != 0) return code;
      // The results of an earlier plan in this folder go: they may be of other
      // inputs under the same options (new likelihood files), which no key sees.
      std::error_code ec;
      std::vector<std::filesystem::path> earlier;
      for (const auto& entry : std::filesystem::directory_iterator(a->work / "tiles", ec)) {
        const std::string name = entry.path().filename().string();
        if (name.size() > 5 && name.compare(name.size() - 5, 5, ".tile") == 0 &&
            name.find_first_not_of("0123456789") == name.size() - 5)
          earlier.push_back(entry.path());
      }
      for (const std::filesystem::path& p : earlier) std::filesystem::remove(p, ec);
      nlohmann::json record = {{"format", "sml tiles"},
                               {"version", 1},
                               {"sml", SML_VERSION},
                               {"directory", std::filesystem::current_path().string()},
                               {"label_arguments", label_args},
                               {"key", job->key},
                               {"tiles", job->tiles}};
      write_json(plan_path(a->work), record);
      std::size_t largest = 0;
      for (const std::size_t f : job->tile_faces) largest = std::max(largest, f);
      std::cout << "plan " << plan_path(a->work).string() << ": " << job->tiles << " tiles (largest " << largest
                << " faces); run `sml tiles run --work " << a->work.string() << " --tile K` for K = 0 to "
                << job->tiles - 1 << ", then `sml tiles merge --work " << a->work.string() << "`" << std::endl;
      return int(exit_ok);
    }
    auto [label_args, key, directory] = read_plan(a->work);
    job->key = key;
    // The plan's relative paths (--scene, --out, ...) are the planning shell's:
    // a job of an array may start elsewhere, so it runs where the plan was made.
    job->work = std::filesystem::absolute(a->work);
    if (!a->out.empty()) a->out = std::filesystem::absolute(a->out);
    std::error_code ec;
    std::filesystem::current_path(directory, ec);
    if (ec)
      throw Input_error(plan_path(a->work), "field directory: cannot work in " + directory.string() + " (" +
                                              ec.message() + "), where the plan's relative paths are");
    if (run->parsed()) {
      job->step = sml::internal::Tile_job::Step::run;
      job->tile = a->tile;
      Stopwatch clock;
      try {
        const int code = run_label_step(label_args, job);
        if (code != 0) return code;
      } catch (const CLI::Error&) {
        throw;  // a usage error: nothing to rerun
      } catch (const std::invalid_argument&) {
        throw;  // Option_error (a tile that is not the plan's): nothing to rerun
      } catch (...) {
        std::cerr << "sml: tile " << a->tile << " failed (error below); nothing of it was written; rerun it alone: "
                  << "sml tiles run --work " << a->work.string() << " --tile " << a->tile << std::endl;
        throw;
      }
      log("tile " + std::to_string(a->tile) + " of " + std::to_string(job->tiles) + ": " +
          std::to_string(job->tile_faces.empty() ? 0 : job->tile_faces.front()) + " faces, " +
          std::to_string(job->views_read) + " views read; wrote " + job->written.string() + " in " +
          std::to_string(clock.seconds()) + " s");
      return int(exit_ok);
    }
    job->step = sml::internal::Tile_job::Step::merge;
    if (!a->out.empty()) {  // the plan's --out, replaced
      for (std::size_t i = 0; i + 1 < label_args.size(); ++i)
        if (label_args[i] == "--out") label_args[i + 1] = a->out.string();
      for (std::string& arg : label_args)
        if (arg.rfind("--out=", 0) == 0) arg = "--out=" + a->out.string();
    }
    return run_label_step(label_args, job);
  };
}

} // namespace sml::cli
