// SPDX-License-Identifier: GPL-3.0-or-later
// The two JSON formats of the segmentation stage: the model description and
// the class map (doc/manual.md, "Segmentation networks").
#include <sml/segmentation.h>

#include <sml/error.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace sml {

namespace {

using json = nlohmann::json;

json read_json_object(const std::filesystem::path& path, const char* what)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Input_error(path, std::string("missing (") + what + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Input_error(path, "cannot be opened");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw Input_error(path, std::string("not valid JSON (") + e.what() + "), expected " + what);
  }
  if (!j.is_object()) throw Input_error(path, std::string("expected a JSON object: ") + what);
  return j;
}

/// Field access with messages "field input.width: ...".
class Fields
{
public:
  Fields(const std::filesystem::path& file, const json& root) : m_file(file), m_root(root) {}

  const json* find(const std::string& dotted) const
  {
    const json* node = &m_root;
    std::size_t start = 0;
    while (true) {
      const std::size_t dot = dotted.find('.', start);
      const std::string key = dotted.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
      if (!node->is_object()) return nullptr;
      const auto it = node->find(key);
      if (it == node->end()) return nullptr;
      node = &*it;
      if (dot == std::string::npos) return node;
      start = dot + 1;
    }
  }
  const json& need(const std::string& dotted) const
  {
    const json* node = find(dotted);
    if (!node) error(dotted, "missing");
    return *node;
  }
  [[noreturn]] void error(const std::string& field, const std::string& message) const
  {
    throw Input_error(m_file, "field " + field + ": " + message);
  }
  std::string string(const std::string& field, const std::string& fallback, bool required) const
  {
    const json* node = required ? &need(field) : find(field);
    if (!node) return fallback;
    if (!node->is_string()) error(field, "expected a string, found " + node->dump());
    return node->get<std::string>();
  }
  int positive_int(const std::string& field, bool required) const
  {
    const json* node = required ? &need(field) : find(field);
    if (!node) return 0;
    if (!node->is_number_integer() || node->get<long long>() <= 0 || node->get<long long>() > 1000000)
      error(field, "expected a positive integer, found " + node->dump());
    return node->get<int>();
  }
  double number(const std::string& field, double fallback) const
  {
    const json* node = find(field);
    if (!node) return fallback;
    if (!node->is_number() || !std::isfinite(node->get<double>()))
      error(field, "expected a finite number, found " + node->dump());
    return node->get<double>();
  }
  std::array<double, 3> triple(const std::string& field, std::array<double, 3> fallback, bool positive) const
  {
    const json* node = find(field);
    if (!node) return fallback;
    if (!node->is_array() || node->size() != 3)
      error(field, "expected an array of 3 numbers (one per input channel), found " + node->dump());
    std::array<double, 3> v{};
    for (std::size_t i = 0; i < 3; ++i) {
      const json& x = (*node)[i];
      if (!x.is_number() || !std::isfinite(x.get<double>()) || (positive && !(x.get<double>() > 0)))
        error(field, std::string("expected an array of 3 ") + (positive ? "positive " : "") + "numbers, found " +
                       node->dump());
      v[i] = x.get<double>();
    }
    return v;
  }

private:
  std::filesystem::path m_file;
  const json& m_root;
};

std::string quoted(const std::string& s) { return "'" + s + "'"; }

std::string joined(const std::vector<std::string>& names)
{
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + quoted(n);
  return s;
}

} // namespace

Segmentation_model_description read_segmentation_model_description(const std::filesystem::path& path)
{
  const json root = read_json_object(path, "a segmentation model description");
  const Fields f(path, root);
  Segmentation_model_description d;
  d.file = path;
  d.name = f.string("name", "", false);
  d.format = f.string("format", "onnx", false);
  const std::string network = f.string("file", "", true);
  if (network.empty()) f.error("file", "empty, expected the network file's name");
  d.network = std::filesystem::path(network).is_absolute() ? std::filesystem::path(network)
                                                            : path.parent_path() / network;
  d.input_width = f.positive_int("input.width", true);
  d.input_height = f.positive_int("input.height", true);
  const std::string layout = f.string("input.layout", "NCHW", false);
  if (layout != "NCHW") f.error("input.layout", quoted(layout) + " is not supported, expected 'NCHW'");
  const std::string order = f.string("input.channel_order", "BGR", false);
  if (order != "BGR" && order != "RGB") f.error("input.channel_order", quoted(order) + ", expected 'BGR' or 'RGB'");
  d.bgr = order == "BGR";
  d.scale = f.number("input.scale", 1.0);
  d.mean = f.triple("input.mean", d.mean, false);
  d.stddev = f.triple("input.std", d.stddev, true);
  d.output_name = f.string("output.name", "", false);
  const std::string out_layout = f.string("output.layout", "NCHW", false);
  if (out_layout != "NCHW") f.error("output.layout", quoted(out_layout) + " is not supported, expected 'NCHW'");
  d.output_channels = f.positive_int("output.channels", true);
  d.output_width = f.positive_int("output.width", false);
  d.output_height = f.positive_int("output.height", false);
  const std::string scores = f.string("output.scores", "logits", false);
  if (scores != "logits" && scores != "probabilities")
    f.error("output.scores", quoted(scores) + ", expected 'logits' or 'probabilities'");
  d.logits = scores == "logits";
  d.memory_bytes_per_input_pixel = f.positive_int("memory.bytes_per_input_pixel", false);
  if (d.memory_bytes_per_input_pixel == 0) d.memory_bytes_per_input_pixel = 300;  // ESPNet's, measured

  const json& classes = f.need("classes");
  if (!classes.is_array()) f.error("classes", "expected an array of class names, found " + classes.dump());
  std::set<std::string> seen;
  for (const json& c : classes) {
    if (!c.is_string() || c.get<std::string>().empty())
      f.error("classes", "expected class names (non-empty strings), found " + c.dump());
    if (!seen.insert(c.get<std::string>()).second)
      f.error("classes", "duplicate class name " + quoted(c.get<std::string>()));
    d.classes.push_back(c.get<std::string>());
  }
  if (int(d.classes.size()) != d.output_channels)
    f.error("classes", std::to_string(d.classes.size()) + " names, expected one per output channel (output.channels = " +
                         std::to_string(d.output_channels) + ")");
  return d;
}

Segmentation_class_map read_segmentation_class_map(const std::filesystem::path& path,
                                                   const Segmentation_model_description& model,
                                                   const std::vector<Class_info>& classes)
{
  const json root = read_json_object(path, "a class map");
  const Fields f(path, root);
  const std::string ignore = f.string("ignore", "ignore", false);
  std::map<std::string, int> scene;
  for (const Class_info& c : classes) scene[c.name] = c.index;
  if (ignore.empty() || scene.count(ignore))
    f.error("ignore", quoted(ignore) + " cannot mean ignore: it is " + (ignore.empty() ? "empty" : "a scene class"));

  std::set<std::string> targets;  // target_classes, when given
  const bool has_targets = f.find("target_classes") != nullptr;
  if (has_targets) {
    const json& t = f.need("target_classes");
    if (!t.is_array()) f.error("target_classes", "expected an array of class names, found " + t.dump());
    for (const json& c : t) {
      if (!c.is_string()) f.error("target_classes", "expected class names, found " + c.dump());
      if (!scene.count(c.get<std::string>()))
        f.error("target_classes", "class " + quoted(c.get<std::string>()) + " is not a class of the scene (classes.txt)");
      targets.insert(c.get<std::string>());
    }
  }

  const json& map = f.need("map");
  if (!map.is_object()) f.error("map", "expected an object {\"<network class>\": \"<scene class>\" | \"" + ignore + "\"}");
  std::map<std::string, int> channel;
  for (std::size_t k = 0; k < model.classes.size(); ++k) channel[model.classes[k]] = int(k);
  Segmentation_class_map m;
  m.file = path;
  m.num_classes = int(classes.size());
  m.target.assign(model.classes.size(), -2);
  for (auto it = map.begin(); it != map.end(); ++it)
    if (!channel.count(it.key()))
      f.error("map", "network class " + quoted(it.key()) + " is not a class of the network (" +
                       model.file.filename().string() + " classes: " + joined(model.classes) + ")");
  // In the network's channel order, so that the first error is the first channel's.
  for (std::size_t k = 0; k < model.classes.size(); ++k) {
    const auto it = map.find(model.classes[k]);
    if (it == map.end()) continue;
    if (!it->is_string())
      f.error("map." + it.key(), "expected a scene class name or '" + ignore + "', found " + it->dump());
    const std::string target = it->get<std::string>();
    if (target == ignore) {
      m.target[k] = -1;
      continue;
    }
    const auto s = scene.find(target);
    if (s == scene.end())
      f.error("map." + it.key(), "target " + quoted(target) + " is not a class of the scene (classes.txt) nor '" +
                                   ignore + "'");
    if (has_targets && !targets.count(target))
      f.error("map." + it.key(), "target " + quoted(target) + " is not listed in target_classes");
    m.target[k] = s->second;
  }
  std::vector<std::string> unnamed;
  for (std::size_t k = 0; k < m.target.size(); ++k)
    if (m.target[k] == -2) unnamed.push_back(model.classes[k]);
  if (!unnamed.empty())
    f.error("map", "network class" + std::string(unnamed.size() > 1 ? "es " : " ") + joined(unnamed) +
                     " not mapped; every class of " + model.file.filename().string() +
                     " needs a scene class or '" + ignore + "'");
  std::vector<std::string> unreachable;
  for (const Class_info& c : classes)
    if (std::find(m.target.begin(), m.target.end(), c.index) == m.target.end()) unreachable.push_back(c.name);
  if (!unreachable.empty())
    f.error("map", "scene class" + std::string(unreachable.size() > 1 ? "es " : " ") + joined(unreachable) +
                     " of classes.txt " + (unreachable.size() > 1 ? "are" : "is") +
                     " the target of no network class; every scene class must be reachable");
  return m;
}

std::filesystem::path default_segmentation_class_map(const Segmentation_model_description& model,
                                                     const std::vector<Class_info>& classes)
{
  std::set<std::string> names;
  for (const Class_info& c : classes) names.insert(c.name);
  const std::filesystem::path folder = model.file.parent_path().empty() ? "." : model.file.parent_path();
  std::vector<std::filesystem::path> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
    const std::filesystem::path p = entry.path();
    if (p.extension() != ".json" || std::filesystem::equivalent(p, model.file, ec)) continue;
    std::ifstream in(p, std::ios::binary);
    const json j = json::parse(in, nullptr, false);
    if (!j.is_object() || !j.contains("map") || !j.contains("model") || !j.contains("target_classes")) continue;
    if (!j["model"].is_string() || j["model"].get<std::string>() != model.file.filename().string()) continue;
    if (!j["target_classes"].is_array()) continue;
    std::set<std::string> targets;
    for (const json& t : j["target_classes"])
      if (t.is_string()) targets.insert(t.get<std::string>());
    if (targets == names) found.push_back(p);
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> scene_names;
  for (const Class_info& c : classes) scene_names.push_back(c.name);
  if (found.empty())
    throw Input_error(model.file, "no class map given, and none in " + folder.string() + " is for this model (\"model\": \"" +
                                    model.file.filename().string() + "\") with the scene's classes (" +
                                    joined(scene_names) + ") as \"target_classes\"; give one (--class-map)");
  if (found.size() > 1) {
    std::vector<std::string> files;
    for (const auto& p : found) files.push_back(p.filename().string());
    throw Input_error(model.file, "no class map given, and several in " + folder.string() +
                                    " fit the scene's classes (" + joined(files) + "); choose one (--class-map)");
  }
  return found.front();
}

} // namespace sml
