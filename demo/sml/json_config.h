// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_JSON_CONFIG_H
#define SML_DEMO_JSON_CONFIG_H

// --config FILE.json for CLI11: CLI11 2.1 reads TOML and INI only, so this
// formatter reads a JSON object with nlohmann-json. Keys are the long option
// names without dashes ("mu1", "cell-size"); values are numbers, strings,
// booleans (flags) or arrays (repeatable or multi-value options). Options on
// the command line win over the file.

#include <CLI/CLI.hpp>

namespace sml::cli {

class Json_config : public CLI::Config
{
public:
  /// \param app the program: keys that are not its own options go to the
  /// subcommand being run (config files are read after the command line).
  explicit Json_config(const CLI::App* app) : m_app(app) {}
  std::string to_config(const CLI::App* app, bool default_also, bool write_description,
                        std::string prefix) const override;
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override;

private:
  const CLI::App* m_app;
};

} // namespace sml::cli

#endif // SML_DEMO_JSON_CONFIG_H
