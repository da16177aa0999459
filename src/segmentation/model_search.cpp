// SPDX-License-Identifier: GPL-3.0-or-later
// Where a model named on the command line is found: a file, or the name of a
// folder of models (SML_MODEL_PATH, the installed models, the source tree's).
#include <sml/segmentation.h>

#include <sml/error.h>

#include <algorithm>
#include <cstdlib>
#include <set>

namespace sml {

namespace {

bool is_bare_name(const std::string& s)
{
  return !s.empty() && s.find('/') == std::string::npos && s != "." && s != ".." &&
         std::filesystem::path(s).extension().empty();
}

} // namespace

std::vector<std::filesystem::path> segmentation_model_folders()
{
  std::vector<std::filesystem::path> folders;
  if (const char* env = std::getenv("SML_MODEL_PATH")) {
    const std::string s(env);
    std::size_t begin = 0;
    while (begin <= s.size()) {
      const std::size_t end = std::min(s.find(':', begin), s.size());
      if (end > begin) folders.emplace_back(s.substr(begin, end - begin));
      begin = end + 1;
    }
  }
  // Beside the running program as `cmake --install --prefix P` lays it out
  // (P/bin/sml, P/share/sml/models), wherever P was moved to; then the prefix
  // configured at build time.
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path beside =
    ec ? std::filesystem::path() : exe.parent_path().parent_path() / "share" / "sml" / "models";
  if (!beside.empty()) folders.push_back(beside);
#ifdef SML_MODELS_INSTALL_DIR
  if (std::filesystem::path(SML_MODELS_INSTALL_DIR) != beside) folders.emplace_back(SML_MODELS_INSTALL_DIR);
#endif
#ifdef SML_MODELS_SOURCE_DIR
  folders.emplace_back(SML_MODELS_SOURCE_DIR);
#endif
  return folders;
}

std::vector<std::string> available_segmentation_models()
{
  std::set<std::string> names;
  for (const std::filesystem::path& folder : segmentation_model_folders()) {
    std::error_code ec;
    for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec))
      if (std::filesystem::is_regular_file(it->path() / "model.json", ec)) names.insert(it->path().filename().string());
  }
  return {names.begin(), names.end()};
}

std::filesystem::path find_segmentation_model(const std::string& name_or_path)
{
  std::error_code ec;
  const std::filesystem::path given(name_or_path);
  if (std::filesystem::is_regular_file(given, ec)) return given;
  if (std::filesystem::is_directory(given, ec) && std::filesystem::is_regular_file(given / "model.json", ec))
    return given / "model.json";
  if (!is_bare_name(name_or_path)) throw Input_error(given, "missing (the segmentation model description)");
  std::string looked;
  for (const std::filesystem::path& folder : segmentation_model_folders()) {
    const std::filesystem::path candidate = folder / name_or_path / "model.json";
    if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
    looked += (looked.empty() ? "" : ", ") + folder.string();
  }
  std::string known;
  for (const std::string& n : available_segmentation_models()) known += (known.empty() ? "" : ", ") + n;
  throw Input_error(given, "no such file, and no model of that name in " +
                             (looked.empty() ? std::string("any model folder") : looked) +
                             " (models there: " + (known.empty() ? std::string("none") : known) +
                             "; SML_MODEL_PATH adds folders)");
}

} // namespace sml
