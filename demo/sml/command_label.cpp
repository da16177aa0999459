// SPDX-License-Identifier: GPL-3.0-or-later
// sml label --scene DIR --out DIR [--method mrf|argmax] [--prior NAME] ... (sml label --help)
#include "command.h"
#include "progress.h"
#include "memory_estimate.h"
#include "report_json.h"
#include "option_names.h"
#include "view_overlays.h"
#include "segmentation_args.h"
#include "number_checks.h"

#include <sml/atomic_file.h>
#include <sml/internal/process_group.h>
#include <sml/internal/tile_jobs.h>
#include <sml/io/fixed_labels.h>
#include <sml/io/gltf_writer.h>
#include <sml/io/obj_export.h>
#include <sml/io/scene_io.h>
#include <sml/io/vertex_labels.h>
#include <sml/label_faces.h>

#include <cstdio>
#include <fstream>
#include <tbb/info.h>
#include <tbb/task_group.h>
#include <iostream>

namespace sml::cli {

namespace {

/// "--orientation wall=horizontal": the class by name or index.
void apply_orientation_override(const std::string& spec, std::vector<Class_info>& classes)
{
  const auto eq = spec.find('=');
  if (eq == std::string::npos) throw CLI::ValidationError("--orientation", "expected CLASS=ORIENTATION, got " + spec);
  const std::string name = spec.substr(0, eq), value = spec.substr(eq + 1);
  Class_orientation o;
  if (value == "up") o = Class_orientation::up;
  else if (value == "down") o = Class_orientation::down;
  else if (value == "horizontal") o = Class_orientation::horizontal;
  else if (value == "none") o = Class_orientation::none;
  else throw CLI::ValidationError("--orientation", "orientation must be up, down, horizontal or none, got " + value);
  for (Class_info& c : classes)
    if (c.name == name || std::to_string(c.index) == name) {
      c.orientation = o;
      return;
    }
  throw CLI::ValidationError("--orientation", "no class named " + name + " in classes.txt");
}

} // namespace

Run add_label_command(CLI::App& app)
{
  // Every default below is the library's: the flags are bound to the fields of
  // a default Labeling_options, or show its values (capture_default_str), so
  // that `sml label` and label_scene() agree without a copied number.
  struct Args
  {
    std::filesystem::path scene, out, cameras, classes;
    std::filesystem::path fixed_labels;  // corrections by hand
    Labeling_options o;
    std::string method = word(o.method), prior = o.prior.name(), backend = word(o.data.visibility.backend);
    std::string normalization = word(o.local.normalization), histograms_from = word(o.histograms_from);
    std::vector<double> up;  // empty: from the cameras (Labeling_options::up zero)
    std::vector<std::string> orientations;
    std::string max_memory;
    std::string robust_agreement = o.robust.require_agreement ? "on" : "off";
    std::string robust_multiscale = o.robust.multiscale ? "on" : "off";
    bool overlays = false;
    bool glb = false;  // labeled.glb and tileset.json
    bool strict = false;
    std::filesystem::path visibility_cache;
    std::string unseen = word(o.unseen);
    bool vertex_labels = false, plain_ply = false;  // labeled.ply's vertex labels, labeled_colors.ply
    std::string solver = solver_or_default(o.solver_backend).name;
    std::string tile_size = "0";  // Labeling_options::Tiling: untiled
    CLI::Option* tile_size_option = nullptr;  // not given: tiles chosen from --max-memory when the untiled run exceeds it
    Segmentation_args seg;  // --images and --segmentation-model: scores from the photos, no likelihood file
  };
  auto a = std::make_shared<Args>();
  Labeling_options& o = a->o;
  CLI::App* cmd = app.add_subcommand("label", "Label the faces of a scene's mesh");
  cmd->add_option("--scene", a->scene, "Scene folder (doc/scene_format.md)")->required();
  cmd->add_option("--out", a->out, "Output folder: labeled.ply, labeled.obj/.mtl, labels.txt, report.json")->required();
  cmd->add_option("--cameras", a->cameras, "COLMAP model folder (text or binary) instead of SCENE/sparse");
  cmd->add_option("--classes", a->classes,
                  "Classes file instead of SCENE/classes.txt (with --images and no SCENE/classes.txt: the one beside "
                  "the segmentation model)");
  // --config FILE.json is the program's (main.cpp): its keys fill these options.
  CLI::Option* config = app.get_config_ptr();
  cmd->add_option("--method", a->method, "mrf (the paper) or argmax (largest summed likelihood)")
    ->check(CLI::IsMember(choices(o.method)))->capture_default_str();
  // The choices and their help follow the prior registry (priors/prior_registry.h).
  std::vector<std::string> prior_names;
  std::string prior_help = "Orientation prior:";
  for (const Prior_entry* e : registered_priors()) {
    prior_names.push_back(e->name);
    prior_help += "\n  " + e->name + ": " + e->description;
  }
  cmd->add_option("--prior", a->prior, prior_help)->check(CLI::IsMember(prior_names))->capture_default_str();
  cmd->add_option("--robust-confidence", o.robust.confidence_exponent,
                  "Robust prior: exponent of the data-term posterior margin in a facet's weight (0 = every facet 1)")
    ->check(finite_number(0.0, 16.0))->capture_default_str();
  cmd->add_option("--robust-agreement", a->robust_agreement,
                  "Robust prior: on = leave out facets whose coarse label is not their data argmin")
    ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
  cmd->add_option("--robust-pseudo-count", o.robust.pseudo_count,
                  "Robust prior: shrinkage of a cell's histograms towards larger cells, in facets (0 = none)")
    ->check(finite_number(0.0, 1e9))->capture_default_str();
  cmd->add_option("--robust-multiscale", a->robust_multiscale,
                  "Robust prior: on = blend through cells of 2, 4, ... times the edge; off = the cell and the scene")
    ->check(CLI::IsMember({"on", "off"}))->capture_default_str();
  cmd->add_option("--mu1", o.mu1, "Weight of the prior (default: per prior, see the manual)")
    ->check(finite_number(0.0, max_energy_weight));
  cmd->add_option("--mu2", o.mu2, "Weight of the discontinuity term")->check(finite_number(0.0, max_energy_weight));
  cmd->add_option("--mu3", o.mu3, "Weight of the Potts smoothness term")->check(finite_number(0.0, max_energy_weight));
  auto* cs = cmd->add_option("--cell-size", o.local.cell_size, "Lattice cell edge, in scene units (default: --cell-fraction)")
               ->check(positive_number());
  cmd->add_option("--cell-fraction", o.local.cell_fraction, "Lattice cell edge as a fraction of the largest bounding-box extent")
    ->check(finite_number(1e-6, 1.0))->excludes(cs)->capture_default_str();
  cmd->add_option("--azimuth-bins", o.local.azimuth_bins, "Azimuth histogram bins")->check(CLI::Range(1, 4096))->capture_default_str();
  cmd->add_option("--inclination-bins", o.local.inclination_bins, "Inclination histogram bins")->check(CLI::Range(1, 4096))->capture_default_str();
  cmd->add_option("--normalization", a->normalization, "Local histograms: per-class = p(n|l,cell), per-cell = p(n,l|cell)")
    ->check(CLI::IsMember(choices(o.local.normalization)))->capture_default_str();
  cmd->add_option("--histograms-from", a->histograms_from, "coarse (the method) or gt (oracle from gt_faces.txt, analysis only)")
    ->check(CLI::IsMember(choices(o.histograms_from)))->capture_default_str();
  cmd->add_option("--frequency-weight", o.local.frequency_weight,
                  "Local prior, per-cell: weight of the class-frequency part -log p(l|cell) of its cost")
    ->check(finite_number(0.0, max_energy_weight))->capture_default_str();
  cmd->add_option("--orientation-weight", o.local.orientation_weight,
                  "Local prior: weight of the orientation part -log p(normal bins|l,cell) of its cost")
    ->check(finite_number(0.0, max_energy_weight))->capture_default_str();
  cmd->add_option("--prior-rounds", o.prior_rounds,
                  "Fine solves at most: after each, the prior again from its labels (1: the paper's single solve)")
    ->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--prior-rounds-settle", o.prior_rounds_settle,
                  "Stop the rounds when one changes fewer than this fraction of the faces")
    ->check(finite_number(0.0, 1.0))->capture_default_str();
  cmd->add_option("--fixed-labels", a->fixed_labels,
                  "Corrections by hand: faces that keep a class and that the MRF propagates, as 'FACE CLASS' lines "
                  "(class name or index) or a labeled PLY (its face label; -1 = free) of this mesh "
                  "(doc/scene_format.md)");
  cmd->add_option("--orientation", a->orientations,
                 "Gravity prior: CLASS=up|down|horizontal|none, overrides classes.txt (repeatable)");
  cmd->add_option("--up", a->up,
                  "Up vector of the gravity prior and of the priors' frame (default: from the cameras, else +Z)")
    ->expected(3);
  cmd->add_option("--solver", a->solver,
                  "MRF solver: sml (alpha-expansion on Boost max-flow) or cgal (CGAL's alpha_expansion_graphcut, a "
                  "reference: it sweeps until no move helps and ignores --max-sweeps and --tolerance)")
    ->check(CLI::IsMember({potts_solver(Sml_alpha_expansion_tag()).name, potts_solver(Cgal_alpha_expansion_tag()).name}))
    ->capture_default_str();
  a->tile_size_option =
    cmd->add_option("--tile-size", a->tile_size,
                    "Solve the MRFs in tiles of N x N x N cells of the local prior's lattice, in parallel (0: untiled; "
                    "auto: untiled up to 262144 faces, else tiles of about that many faces; never depends on "
                    "--threads). Not given: untiled, unless the untiled run would exceed --max-memory: then the "
                    "largest N whose tiles fit it (report.json: parameters.tile_size \"memory\", the N in "
                    "result.tiling)")
      ->check(CLI::IsMember({"auto"}) | CLI::Range(0, 1 << 30))->capture_default_str();
  cmd->add_option("--halo", o.tiling.halo, "Tiled solve: lattice cells of halo solved around each tile")
    ->check(CLI::Range(0, 1 << 20))->capture_default_str();
  cmd->add_option("--seam-width", o.tiling.seam_width,
                  "Tiled solve: faces within this many edges of a tile boundary are re-solved (0: no seam step)")
    ->check(CLI::Range(0, 1 << 20))->capture_default_str();
  cmd->add_option("--max-sweeps", o.solver.max_sweeps, "Alpha-expansion sweeps at most")->check(CLI::Range(1, 1000))->capture_default_str();
  cmd->add_option("--tolerance", o.solver.relative_tolerance, "Stop when a sweep lowers the energy by less than this fraction")
    ->check(finite_number(0.0, 1.0))->capture_default_str();
  cmd->add_option("--hard-confidence", o.data.hard_confidence, "Likelihood of the labelled class in hard-label PNGs")
    ->check(finite_number(0.0, 1.0))->capture_default_str();
  cmd->add_option("--visibility", a->backend, "Visibility backend")
    ->check(CLI::IsMember(choices(o.data.visibility.backend)))->capture_default_str();
  cmd->add_flag("--cull-back-faces", o.data.visibility.cull_back_faces, "Facets facing away from a camera are not seen by it");
  cmd->add_option("--visibility-cache", a->visibility_cache,
                  "Folder of each view's visibility (created when missing): read back when the mesh, the camera and "
                  "the visibility options match, else rendered and written; relabeling with new likelihoods or MRF "
                  "options skips visibility, with the same labels");
  cmd->add_flag("--strict", a->strict,
                "Refuse to repair the mesh (non-manifold edges or vertices, inconsistent orientation, repeated vertex "
                "indices): exit 3 naming what would have been repaired, and write nothing");
  cmd->add_option("--unseen", a->unseen,
                  "Faces no view with evidence sees: neighbours (labeled by the MRF from their neighbours) or void "
                  "(label -1, grey; they still take part in the solve, so the seen faces' labels are the same)")
    ->check(CLI::IsMember(choices(o.unseen)))->capture_default_str();
  cmd->add_flag("--face-visibility", o.face_visibility,
                "Count the views with evidence that see each face: labeled.ply faces get uint view_count and float "
                "visible_area (pixels)");
  cmd->add_flag("--vertex-labels", a->vertex_labels,
                "labeled.ply vertices get int label and uchar red green blue: the area-weighted majority of their "
                "faces' classes");
  cmd->add_flag("--plain-ply", a->plain_ply,
                "Also write labeled_colors.ply: vertices (x y z, class colour) and faces only, for MeshLab and "
                "CloudCompare");
  cmd->add_flag("--glb", a->glb,
                "Also write labeled.glb (glTF 2.0: class feature IDs, property table, vertex colours) and tileset.json "
                "(3D Tiles 1.1), with the scene's crs.txt");
  cmd->add_flag("--overlays", a->overlays,
                "Write overlays/<stem>.png per view: likelihood argmax | labeled mesh | disagreement");
  CLI::Option* images =
    cmd->add_option("--images", a->seg.images,
                    "Photos folder: each view's scores are made from IMAGES/NAME by --segmentation-model, in memory "
                    "(no likelihood file is read; see sml segment)")
      ->excludes("--overlays");
  CLI::Option* segmentation_model =
    cmd->add_option("--segmentation-model", a->seg.model,
                    "Model description (JSON) of the segmentation network, or the name of an installed model "
                    "(default with --images: " + std::string(default_segmentation_model) + ", the shipped outdoor model)")
      ->needs(images);
  add_segmentation_options(cmd, a->seg, images);
  cmd->add_option("--max-memory", a->max_memory,
                  "Refuse (exit 5) a job whose estimated peak exceeds this (e.g. 8G, 500M; default 80% of RAM); "
                  "a tiled run is checked again, before the data term, once its tiles are known");

  return [a, config]() {
    Stopwatch total, clock;
    if (!a->up.empty()) check_direction("--up", a->up);  // before any work: a usage error (exit 2)
    // A step of `sml tiles` (command_tiles.cpp): the plan and a tile's job write into the work folder only.
    const std::shared_ptr<sml::internal::Tile_job> tile_job = label_tile_job();
    const bool whole_outputs = !tile_job || tile_job->step == sml::internal::Tile_job::Step::merge;
    if (whole_outputs) make_output_dir(a->out);
    // A cache that cannot be written is said now (exit 4), before any work.
    const std::shared_ptr<const Visibility_cache> visibility_cache =
      a->visibility_cache.empty() ? nullptr : std::make_shared<const Visibility_cache>(a->visibility_cache);
    Scene_read_options read_options;
    read_options.sparse_dir = a->cameras;
    read_options.require_likelihoods = a->seg.images.empty();
    if (!a->seg.images.empty() && a->seg.model.empty()) a->seg.model = default_segmentation_model;
    read_options.classes_file = classes_file_of(a->seg, a->scene, a->classes);
    read_options.strict = a->strict;
    Mesh_read_report mesh_report;
    Scene scene = read_scene(a->scene, read_options, &mesh_report);
    const std::optional<Coordinate_reference_system> crs = a->glb ? read_scene_crs(a->scene) : std::nullopt;
    // One line: what was repaired (internal; the outputs keep the file's vertices and faces) or found.
    if (const std::string repairs = describe_mesh_repairs(mesh_report); !repairs.empty())
      log(scene.mesh_path.string() +
          (mesh_report.needs_repair() ? ": repaired for labeling, outputs keep the file's mesh: " : ": ") + repairs);
    std::shared_ptr<const Segmentation_model> segmentation;
    if (!a->seg.images.empty()) {
      segmentation = load_segmentation_model(a->seg, scene.classes);
      for (View& v : scene.views) v.likelihood_path.clear();  // the network's scores, not the files'
    }
    for (const std::string& spec : a->orientations) apply_orientation_override(spec, scene.classes);
    const std::vector<int> fixed_labels =
      a->fixed_labels.empty()
        ? std::vector<int>()
        : read_fixed_labels(a->fixed_labels,
                            {scene.mesh.number_of_faces(), mesh_report.num_points, scene.mesh_path.string()},
                            scene.classes);
    const std::size_t fixed_faces = count_fixed_faces(fixed_labels);
    if (!a->fixed_labels.empty())
      log(a->fixed_labels.string() + ": " + std::to_string(fixed_faces) + " faces fixed");
    const double load_seconds = clock.lap();
    std::function<void(const Tile_plan_sizes&)> memory_check;  // --max-memory once the tiles are known
    std::function<bool(const Tile_plan_sizes&)> tiles_fit;       // Tiling::by_memory: within --max-memory
    bool tiles_by_memory = false;
    std::string memory_note;  // logged after the load's line
    {
      const std::uint64_t limit = a->max_memory.empty() ? default_memory_limit() : parse_memory_size(a->max_memory);
      const unsigned threads =
        global_options().threads > 0 ? unsigned(global_options().threads) : unsigned(tbb::info::default_concurrency());
      const double scores_scale = segmentation ? segmentation->options().scale : 1.0;  // --likelihood-scale
      // The untiled estimate here (a tile size given by number: the least a
      // tiled run needs, below); a tiled run is checked again once its tiles
      // are known (tiles_planned below). A step of `sml tiles` other than the
      // merge solves nothing.
      const bool solves = !tile_job || tile_job->step == sml::internal::Tile_job::Step::merge;
      const std::uint64_t segmentation_need =
        segmentation ? segmentation_peak_bytes(*segmentation, scene.views, threads) : 0;
      const std::uint64_t need = (solves ? estimate_label_peak_bytes(scene, threads, scores_scale)
                                         : estimate_tile_job_peak_bytes(scene, threads, scores_scale)) +
                                 segmentation_need;
      const auto tiled_need = [&scene, threads, scores_scale, segmentation_need](const Tile_plan_sizes& tiles) {
        return estimate_label_peak_bytes(scene, threads, scores_scale, &tiles) + segmentation_need;
      };
      // Without --tile-size, a run over the bound is tiled when tiles can fit
      // it: the largest size whose estimate does (Tiling::by_memory). The least
      // a tiled run needs is that with no region in flight.
      const bool tiles_given = a->tile_size != "auto" && std::stoi(a->tile_size) > 0;  // "00" is untiled too
      const bool tiles_may_fit = solves && !tile_job && tiled_need(Tile_plan_sizes()) <= limit;
      tiles_by_memory = tiles_may_fit && a->tile_size_option->count() == 0 && limit > 0 && need > limit;
      if (limit > 0 && need > limit && !tiles_by_memory && !(tiles_given && tiles_may_fit)) {
        std::cerr << "sml: error: " << memory_refusal(scene, need, limit, threads) << std::endl;
        return int(exit_out_of_memory);
      }
      if (tiles_by_memory) {
        memory_note = "the untiled run needs about " + format_bytes(need) + ", more than --max-memory " +
                      format_bytes(limit) + ": tiles chosen to fit it, if any size does";
        tiles_fit = [tiled_need, limit](const Tile_plan_sizes& tiles) { return tiled_need(tiles) <= limit; };
      }
      memory_check = [&scene, limit, threads, tiled_need, by_memory = tiles_by_memory](const Tile_plan_sizes& tiles) {
        const std::uint64_t need_of_tiles = tiled_need(tiles);
        if (by_memory)
          log("tiles of " + std::to_string(tiles.tile_size) + " cells, halo " + std::to_string(tiles.halo) + ": " +
              std::to_string(tiles.region_sizes.size()) + " tiles, about " + format_bytes(need_of_tiles));
        if (limit > 0 && need_of_tiles > limit) {
          std::size_t largest = 0;
          for (const std::size_t r : tiles.region_sizes) largest = std::max(largest, r);
          throw Memory_bound_error(memory_refusal(
            scene, need_of_tiles, limit, threads,
            (by_memory ? "no tile size fits; the smallest, " + std::to_string(tiles.tile_size) + " cell: " : "") +
              std::to_string(tiles.region_sizes.size()) + " tiles, halo " + std::to_string(tiles.halo) +
              ", largest region " + std::to_string(largest) + " faces" +
              (by_memory && tiles.halo > 0 ? "; a smaller --halo holds fewer" : "")));
        }
      };
    }
    log("loaded " + std::to_string(scene.mesh.number_of_faces()) + " faces, " + std::to_string(scene.views.size()) +
        " views, " + std::to_string(scene.num_classes()) + " classes in " + std::to_string(load_seconds) + " s");
    if (!memory_note.empty()) log(memory_note);

    Labeling_options o = a->o;
    o.method = from_word(a->method, o.method);
    o.prior = a->prior;
    o.robust.require_agreement = a->robust_agreement == "on";
    o.robust.multiscale = a->robust_multiscale == "on";
    o.local.normalization = from_word(a->normalization, o.local.normalization);
    o.histograms_from = from_word(a->histograms_from, o.histograms_from);
    o.unseen = from_word(a->unseen, o.unseen);
    if (!a->up.empty()) o.up = Eigen::Vector3d(a->up[0], a->up[1], a->up[2]);
    o.data.visibility.backend = from_word(a->backend, o.data.visibility.backend);
    o.data.visibility_cache = visibility_cache;
    if (a->solver == potts_solver(Cgal_alpha_expansion_tag()).name) o.solver_backend = potts_solver(Cgal_alpha_expansion_tag());
    o.tiling.tile_size = a->tile_size == "auto" ? Labeling_options::Tiling::automatic : std::stoi(a->tile_size);
    if (tiles_by_memory) o.tiling.tile_size = Labeling_options::Tiling::by_memory;
    std::shared_ptr<const Network_likelihood_source> network;
    if (segmentation) {
      network = std::make_shared<const Network_likelihood_source>(segmentation, a->seg.images);
      o.data.likelihoods = network;
    }
    auto data_progress = std::make_shared<Progress>("data term, views");
    o.data.progress = [data_progress](std::size_t done, std::size_t n) {
      data_progress->update(done, n);
      if (done == n) data_progress->finish();
    };
    auto solver_progress = std::make_shared<Progress>("alpha-expansion, sweeps");
    o.solver.sweep_done = [solver_progress](int sweep, int max_sweeps, double energy) {
      solver_progress->update(std::size_t(sweep), std::size_t(max_sweeps), "energy " + std::to_string(energy));
    };
    // The coarse and the fine solve each end their bar, before the next log line.
    o.stage_done = [solver_progress](const char* stage) {
      const std::string s = stage;
      if (s == "coarse solve" || s == "fine solve") solver_progress->finish();
    };
    if (o.histograms_from == Histogram_source::ground_truth && scene.gt_faces.empty())
      throw Input_error(a->scene / "gt_faces.txt", "--histograms-from gt needs this file");

    o.tile_job = tile_job;
    o.tiles_planned = memory_check;
    o.tiles_fit = tiles_fit;
    const Scene_labeling result = label_scene(scene, o, fixed_labels);
    if (!whole_outputs) return int(exit_ok);  // the plan or a tile's result is written; sml tiles says what
    const Labeling_report& r = result.report;
    // A view that sees none of the mesh (wrong pose, another scene's camera) adds
    // nothing to the data term: it is kept, but the user is told, here and in report.json.
    std::vector<std::string> warnings;
    for (std::size_t i = 0; i < r.views.size() && i < scene.views.size(); ++i)
      if (r.views[i].used && r.views[i].visible_faces == 0) {
        warnings.push_back("view '" + scene.views[i].name + "' (image " + std::to_string(scene.views[i].image_id) +
                           ") sees none of the mesh; it adds nothing to the data term");
        std::cerr << "sml: warning: " << warnings.back() << std::endl;
      }
    // All-zero (or all "unknown") scores everywhere: the labels would be class 0 by tie, silently.
    if (r.faces > 0 && r.faces_without_evidence == r.faces) {
      warnings.push_back("no view gives any class evidence (every score of every view that sees the mesh is zero or "
                         "unknown): the labels carry no information");
      std::cerr << "sml: warning: " << warnings.back() << std::endl;
    }
    // The up direction: where it came from, and whether the cameras could be trusted.
    {
      char text[200];
      std::snprintf(text, sizeof text, "up (%.4f, %.4f, %.4f) from %s: %zu views, %zu upright, median roll %.1f deg",
                    r.up.up.x(), r.up.up.y(), r.up.up.z(), up_source_word(r.up.source), r.up.views, r.up.inliers,
                    r.up.median_roll);
      log(std::string(text) + "; " + r.up.note);
      if (r.up.source == Up_source::fallback && r.up.views > 0) {
        warnings.push_back("the cameras do not say where up is (" + r.up.note + "); pass --up X Y Z");
        std::cerr << "sml: warning: " << warnings.back() << std::endl;
      }
    }
    // A view without evidence among views with some (when none has any, the warning above says it once).
    const bool some_evidence = !(r.faces > 0 && r.faces_without_evidence == r.faces);
    for (std::size_t i = 0; some_evidence && i < r.views.size() && i < scene.views.size(); ++i)
      if (r.views[i].used && r.views[i].visible_faces > 0 && !r.views[i].evidence) {
        warnings.push_back("view '" + scene.views[i].name + "' (image " + std::to_string(scene.views[i].image_id) +
                           ") has no class evidence (every score zero or unknown); it counts as seeing no face");
        std::cerr << "sml: warning: " << warnings.back() << std::endl;
      }
    if (visibility_cache) {
      const nlohmann::json c = visibility_cache_json(r.views);
      log("visibility cache " + visibility_cache->folder().string() + ": " + c["views_from_cache"].dump() + " of " +
          std::to_string(r.views.size()) + " views read, " + c["views_rendered"].dump() + " rendered and written (" +
          c["missing"].dump() + " missing, " + c["stale"].dump() + " stale, " + c["corrupt"].dump() + " corrupt)");
      for (const View_coverage& v : r.views)
        if (!v.visibility_cache_problem.empty()) {
          warnings.push_back("visibility cache: " + v.visibility_cache_problem +
                             (v.visibility_cache == Visibility_cache_outcome::corrupt ? "; not used, recomputed" : ""));
          std::cerr << "sml: warning: " << warnings.back() << std::endl;
        }
    }
    log("data term " + std::to_string(r.data_seconds) + " s, " + std::to_string(r.unseen_faces) + " faces unseen");
    if (o.method == Labeling_method::mrf)
      log("energy " + std::to_string(r.fine.energy) + " after " + std::to_string(r.fine.sweeps) + " sweeps; coarse " +
          std::to_string(r.coarse_seconds) + " s, prior " + std::to_string(r.prior_seconds) + " s, fine " +
          std::to_string(r.fine_seconds) + " s");
    if (r.rounds.size() > 1 || o.prior_rounds > 1)
      for (std::size_t i = 0; i < r.rounds.size(); ++i)
        log("prior round " + std::to_string(i + 1) + " of at most " + std::to_string(o.prior_rounds) + ": energy " +
            std::to_string(r.rounds[i].energy) + ", " + std::to_string(r.rounds[i].faces_changed) + " faces changed" +
            (i + 1 == r.rounds.size() && i + 1 < std::size_t(o.prior_rounds) ? " (settled)" : ""));

    clock.lap();
    solver_progress->finish();
    // Several processes (mpirun): process 0 writes the outputs, once, after
    // every process has finished its part (a process that died first leaves none).
    sml::internal::Process_group& processes = sml::internal::current_process_group();
    if (processes.rank() != 0) {
      processes.barrier();
      return int(exit_ok);
    }
    // All outputs or none: written into a staging folder, moved into --out at the end.
    Staged_output_folder staged(a->out);
    // An older run's overlays (or GLB, or one of sml export's) go when this one writes none.
    staged.also_replaces({"overlays", "labeled.glb", "tileset.json", "labeled_colors.ply"});
    const std::vector<int> vertex_labels = a->vertex_labels || a->plain_ply
                                             ? input_vertex_labels(scene.mesh, result.labels)
                                             : std::vector<int>();
    Labeled_ply_properties ply_properties;
    ply_properties.label_probabilities = &result.posteriors;
    if (o.face_visibility) {
      ply_properties.view_count = &result.view_count;
      ply_properties.visible_area = &result.visible_area;
    }
    if (a->vertex_labels) ply_properties.vertex_labels = &vertex_labels;
    // The files are independent: written side by side (with labeled.obj's own
    // pipeline, the write stage went from 0.23 to 0.09-0.12 s at 1M faces with
    // 2 threads). wait() returns when every writer has ended and throws one
    // failed writer's error, which names its file; the staging folder goes with it.
    tbb::task_group writers;
    writers.run([&] {
      write_labeled_ply(staged.path("labeled.ply"), scene.mesh, scene.origin, result.labels, scene.classes,
                        ply_properties);
    });
    if (a->plain_ply)
      writers.run([&] {
        write_plain_color_ply(staged.path("labeled_colors.ply"), scene.mesh, scene.origin, vertex_labels,
                              scene.classes);
      });
    writers.run([&] { write_labeled_obj(staged.path("labeled.obj"), scene.mesh, scene.origin, result.labels, scene.classes); });
    writers.run([&] { write_face_labels(staged.path("labels.txt"), result.labels); });
    if (a->glb)
      writers.run([&] {
        Gltf_write_options glb_options;
        glb_options.crs = crs;
        glb_options.generator = std::string("sml ") + SML_VERSION;
        write_labeled_glb(staged.path("labeled.glb"), scene.mesh, scene.origin, result.labels, scene.classes,
                          glb_options);
        write_labeled_tileset(staged.path("tileset.json"), "labeled.glb", scene.mesh, scene.origin, glb_options);
      });
    writers.wait();
    const std::vector<std::filesystem::path> overlays =
      a->overlays ? write_view_overlays(scene, result.labels, o.data.visibility, staged.staging())
                  : std::vector<std::filesystem::path>();
    const double write_seconds = clock.lap();

    nlohmann::json report;
    report["command"] = "label";
    report["inputs"] = {{"scene", a->scene.string()},
                        {"classes_file", read_options.classes_file.string()},
                        {"mesh", scene.mesh_path.string()},
                        {"faces", scene.mesh.number_of_faces()},
                        {"views", scene.views.size()},
                        {"classes", class_names_json(scene.classes)}};
    report["parameters"] = labeling_options_json(o, r);
    if (segmentation) {
      report["inputs"]["images"] = a->seg.images.string();
      report["parameters"]["segmentation"] = segmentation_json(*segmentation, a->seg);
      // Inside the data term's seconds, summed over the views (threads overlap).
      const Network_likelihood_source::Totals t = network->totals();
      report["segmentation"] = {{"views", t.views},
                                {"megapixels", t.megapixels},
                                {"networks_created", segmentation->networks_created()},
                                {"seconds_summed_over_views",
                                 {{"read", t.read},
                                  {"preprocess", t.network.preprocess},
                                  {"wait", t.network.wait},
                                  {"forward", t.network.forward},
                                  {"scores", t.network.scores}}}};
    }
    report["input_repairs"] = mesh_repairs_json(mesh_report, scene.mesh.number_of_vertices());
    report["result"] = labeling_report_json(r, o);
    report["result"]["fixed_faces"] = fixed_faces;  // kept by every solve (run_labeling checks it)
    if (!a->fixed_labels.empty())
      report["inputs"]["fixed_labels"] = {{"file", a->fixed_labels.string()}, {"faces", fixed_faces}};
    report["seconds"] = {{"load", load_seconds},        {"data_term", r.data_seconds},
                         {"graph", r.graph_seconds},    {"coarse", r.coarse_seconds},
                         {"prior", r.prior_seconds},    {"histograms", r.histogram_seconds},
                         {"fine", r.fine_seconds},      {"write", write_seconds},
                         {"total", total.seconds()}};
    report["warnings"] = warnings;
    if (config->count() > 0) {
      const std::filesystem::path config_path = config->as<std::string>();
      std::ifstream in(config_path);
      report["config"] = {{"file", config_path.string()}, {"values", nlohmann::json::parse(in, nullptr, false)}};
    }
    report["outputs"] = {{"labeled_ply", (a->out / "labeled.ply").string()},
                         {"labeled_obj", (a->out / "labeled.obj").string()},
                         {"labeled_mtl", (a->out / "labeled.mtl").string()},
                         {"labels", (a->out / "labels.txt").string()}};
    if (a->plain_ply) report["outputs"]["labeled_colors_ply"] = (a->out / "labeled_colors.ply").string();
    if (a->glb) {
      report["outputs"]["labeled_glb"] = (a->out / "labeled.glb").string();
      report["outputs"]["tileset"] = (a->out / "tileset.json").string();
      if (crs) report["inputs"]["crs"] = {{"file", crs->source.string()}, {"definition", crs->definition}};
    }
    if (a->overlays) {
      report["outputs"]["overlays"] = nlohmann::json::array();
      for (const std::filesystem::path& p : overlays)
        report["outputs"]["overlays"].push_back(staged.final_path(p).string());
    }
    report["processes"] = {{"count", processes.size()}, {"engine", processes.engine()}};
    if (tile_job)
      report["tile_jobs"] = {{"work", tile_job->work.string()}, {"tiles", tile_job->tiles}, {"key", tile_job->key}};
    write_json(staged.path("report.json"), report);
    processes.barrier();
    staged.commit();
    log("wrote " + (a->out / "labeled.ply").string() + " in " + std::to_string(total.seconds()) + " s total");
    return int(exit_ok);
  };
}

} // namespace sml::cli
