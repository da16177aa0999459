// SPDX-License-Identifier: GPL-3.0-or-later
// The tiled solve in the pipeline (Labeling_options::tiling, doc/scale_out.md)
// on small synthesized scenes of three presets and two seeds: one tile gives
// the untiled labels and energies bit for bit; tiles of 2 lattice cells with
// a halo of 1 stay within 0.1% of the untiled energy of the same problem (the
// coarse solve; the fine solve without a coarse-dependent prior) on street and
// fountain, every configuration within 2%; no step raises the energy; the labels are the same for 1, 2
// and 4 threads; the automatic size leaves small scenes untiled. Through the
// program: report.json's tiling, and bad values of the options exit 2.
#include "sml_program_runner.h"

#include <sml/data_term.h>
#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/lattice_tiles.h>
#include <sml/synth/synthesize.h>

#include <gtest/gtest.h>

#include <iostream>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <numeric>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_tiled_labeling_test {

namespace {

namespace fs = std::filesystem;

struct Tiled_scene
{
  std::string name;
  sml::Scene scene;
  sml::Face_geometry geometry;
  std::vector<float> costs;
};

class Tiled_labeling : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    root = new fs::path(fs::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("tiled." + std::to_string(::getpid())));
    fs::remove_all(*root);
    scenes = new std::vector<Tiled_scene>;
    for (const auto preset : {sml::synth::Preset::street, sml::synth::Preset::fountain, sml::synth::Preset::courtyard})
      for (const std::uint64_t seed : {1, 2}) {
        sml::synth::Synth_options o;
        o.preset = preset;
        o.seed = seed;
        o.faces = 20000;
        o.views = 4;
        o.width = 240;
        o.height = 180;
        Tiled_scene s;
        s.name = std::string(sml::synth::preset_name(preset)) + " seed " + std::to_string(seed);
        const fs::path dir = *root / (std::string(sml::synth::preset_name(preset)) + std::to_string(seed));
        sml::synth::synthesize_scene(o, dir);
        s.scene = sml::read_scene(dir);
        const sml::Triangle_arrays tris = sml::make_triangle_arrays(s.scene.mesh);
        s.geometry = sml::compute_face_geometry(s.scene.mesh, tris);
        s.costs = sml::data_costs(sml::class_evidence_of_triangles(tris, s.scene.views, s.scene.classes, {}));
        scenes->push_back(std::move(s));
      }
  }
  static void TearDownTestSuite()
  {
    std::error_code ec;
    fs::remove_all(*root, ec);
    delete scenes;
    delete root;
  }

  static std::vector<int> label(const Tiled_scene& s, const sml::Labeling_options& o, sml::Labeling_report& report)
  {
    return sml::label_from_data_costs(s.geometry, s.costs, s.scene.classes, o, report);
  }
  static sml::Labeling_options tiled(int tile_size, int halo, const char* prior = "local")
  {
    sml::Labeling_options o;
    o.prior = prior;
    o.tiling.tile_size = tile_size;
    o.tiling.halo = halo;
    return o;
  }

  static void expect_steps_never_rise(const sml::Tiled_solve_report& t, const std::string& what)
  {
    ASSERT_TRUE(t.tiled) << what;
    ASSERT_FALSE(t.steps.empty()) << what;
    double previous = t.initial_energy;
    for (const sml::Tiled_solve_step& step : t.steps) {
      EXPECT_LE(step.energy, previous) << what << ", step " << step.name;
      previous = step.energy;
    }
  }

  static fs::path* root;
  static std::vector<Tiled_scene>* scenes;
};

fs::path* Tiled_labeling::root = nullptr;
std::vector<Tiled_scene>* Tiled_labeling::scenes = nullptr;

TEST_F(Tiled_labeling, OneTileIsUntiledBitForBit)
{
  for (const Tiled_scene& s : *scenes) {
    sml::Labeling_report ru, rt;
    const std::vector<int> untiled = label(s, tiled(0, 1), ru);
    const std::vector<int> one = label(s, tiled(1 << 20, 1), rt);
    ASSERT_TRUE(rt.fine_tiling.tiled) << s.name;
    EXPECT_EQ(rt.fine_tiling.tiles, 1u) << s.name;
    EXPECT_FALSE(ru.fine_tiling.tiled) << s.name;
    EXPECT_EQ(one, untiled) << s.name;
    EXPECT_EQ(rt.coarse.energy, ru.coarse.energy) << s.name;  // exactly
    EXPECT_EQ(rt.fine.energy, ru.fine.energy) << s.name;
    EXPECT_EQ(rt.total_energy, ru.total_energy) << s.name;
  }
}

TEST_F(Tiled_labeling, EnergyCloseToUntiled)
{
  // Measured (doc/scale_out.md): within 0.1% for tiles of 2 cells with a halo
  // of 1 on street and fountain; courtyard, and tiles of one cell (a few
  // hundred to a few thousand faces at this size), are off by up to about 1.4%:
  // its closed courtyard's labels are decided far from the seams. The bounds
  // below are those figures, so a regression fails.
  double worst = 0.0;
  for (const Tiled_scene& s : *scenes) {
    sml::Labeling_report ru, ru_none;
    label(s, tiled(0, 1), ru);
    label(s, tiled(0, 1, "none"), ru_none);
    const bool courtyard = s.name.rfind("courtyard", 0) == 0;
    for (const int tile_size : {1, 2})
      for (const int halo : {0, 1}) {
        const std::string what = s.name + ", tile size " + std::to_string(tile_size) + ", halo " + std::to_string(halo);
        sml::Labeling_report rt, rt_none;
        label(s, tiled(tile_size, halo), rt);
        label(s, tiled(tile_size, halo, "none"), rt_none);
        ASSERT_GT(rt.coarse_tiling.tiles, 1u) << what;
        // The coarse problem is the same tiled or not, and so is the fine
        // problem of a prior that reads no coarse labeling; with the local
        // prior the fine problem follows the coarse labels.
        const double ratios[] = {rt.coarse.energy / ru.coarse.energy, rt_none.fine.energy / ru_none.fine.energy,
                                 rt.fine.energy / ru.fine.energy};
        const double bound = tile_size == 2 && halo == 1 && !courtyard ? 1.001 : 1.02;
        for (const double r : ratios) {
          EXPECT_LE(r, bound) << what;
          worst = std::max(worst, r);
        }
        std::printf("%s: tiled / untiled energy coarse %.5f, fine (none) %.5f, fine (local) %.5f\n", what.c_str(),
                    ratios[0], ratios[1], ratios[2]);
        expect_steps_never_rise(rt.coarse_tiling, what + ", coarse");
        expect_steps_never_rise(rt.fine_tiling, what + ", fine");
        expect_steps_never_rise(rt_none.fine_tiling, what + ", fine (none)");
        EXPECT_EQ(rt.fine.energy, rt.fine_tiling.steps.back().energy) << what;
        EXPECT_EQ(rt.fine_tiling.options.halo, halo);
      }
  }
  std::printf("largest tiled / untiled energy: %.5f\n", worst);
}

TEST_F(Tiled_labeling, LabelsDoNotDependOnTheThreadCount)
{
  for (std::size_t k = 0; k < scenes->size(); k += 2) {
    const Tiled_scene& s = (*scenes)[k];
    std::vector<int> reference;
    double reference_energy = 0.0;
    for (const int threads : {1, 2, 4}) {
      const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
      sml::Labeling_report r;
      const std::vector<int> labels = label(s, tiled(1, 1), r);
      ASSERT_GT(r.fine_tiling.tiles, 1u);
      if (reference.empty()) {
        reference = labels;
        reference_energy = r.total_energy;
      } else {
        EXPECT_EQ(labels, reference) << s.name << ", " << threads << " threads";
        EXPECT_EQ(r.total_energy, reference_energy) << s.name << ", " << threads << " threads";
      }
    }
  }
}

TEST_F(Tiled_labeling, AutomaticSizeLeavesSmallScenesUntiled)
{
  const Tiled_scene& s = scenes->front();
  sml::Labeling_report r;
  sml::Labeling_options o;  // the default: untiled (doc/scale_out.md)
  EXPECT_EQ(o.tiling.tile_size, 0);
  o.tiling.tile_size = sml::Labeling_options::Tiling::automatic;
  label(s, o, r);
  EXPECT_FALSE(r.fine_tiling.tiled);
  // The rule itself: a few tiles of at most the target size on average.
  const std::vector<sml::Cell_coordinates> cells =
    sml::lattice_cells(s.geometry.normals, s.geometry.centroids, o.local, r.frame);
  EXPECT_EQ(sml::automatic_tile_size(cells), 0);         // 20k faces: untiled
  const int n = sml::automatic_tile_size(cells, 2000);  // as if the target were 2000 faces
  ASSERT_GE(n, 1);
  const sml::Tile_plan plan = sml::make_tile_plan(cells, n);
  EXPECT_GT(plan.num_tiles(), 1u);
  if (n > 1) EXPECT_LE(cells.size(), 2000 * plan.num_tiles());
}

TEST_F(Tiled_labeling, TilesPlannedTellsTheRegionsOnceBeforeTheDataTerm)
{
  const Tiled_scene& s = scenes->front();
  for (const int halo : {0, 2}) {
    sml::Labeling_options o = tiled(1, halo);
    std::vector<std::string> stages, stages_when_planned;
    std::vector<sml::Tile_plan_sizes> calls;
    o.stage_done = [&](const char* stage) { stages.push_back(stage); };
    o.tiles_planned = [&](const sml::Tile_plan_sizes& t) {
      calls.push_back(t);
      stages_when_planned = stages;
    };
    const sml::Scene_labeling result = sml::label_scene(s.scene, o);
    ASSERT_EQ(calls.size(), 1u) << "halo " << halo;
    const sml::Tile_plan_sizes& t = calls.front();
    EXPECT_EQ(stages_when_planned, std::vector<std::string>{"graph"}) << "halo " << halo;
    EXPECT_EQ(stages, (std::vector<std::string>{"graph", "visibility+data", "coarse solve", "prior", "fine solve"}));
    EXPECT_EQ(t.tile_size, 1);
    EXPECT_EQ(t.halo, halo);
    EXPECT_EQ(t.faces, s.scene.mesh.number_of_faces());
    // The sizes are those of the solve's tiles and regions.
    const sml::Tiled_solve_report& fine = result.report.fine_tiling;
    ASSERT_TRUE(fine.tiled);
    ASSERT_EQ(t.core_sizes.size(), fine.tiles);
    ASSERT_EQ(t.region_sizes.size(), fine.tiles);
    std::size_t cores = 0;
    for (const std::size_t c : t.core_sizes) cores += c;
    EXPECT_EQ(cores, t.faces);
    EXPECT_EQ(*std::max_element(t.core_sizes.begin(), t.core_sizes.end()), fine.largest_tile);
    EXPECT_EQ(*std::max_element(t.region_sizes.begin(), t.region_sizes.end()), fine.largest_region);
    for (std::size_t k = 0; k < t.core_sizes.size(); ++k) {
      if (halo == 0) EXPECT_EQ(t.region_sizes[k], t.core_sizes[k]);
      else EXPECT_GE(t.region_sizes[k], t.core_sizes[k]);
    }
    if (halo > 0)
      EXPECT_GT(std::accumulate(t.region_sizes.begin(), t.region_sizes.end(), std::size_t(0)), t.faces);
  }
  // A throwing hook stops the run before the data term; an untiled run never calls it.
  sml::Labeling_options o = tiled(1, 1);
  std::vector<std::string> stages;
  o.stage_done = [&](const char* stage) { stages.push_back(stage); };
  o.tiles_planned = [](const sml::Tile_plan_sizes&) { throw std::runtime_error("over the bound"); };
  EXPECT_THROW(sml::label_scene(s.scene, o), std::runtime_error);
  EXPECT_EQ(stages, std::vector<std::string>{"graph"});
  o.tiling.tile_size = 0;
  stages.clear();
  EXPECT_NO_THROW(sml::label_scene(s.scene, o));
  EXPECT_EQ(stages.front(), "visibility+data");
  // Data costs given: called once, before the solves.
  int calls = 0;
  sml::Labeling_options d = tiled(1, 1);
  d.tiles_planned = [&calls](const sml::Tile_plan_sizes&) { ++calls; };
  sml::Labeling_report r;
  label(s, d, r);
  EXPECT_EQ(calls, 1);
}

TEST_F(Tiled_labeling, ProgramReportsTilesAndRefusesBadValues)
{
  ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
  const fs::path scene = *root / "street1", out = *root / "out";
  const sml_test::Run_result r = sml_test::run_sml(
    "-q --threads 2 label --scene " + sml_test::quoted(scene) + " --out " + sml_test::quoted(out) +
      " --tile-size 1 --halo 0 --seam-width 5", *root);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(sml_test::read_text(out / "report.json"));
  const nlohmann::json& t = j["result"]["tiling"];
  EXPECT_EQ(t["tile_size"], 1);
  EXPECT_EQ(t["halo"], 0);
  EXPECT_EQ(t["seam_width"], 5);
  EXPECT_GT(t["tiles"].get<int>(), 1);
  ASSERT_TRUE(t["fine"]["steps"].is_array());
  EXPECT_EQ(t["fine"]["steps"][0]["step"], "tiles");
  EXPECT_EQ(t["fine"]["steps"].back()["energy"].get<double>(), j["result"]["fine"]["energy"].get<double>());
  EXPECT_EQ(j["parameters"]["tile_size"], 1);
  for (const char* bad : {"--tile-size x", "--tile-size -2", "--halo -1", "--seam-width 1.5"}) {
    const sml_test::Run_result b = sml_test::run_sml(
      "-q label --scene " + sml_test::quoted(scene) + " --out " + sml_test::quoted(*root / "bad") + " " + bad, *root);
    EXPECT_EQ(b.exit_code, 2) << bad << ": " << b.output;
  }
}

TEST_F(Tiled_labeling, WithoutTileSizeARunOverTheMemoryBoundIsTiledToFitIt)
{
  // The "without --tile-size, a size chosen from the memory bound":
  // untiled when it fits, else the largest tile size whose estimate fits.
  ASSERT_TRUE(fs::exists(sml_test::sml_program())) << sml_test::sml_program() << " is not built (target sml_program)";
  const fs::path scene = *root / "street1";
  const auto run = [&](const std::string& options, const fs::path& out) {
    fs::remove_all(out);
    return sml_test::run_sml("--threads 2 label --scene " + sml_test::quoted(scene) + " --out " + sml_test::quoted(out) +
                               " --halo 0 " + options,
                             *root);
  };
  const sml_test::Run_result untiled = run("--tile-size 0 --max-memory 1", *root / "mem_untiled");
  ASSERT_EQ(untiled.exit_code, 5) << untiled.output;
  const std::size_t at = untiled.output.find("needs about ");
  ASSERT_NE(at, std::string::npos) << untiled.output;
  const double untiled_mib = std::stod(untiled.output.substr(at + 12));
  const double faces = 20000;
  const auto kib = [](double mib) { return std::to_string(std::llround(mib * 1024)) + "K"; };
  // Below the untiled estimate (3 digits: within 0.05 MiB), above the tiled
  // ones of small regions (about 2 MiB lower for 20k faces with halo 0).
  const std::string bound = " --max-memory " + kib(untiled_mib - 0.3);

  const fs::path chosen = *root / "mem_chosen";
  const sml_test::Run_result r = run(bound, chosen);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tiles chosen to fit it"), std::string::npos) << r.output;
  const nlohmann::json j = nlohmann::json::parse(sml_test::read_text(chosen / "report.json"));
  EXPECT_EQ(j["parameters"]["tile_size"], "memory");
  const int n = j["result"]["tiling"]["tile_size"].get<int>();
  ASSERT_GE(n, 1);
  std::cout << "[ chosen   ] tile size " << n << " under" << bound << " (untiled " << untiled_mib << " MiB)\n";
  EXPECT_GE(j["result"]["tiling"]["tiles"].get<int>(), 2);
  // The same labels as the size given by hand, without a bound.
  const fs::path by_hand = *root / "mem_by_hand";
  const sml_test::Run_result h = run("--tile-size " + std::to_string(n), by_hand);
  ASSERT_EQ(h.exit_code, 0) << h.output;
  EXPECT_TRUE(sml_test::read_text(chosen / "labels.txt") == sml_test::read_text(by_hand / "labels.txt"));
  // The largest size that fits: the next one that still tiles does not.
  const fs::path next = *root / "mem_next";
  const sml_test::Run_result larger = run("--tile-size " + std::to_string(n + 1), next);
  ASSERT_EQ(larger.exit_code, 0) << larger.output;
  if (nlohmann::json::parse(sml_test::read_text(next / "report.json"))["result"]["tiling"]["tiles"].get<int>() >= 2) {
    const sml_test::Run_result over = run("--tile-size " + std::to_string(n + 1) + bound, next);
    EXPECT_EQ(over.exit_code, 5) << "tile size " << n + 1 << ": " << over.output;
  }
  // The untiled run asked for by name is refused under the same bound.
  const sml_test::Run_result asked = run("--tile-size 0" + bound, *root / "mem_asked");
  EXPECT_EQ(asked.exit_code, 5) << asked.output;
  // Below what any tiling needs (the solve's 280 bytes a face, less the 54
  // a tiled run adds, with 25% headroom): refused at once, nothing written.
  const fs::path none = *root / "mem_none";
  const sml_test::Run_result low =
    run(" --max-memory " + kib(untiled_mib - 250.0 * 1.25 * faces / double(1 << 20)), none);
  EXPECT_EQ(low.exit_code, 5) << low.output;
  EXPECT_EQ(low.output.find("tiles chosen"), std::string::npos) << low.output;
  EXPECT_FALSE(fs::exists(none / "labels.txt"));
}

} // namespace

} // namespace sml_tiled_labeling_test
