// SPDX-License-Identifier: GPL-3.0-or-later
#include "json_config.h"

#include <nlohmann/json.hpp>

namespace sml::cli {

namespace {

std::string scalar_text(const nlohmann::json& v, const std::string& key)
{
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) return nlohmann::json(v).dump(); // shortest round-trip text
  throw CLI::ConversionError("--config: key '" + key + "' must be a number, a string, a boolean or an array of those");
}

} // namespace

std::vector<CLI::ConfigItem> Json_config::from_config(std::istream& input) const
{
  // CLI11 reads the file after the command line, so the --config option already holds its name.
  const CLI::Option* config = m_app->get_config_ptr();
  const std::string file = config && config->count() > 0 ? config->as<std::string>() : std::string("the config file");
  nlohmann::json j;
  try {
    input >> j;
  } catch (const nlohmann::json::exception& e) {
    throw CLI::ConversionError(std::string("--config: not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw CLI::ConversionError("--config: expected a JSON object of option names and values");
  std::vector<std::string> parents;
  const CLI::App* command = nullptr;
  for (const CLI::App* sub : m_app->get_subcommands()) {
    parents = {sub->get_name()};
    command = sub;
  }
  std::vector<CLI::ConfigItem> items;
  for (const auto& [key, value] : j.items()) {
    CLI::ConfigItem item;
    item.name = key;
    // A misspelt key would otherwise be dropped silently and its default used:
    // an unknown key is a usage error (exit 2) naming the key and the file.
    if (m_app->get_option_no_throw("--" + key) == nullptr) {
      if (command == nullptr || command->get_option_no_throw("--" + key) == nullptr)
        throw CLI::ConfigError(file + ": unknown key '" + key + "': not an option of sml" +
                               (command ? " " + command->get_name() : std::string()) +
                               " (keys are the long option names without dashes)");
      item.parents = parents;
    }
    if (value.is_array())
      for (const auto& v : value) item.inputs.push_back(scalar_text(v, key));
    else
      item.inputs.push_back(scalar_text(value, key));
    items.push_back(std::move(item));
  }
  return items;
}

std::string Json_config::to_config(const CLI::App* app, bool default_also, bool, std::string) const
{
  nlohmann::json j = nlohmann::json::object();
  for (const CLI::Option* opt : app->get_options()) {
    if (opt->get_lnames().empty() || !opt->get_configurable()) continue;
    const std::string name = opt->get_lnames().front();
    if (opt->count() > 0) {
      const auto& results = opt->results();
      if (results.size() == 1) j[name] = results.front();
      else j[name] = results;
    } else if (default_also && !opt->get_default_str().empty()) {
      j[name] = opt->get_default_str();
    }
  }
  return j.dump(2);
}

} // namespace sml::cli
