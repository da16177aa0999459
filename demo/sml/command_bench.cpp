// SPDX-License-Identifier: GPL-3.0-or-later
// sml bench [--faces N[,N...]] [--views V] [--width W] [--height H] [--threads-list 1,2] [--cache DIR] [--json FILE]
//
// The scale benchmark of issue 4. For every size it synthesizes a `street` scene
// once (cached), then runs the label pipeline stage by stage in a child process per
// configuration (thread count, repetition): peak memory is per process, so each
// configuration gets a fresh one, and its peak RSS comes from wait4()'s rusage.
// The child times every stage (wall, CPU of all threads from getrusage, VmHWM after
// the stage) and, on request, solves the fine MRF again with CGAL's
// alpha_expansion_graphcut (Boost adjacency-list and MaxFlow backends) from the
// same start. The parent prints medians, the ratios the issue names and the
// scaling exponent (least-squares fit of log t = a + b log N).
#include "bench_process.h"
#include "bench_segmentation.h"
#include "command.h"

#include <sml/evaluation.h>
#include <sml/io/scene_io.h>
#include <sml/internal/cgal_alpha_expansion_input.h>
#include <sml/label_faces.h>
#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/potts_solver.h>
#include <sml/visibility.h>

// The MaxFlow backend is GPL code of CGAL's segmentation package: used here, in
// the benchmark, as a reference only, never in the library.
#include <CGAL/boost/graph/Alpha_expansion_MaxFlow_tag.h>
#include <CGAL/boost/graph/alpha_expansion_graphcut.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace sml::cli {

namespace {

/// Wall and CPU seconds of one stage, and the process's peak RSS at its end.
class Stage_timer
{
public:
  explicit Stage_timer(nlohmann::json& stages) : m_stages(stages) { restart(); }
  void restart()
  {
    m_wall.lap();
    getrusage(RUSAGE_SELF, &m_usage);
  }
  void stop(const std::string& name)
  {
    rusage now{};
    getrusage(RUSAGE_SELF, &now);
    m_stages.push_back({{"stage", name},
                        {"wall", m_wall.lap()},
                        {"cpu", cpu_seconds(now) - cpu_seconds(m_usage)},
                        {"peak_rss_mib", peak_rss_mib()}});
    m_usage = now;
  }

private:
  nlohmann::json& m_stages;
  Stopwatch m_wall;
  rusage m_usage{};
};

template <typename Tag>
nlohmann::json solve_with_cgal(const char* name, const Potts_problem& p, const std::vector<int>& start, Tag tag)
{
  // CGAL's vector API; the copies are made outside the timed region.
  sml::internal::Cgal_alpha_expansion_input in = sml::internal::cgal_alpha_expansion_input(p, start);
  rusage u0{}, u1{};
  getrusage(RUSAGE_SELF, &u0);
  Stopwatch wall;
  CGAL::alpha_expansion_graphcut(in.edges, p.weights, in.cost, in.labels, tag);
  const double seconds = wall.seconds();
  getrusage(RUSAGE_SELF, &u1);
  return {{"solver", name},
          {"wall", seconds},
          {"cpu", cpu_seconds(u1) - cpu_seconds(u0)},
          {"energy", potts_energy(p, std::vector<int>(in.labels.begin(), in.labels.end()))}};
}

/// The solvers compared on the run's own fine MRF, each from the same start
/// (the argmin of the unaries): sml's with double and float capacities, and
/// CGAL's alpha_expansion_graphcut with its two backends.
nlohmann::json compare_solvers(const Potts_problem& fine, const Alpha_expansion_options& options)
{
  nlohmann::json s = nlohmann::json::array();
  const std::vector<int> start = argmin_unary_labels(fine);
  for (const auto precision : {Capacity_precision::double_precision, Capacity_precision::single_precision}) {
    Alpha_expansion_options so = options;
    so.sweep_done = nullptr;
    so.capacity_precision = precision;
    std::vector<int> l = start;
    rusage u0{}, u1{};
    getrusage(RUSAGE_SELF, &u0);
    Stopwatch wall;
    const Alpha_expansion_result ar = alpha_expansion(fine, l, so);
    const double seconds = wall.seconds();
    getrusage(RUSAGE_SELF, &u1);
    s.push_back({{"solver", precision == Capacity_precision::double_precision ? "sml double" : "sml float"},
                 {"wall", seconds}, {"cpu", cpu_seconds(u1) - cpu_seconds(u0)}, {"energy", ar.energy},
                 {"sweeps", ar.sweeps}});
  }
  s.push_back(solve_with_cgal("CGAL adjacency_list", fine, start, CGAL::Alpha_expansion_boost_adjacency_list_tag()));
  s.push_back(solve_with_cgal("CGAL MaxFlow", fine, start, CGAL::Alpha_expansion_MaxFlow_tag()));
  return s;
}

/// The child: `sml label` with the library's default options, through the
/// same label_scene() call, each stage timed by Labeling_options::stage_done.
/// With `solvers`, the pipeline's fine MRF is also handed to every solver of
/// compare_solvers, through the pipeline's solver seam (Labeling_options::
/// solver_backend), in a run of its own.
int run_stages(const std::filesystem::path& scene_dir, const std::filesystem::path& out_dir,
               const std::filesystem::path& json_path, bool solvers)
{
  nlohmann::json report, stages = nlohmann::json::array();
  Stopwatch total;
  Stage_timer timer(stages);
  make_output_dir(out_dir);
  const Scene scene = read_scene(scene_dir);
  timer.stop("load");

  Labeling_options o;
  o.stage_done = [&timer](const char* stage) { timer.stop(stage); };
  nlohmann::json compared;
  double start_energy = 0;
  if (solvers) {
    const Potts_solver ours = potts_solver(Sml_alpha_expansion_tag());
    o.solver_backend = {"sml, compared", [&, ours](const Potts_problem& p, std::vector<int>& labels,
                                                  const Alpha_expansion_options& so, Solve_stage stage) {
                          if (stage == Solve_stage::fine) {
                            compared = compare_solvers(p, so);
                            start_energy = potts_energy(p, argmin_unary_labels(p));
                          }
                          return ours.solve(p, labels, so, stage);
                        }};
  }
  const Scene_labeling result = label_scene(scene, o);
  timer.restart();  // the energy terms summed after the fine solve are not a stage
  write_labeled_ply(out_dir / "labeled.ply", scene.mesh, scene.origin, result.labels, scene.classes);
  write_face_labels(out_dir / "labels.txt", result.labels);
  timer.stop("write");
  report["total_wall"] = total.seconds();

  const Labeling_report& r = result.report;
  report["faces"] = scene.mesh.number_of_faces();
  report["edges"] = r.edges;
  report["views"] = scene.views.size();
  report["threads"] = global_options().threads;
  report["stages"] = stages;
  report["histogram_seconds"] = r.histogram_seconds;
  report["prior_seconds"] = r.prior_seconds;
  report["coarse"] = {{"energy", r.coarse.energy}, {"sweeps", r.coarse.sweeps}};
  report["fine"] = {{"energy", r.fine.energy}, {"sweeps", r.fine.sweeps}};
  if (solvers) {
    report["start_energy"] = start_energy;
    report["solvers"] = compared;
  }
  write_json(json_path, report);
  return int(exit_ok);
}

/// The evaluation child: `sml evaluate --scene S --labels OUT/labels.txt --out
/// OUT/eval` (view images and report included), the fourth parallel stage of
/// issue 4, in a process of its own so that it weighs on no figure of the label run.
int run_evaluation(const std::filesystem::path& scene_dir, const std::filesystem::path& out_dir,
                   const std::filesystem::path& json_path)
{
  nlohmann::json report, stages = nlohmann::json::array();
  Stage_timer timer(stages);
  Scene_read_options read;
  read.require_likelihoods = false;
  const Scene scene = read_scene(scene_dir, read);
  Evaluation_options eo;
  eo.labels_path = out_dir / "labels.txt";
  const std::vector<int> labels = read_labels_file(eo.labels_path, scene.mesh.number_of_faces());
  timer.stop("load");
  eo.out_dir = out_dir / "eval";
  make_output_dir(eo.out_dir);
  const Visibility_context visibility(scene.mesh);
  const Evaluation e = evaluate_labels(scene, visibility, labels, eo);
  timer.stop("evaluate");
  report["stages"] = stages;
  report["pixel_mean_iou"] = e.pixels.mean_iou;
  write_json(json_path, report);
  return int(exit_ok);
}



/// Least-squares slope b of log y = a + b log x.
double scaling_exponent(const std::vector<double>& x, const std::vector<double>& y)
{
  const std::size_t n = x.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double lx = std::log(x[i]), ly = std::log(y[i]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}



/// Medians of one (size, threads) configuration over its repetitions.
struct Config_result
{
  std::size_t faces = 0;
  int threads = 0;
  std::vector<std::string> stage_names;
  std::map<std::string, double> wall, cpu, rss;   // per stage
  double total_wall = 0, total_cpu = 0, max_rss = 0, histograms = 0;
  double fine_energy = 0;
  double evaluate_wall = 0, evaluate_cpu = 0, evaluate_rss = 0;   // the evaluation child's "evaluate" stage
  std::map<std::string, std::vector<double>> samples;   // per repetition: parallel stages' wall seconds
  std::vector<double> total_walls;
  nlohmann::json solvers;
};

} // namespace

Run add_bench_command(CLI::App& app)
{
  struct Args
  {
    std::vector<std::size_t> faces{250000, 1000000, 4000000};
    int views = 10, width = 1600, height = 1200, repeat = 1;
    std::vector<int> threads{1, 2};
    std::filesystem::path cache = "sml-bench-cache", json, child_scene, child_out, child_json;
    std::size_t solver_faces = 1100000;
    bool verify = false, child_solvers = false, child_evaluate = false;
    Segmentation_bench_args seg;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("bench", "Benchmark the label pipeline stage by stage on synthesized scenes");
  cmd->add_option("--faces", a->faces, "Face counts, comma separated")->delimiter(',')->capture_default_str();
  cmd->add_option("--views", a->views, "Views per scene")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--width", a->width, "Image width")->check(CLI::Range(16, 20000))->capture_default_str();
  cmd->add_option("--height", a->height, "Image height")->check(CLI::Range(16, 20000))->capture_default_str();
  cmd->add_option("--threads-list", a->threads, "Thread counts to run, comma separated")
    ->delimiter(',')->check(CLI::Range(1, 1024))->capture_default_str();
  cmd->add_option("--repeat", a->repeat, "Runs per configuration (medians are reported)")
    ->check(CLI::Range(1, 100))->capture_default_str();
  cmd->add_option("--cache", a->cache, "Folder of the synthesized scenes (reused when present)")->capture_default_str();
  cmd->add_option("--json", a->json, "Write every measurement to this JSON file");
  cmd->add_option("--solver-faces", a->solver_faces,
                  "Compare the solvers with CGAL's on the fine MRF of sizes up to this many faces (0: never)")
    ->capture_default_str();
  cmd->add_flag("--verify", a->verify, "Also run `sml label` per size and check that its labels are the bench's");
  CLI::Option* faces_option = cmd->get_option("--faces");
  cmd->add_option("--segmentation-scene", a->seg.scene,
                  "Also measure the segmentation stage (s/MP) and `sml label --images` on this real scene (its "
                  "photos in SCENE/images); alone, without --faces, only this");
  cmd->add_option("--segmentation-images", a->seg.images, "The photos of --segmentation-scene (default SCENE/images)");
  cmd->add_option("--segmentation-model", a->seg.model, "Model description or installed model name")
    ->capture_default_str();
  cmd->add_option("--segmentation-photos", a->seg.photos, "Photos segmented per configuration (the first by name)")
    ->check(CLI::Range(1, 100000))
    ->capture_default_str();
  cmd->add_flag("!--no-segmentation-label", a->seg.label, "Measure the segmentation stage only, not `sml label`");
  // The child side (one configuration in a fresh process); not for users.
  cmd->add_option("--child-scene", a->child_scene)->group("");
  cmd->add_option("--child-out", a->child_out)->group("");
  cmd->add_option("--child-json", a->child_json)->group("");
  cmd->add_flag("--child-solvers", a->child_solvers)->group("");
  cmd->add_flag("--child-evaluate", a->child_evaluate)->group("");

  return [a, faces_option]() {
    if (!a->child_scene.empty() && a->child_evaluate)
      return run_evaluation(a->child_scene, a->child_out, a->child_json);
    if (!a->child_scene.empty()) return run_stages(a->child_scene, a->child_out, a->child_json, a->child_solvers);

    const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
    make_output_dir(a->cache);
    const std::filesystem::path cache = std::filesystem::absolute(a->cache);
    nlohmann::json all;
    if (!a->seg.scene.empty() && faces_option->count() == 0) a->faces.clear();  // the real scene only
    all["command"] = "bench";
    all["parameters"] = {{"faces", a->faces}, {"views", a->views}, {"width", a->width}, {"height", a->height},
                         {"threads", a->threads}, {"repeat", a->repeat}};
    all["load_average_start"] = load_average();
    if (!a->faces.empty()) {
      std::printf("sml bench: street scenes, %d views of %dx%d, threads {", a->views, a->width, a->height);
      for (std::size_t i = 0; i < a->threads.size(); ++i) std::printf("%s%d", i ? "," : "", a->threads[i]);
      std::printf("}, %d run(s) each; load average %s\n", a->repeat, load_average().c_str());
      std::fflush(stdout);
    }
    std::vector<Config_result> results;
    nlohmann::json runs = nlohmann::json::array();
    for (const std::size_t n : a->faces) {
      const std::string stem = "street_f" + std::to_string(n) + "_v" + std::to_string(a->views) + "_" +
                               std::to_string(a->width) + "x" + std::to_string(a->height);
      const std::filesystem::path scene = cache / stem;
      if (!std::filesystem::exists(scene / "synth.json")) {
        const std::filesystem::path tmp = cache / (stem + ".partial");
        std::filesystem::remove_all(tmp);
        log("synthesizing " + stem);
        const Child_usage s = run_child({exe, "--quiet", "synth", "--preset", "street", "--faces", std::to_string(n),
                                         "--views", std::to_string(a->views), "--width", std::to_string(a->width),
                                         "--height", std::to_string(a->height), "--out", tmp.string()},
                                        cache / (stem + ".synth.log"));
        if (s.exit_code != 0)
          throw Output_error("sml synth failed for " + stem + " (exit " + std::to_string(s.exit_code) + "), see " +
                             (cache / (stem + ".synth.log")).string());
        std::filesystem::remove_all(scene);
        std::filesystem::rename(tmp, scene);
        log("synthesized " + stem + " in " + std::to_string(s.wall) + " s");
      }
      // Repetitions outside, thread counts inside: the runs of one repetition are
      // adjacent in time, so a drift of the machine's speed (a shared host) weighs
      // on both sides of a thread speed-up alike; ratios are taken per repetition.
      struct Samples
      {
        Config_result cr;
        std::map<std::string, std::vector<double>> wall, cpu, rss;
        std::vector<double> tw, tc, tr, hist, ew, ec, er;
      };
      std::vector<Samples> per_thread(a->threads.size());
      for (int r = 0; r < a->repeat; ++r)
        for (std::size_t ti = 0; ti < a->threads.size(); ++ti) {
          const int t = a->threads[ti];
          Samples& sm = per_thread[ti];
          Config_result& cr = sm.cr;
          cr.threads = t;
          auto &wall = sm.wall, &cpu = sm.cpu, &rss = sm.rss;
          auto &tw = sm.tw, &tc = sm.tc, &tr = sm.tr, &hist = sm.hist, &ew = sm.ew, &ec = sm.ec, &er = sm.er;
          const std::filesystem::path out = cache / (stem + ".out"), json = out / "bench_child.json";
          std::vector<std::string> args{exe, "--quiet", "--threads", std::to_string(t), "bench",
                                        "--child-scene", scene.string(), "--child-out", out.string(),
                                        "--child-json", json.string()};
          const std::string load = load_average();
          const Child_usage c = run_child(args, cache / (stem + ".bench.log"));
          if (c.exit_code != 0)
            throw Output_error("bench child failed for " + stem + " (exit " + std::to_string(c.exit_code) +
                               "), see " + (cache / (stem + ".bench.log")).string());
          nlohmann::json j = nlohmann::json::parse(read_text(json));
          j["process"] = {{"wall", c.wall}, {"cpu", c.cpu}, {"max_rss_mib", c.max_rss_mib}, {"load_average", load}};
          j["scene"] = stem;
          cr.faces = j["faces"].get<std::size_t>();
          cr.stage_names.clear();
          for (const auto& s : j["stages"]) {
            const std::string name = s["stage"];
            cr.stage_names.push_back(name);
            wall[name].push_back(s["wall"]);
            cpu[name].push_back(s["cpu"]);
            rss[name].push_back(s["peak_rss_mib"]);
          }
          tw.push_back(c.wall);
          tc.push_back(c.cpu);
          tr.push_back(c.max_rss_mib);
          hist.push_back(j["histogram_seconds"]);
          cr.fine_energy = j["fine"]["energy"];
          {
            const std::filesystem::path ejson = out / "bench_evaluate.json";
            const Child_usage e = run_child({exe, "--quiet", "--threads", std::to_string(t), "bench", "--child-evaluate",
                                             "--child-scene", scene.string(), "--child-out", out.string(),
                                             "--child-json", ejson.string()},
                                            cache / (stem + ".evaluate.log"));
            if (e.exit_code != 0)
              throw Output_error("bench evaluation child failed for " + stem + " (exit " +
                                 std::to_string(e.exit_code) + "), see " +
                                 (cache / (stem + ".evaluate.log")).string());
            const nlohmann::json je = nlohmann::json::parse(read_text(ejson));
            for (const auto& s : je["stages"])
              if (s["stage"] == "evaluate") {
                ew.push_back(s["wall"]);
                ec.push_back(s["cpu"]);
                er.push_back(e.max_rss_mib);
              }
            j["evaluation"] = je;
            j["evaluation"]["process"] = {{"wall", e.wall}, {"cpu", e.cpu}, {"max_rss_mib", e.max_rss_mib}};
          }
          log(stem + " threads " + std::to_string(t) + " run " + std::to_string(r + 1) + ": " +
              std::to_string(c.wall) + " s, " + std::to_string(c.max_rss_mib) + " MiB (load " + load + ")");
          runs.push_back(j);
        }
      for (Samples& sm : per_thread) {
        Config_result& cr = sm.cr;
        for (const std::string& s : cr.stage_names) {
          cr.wall[s] = median(sm.wall[s]);
          cr.cpu[s] = median(sm.cpu[s]);
          cr.rss[s] = median(sm.rss[s]);
        }
        cr.total_walls = sm.tw;
        cr.total_wall = median(sm.tw);
        cr.total_cpu = median(sm.tc);
        cr.max_rss = median(sm.tr);
        cr.histograms = median(sm.hist);
        cr.evaluate_wall = median(sm.ew);
        cr.evaluate_cpu = median(sm.ec);
        cr.evaluate_rss = median(sm.er);
        cr.samples["visibility+data"] = sm.wall["visibility+data"];
        cr.samples["histograms"] = sm.hist;
        cr.samples["evaluate"] = sm.ew;
        results.push_back(cr);
      }
      if (n <= a->solver_faces) {
        // A run of its own, so that the CGAL solves weigh on no stage time or peak.
        const std::filesystem::path out = cache / (stem + ".solvers"), json = out / "bench_child.json";
        const Child_usage c = run_child({exe, "--quiet", "--threads", std::to_string(a->threads.back()), "bench",
                                         "--child-scene", scene.string(), "--child-out", out.string(),
                                         "--child-json", json.string(), "--child-solvers"},
                                        cache / (stem + ".solvers.log"));
        if (c.exit_code != 0)
          throw Output_error("solver comparison failed for " + stem + ", see " +
                             (cache / (stem + ".solvers.log")).string());
        nlohmann::json j = nlohmann::json::parse(read_text(json));
        results.back().solvers = j["solvers"];
        runs.push_back({{"scene", stem}, {"solvers", j["solvers"]}, {"start_energy", j["start_energy"]}});
      }
      if (a->verify) {
        const std::filesystem::path out = cache / (stem + ".label");
        // sml label with its defaults must give the library defaults' labels.
        const Child_usage c = run_child({exe, "--quiet", "label", "--scene", scene.string(), "--out", out.string()},
                                        cache / (stem + ".label.log"));
        const bool same = c.exit_code == 0 &&
                          read_text(out / "labels.txt") == read_text(cache / (stem + ".out") / "labels.txt");
        std::fflush(stdout);
        std::printf("verify %s: sml label %.2f s, %.0f MiB, labels %s\n", stem.c_str(), c.wall, c.max_rss_mib,
                    same ? "identical" : "DIFFERENT");
        if (!same) throw Output_error("sml label and sml bench disagree on " + stem);
      }
    }

    // Tables: one per size, stages x thread counts.
    std::map<std::size_t, std::vector<const Config_result*>> by_size;
    std::vector<std::size_t> order;
    for (const Config_result& r : results) {
      if (!by_size.count(r.faces)) order.push_back(r.faces);
      by_size[r.faces].push_back(&r);
    }
    for (const std::size_t f : order) {
      const auto& cfg = by_size[f];
      std::printf("\n%-24s", (std::to_string(f) + " faces").c_str());
      for (const Config_result* c : cfg) std::printf("| %2d thread(s): wall s  CPU s  peak MiB ", c->threads);
      std::printf("\n");
      for (const std::string& s : cfg.front()->stage_names) {
        std::printf("  %-22s", s.c_str());
        for (const Config_result* c : cfg)
          std::printf("|              %7.3f %7.3f %8.0f ", c->wall.at(s), c->cpu.at(s), c->rss.at(s));
        std::printf("\n");
      }
      std::printf("  %-22s", "process (wait4)");
      for (const Config_result* c : cfg)
        std::printf("|              %7.3f %7.3f %8.0f ", c->total_wall, c->total_cpu, c->max_rss);
      std::printf("\n");
      std::printf("  %-22s", "evaluate (own process)");
      for (const Config_result* c : cfg)
        std::printf("|              %7.3f %7.3f %8.0f ", c->evaluate_wall, c->evaluate_cpu, c->evaluate_rss);
      std::printf("\n");
    }

    // Ratios.
    std::printf("\n");
    const int t_last = a->threads.back(), t_first = a->threads.front();
    auto find = [&](std::size_t f, int t) -> const Config_result* {
      for (const Config_result& r : results)
        if (r.faces == f && r.threads == t) return &r;
      return nullptr;
    };
    nlohmann::json ratios;
    for (std::size_t i = 1; i < order.size(); ++i) {
      const Config_result *p = find(order[i - 1], t_last), *q = find(order[i], t_last);
      const double ratio = q->total_wall / p->total_wall, size_ratio = double(order[i]) / order[i - 1];
      std::printf("time(%zu)/time(%zu) = %.2f for %.2fx the faces (%d threads)\n", order[i], order[i - 1], ratio,
                  size_ratio, t_last);
      ratios["time_ratio"].push_back({{"faces", order[i]}, {"previous", order[i - 1]}, {"ratio", ratio}});
    }
    if (t_first != t_last)
      for (const std::size_t f : order) {
        const Config_result *p = find(f, t_first), *q = find(f, t_last);
        // Median of the per-repetition ratios (runs of a repetition are adjacent in time).
        auto speedup = [&](const char* stage) {
          const std::vector<double>&x = p->samples.at(stage), &y = q->samples.at(stage);
          std::vector<double> ratio;
          for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) ratio.push_back(x[i] / y[i]);
          return median(ratio);
        };
        const double data = speedup("visibility+data"), hist = speedup("histograms"), eval = speedup("evaluate");
        std::printf("%zu faces: speed-up %d -> %d threads: visibility+data %.2fx, histograms %.2fx, "
                    "evaluate %.2fx, total %.2fx\n",
                    f, t_first, t_last, data, hist, eval, p->total_wall / q->total_wall);
        ratios["thread_speedup"].push_back({{"faces", f},
                                            {"visibility+data", data},
                                            {"histograms", hist},
                                            {"evaluate", eval},
                                            {"total", p->total_wall / q->total_wall}});
      }
    for (const std::size_t f : order) {
      const Config_result* q = find(f, t_last);
      std::printf("%zu faces: histograms %.3f s = %.3f s per million facets (%d threads)\n", f, q->histograms,
                  q->histograms / (f * 1e-6), t_last);
    }
    if (order.size() >= 3) {
      std::vector<double> x, y;
      for (const std::size_t f : order) {
        x.push_back(double(f));
        y.push_back(find(f, t_last)->total_wall);
      }
      const double b = scaling_exponent(x, y);
      std::printf("scaling exponent (log t = a + b log N, %zu sizes, %d threads): b = %.3f\n", order.size(), t_last, b);
      ratios["scaling_exponent"] = b;
      std::printf("  per stage (wall):");
      for (const std::string& s : find(order[0], t_last)->stage_names) {
        std::vector<double> ys;
        for (const std::size_t f : order) ys.push_back(std::max(1e-6, find(f, t_last)->wall.at(s)));
        ratios["stage_exponents"][s] = scaling_exponent(x, ys);
        std::printf(" %s %.2f", s.c_str(), ratios["stage_exponents"][s].get<double>());
      }
      std::printf("\n");
    }
    for (const Config_result& r : results)
      if (!r.solvers.is_null()) {
        std::printf("\nsolvers on the fine MRF of %zu faces, from the argmin start:\n", r.faces);
        // The machine is shared: CPU seconds are the fairer yardstick of a single-threaded solve.
        double ours = 0, ours_energy = 0;
        for (const auto& s : r.solvers)
          if (s["solver"] == "sml double") ours = s["cpu"], ours_energy = s["energy"];
        for (const auto& s : r.solvers)
          std::printf("  %-20s wall %8.3f s  CPU %8.3f s  energy %.6f  CPU/ours %6.2f  energy/ours %.6f\n",
                      s["solver"].get<std::string>().c_str(), s["wall"].get<double>(), s["cpu"].get<double>(),
                      s["energy"].get<double>(), s["cpu"].get<double>() / ours,
                      s["energy"].get<double>() / ours_energy);
      }
    if (!a->seg.scene.empty()) {
      a->seg.threads = a->threads;
      a->seg.repeat = a->repeat;
      a->seg.cache = cache;
      all["segmentation"] = run_segmentation_bench(a->seg, exe);
    }
    std::printf("load average at the end: %s\n", load_average().c_str());
    all["load_average_end"] = load_average();
    all["runs"] = runs;
    all["ratios"] = ratios;
    if (!a->json.empty()) write_json(a->json, all);
    return int(exit_ok);
  };
}

} // namespace sml::cli
