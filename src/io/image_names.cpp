// SPDX-License-Identifier: GPL-3.0-or-later
#include "io/image_names.h"

#include "io/text_parsing.h"

#include <filesystem>

namespace sml::internal {

std::string image_name_problem(const std::string& name)
{
  const std::filesystem::path p(name);
  if (p.has_root_directory() || p.has_root_name())
    return internal::quoted(name) + " is an absolute path; expected a name relative to the scene's image folders "
                          "(COLMAP's convention), which would otherwise read files outside the scene";
  // Lexically, so that a folder that does not exist yet (likelihoods/) is judged the same way.
  int depth = 0;
  for (const std::filesystem::path& part : p) {
    if (part == "..") --depth;
    else if (part != "." && !part.empty()) ++depth;
    if (depth < 0)
      return internal::quoted(name) + " climbs out of the scene's folders ('..'); expected a name relative to the scene's "
                            "image folders (COLMAP's convention)";
  }
  return std::string();
}

std::string image_stem(const std::string& name)
{
  std::filesystem::path stem(name);
  stem.replace_extension();
  return stem.generic_string();
}

std::string Image_stems::add(const std::string& stem, const std::string& name, const std::string& where)
{
  const auto [it, fresh] = m_first.try_emplace(stem, name, where);
  if (fresh) return std::string();
  return "images " + internal::quoted(it->second.first) + " (" + it->second.second + ") and " + internal::quoted(name) +
         " share the stem " + internal::quoted(stem) + ", so both would read likelihoods/" + stem + ".npy (or .png) and gt/" +
         stem + ".png; rename one of the images";
}

} // namespace sml::internal
