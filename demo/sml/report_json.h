// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_REPORT_JSON_H
#define SML_DEMO_REPORT_JSON_H

// report.json pieces shared by the subcommands.

#include <sml/label_faces.h>
#include <sml/scene.h>

#include <nlohmann/json.hpp>

namespace sml::cli {

nlohmann::json class_names_json(const std::vector<Class_info>& classes);
nlohmann::json labeling_options_json(const Labeling_options& options, const Labeling_report& report);
/// One solve's figures (report.json's result.coarse and result.fine, Python's solve_potts info).
nlohmann::json solve_json(const Alpha_expansion_result& result);
nlohmann::json labeling_report_json(const Labeling_report& report);

} // namespace sml::cli

#endif // SML_DEMO_REPORT_JSON_H
