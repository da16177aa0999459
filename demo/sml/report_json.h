// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_REPORT_JSON_H
#define SML_DEMO_REPORT_JSON_H

// report.json pieces shared by the subcommands.

#include <sml/io/scene_io.h>
#include <sml/label_faces.h>
#include <sml/scene.h>

#include <nlohmann/json.hpp>

namespace sml::cli {

nlohmann::json class_names_json(const std::vector<Class_info>& classes);
/// One solve's figures (report.json's result.coarse and result.fine, Python's solve_potts info).
nlohmann::json solve_json(const Alpha_expansion_result& result);
/// The tiles of a labeling's solves and the energy after every step (doc/scale_out.md); tile_size 0: untiled.
nlohmann::json tiling_json(const Labeling_report& report);
nlohmann::json labeling_options_json(const Labeling_options& options, const Labeling_report& report);
/// The run's figures (report.json's result). With `--method argmax` there is no
/// energy: the energies of the coarse and fine solves and of result.energy are null.
nlohmann::json labeling_report_json(const Labeling_report& report, const Labeling_options& options);
/// How the views' visibility came from the cache (report.json's result.visibility_cache).
nlohmann::json visibility_cache_json(const std::vector<View_coverage>& views);
/// What reading the mesh repaired or found (report.json's input_repairs); `mesh_vertices`: the repaired mesh's.
nlohmann::json mesh_repairs_json(const Mesh_read_report& report, std::size_t mesh_vertices);

} // namespace sml::cli

#endif // SML_DEMO_REPORT_JSON_H
