// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_IMAGE_NAMES_H
#define SML_IO_IMAGE_NAMES_H

// The checks on an image NAME of a COLMAP model (images.txt / images.bin),
// shared by the text and the binary reader: a NAME is a path relative to the
// scene's image folders (COLMAP's convention), and two images may not share
// the stem that names their likelihood and ground-truth files.

#include <map>
#include <string>

namespace sml::internal {

/// What is wrong with `name` as an image NAME, or "" when it is fine: an
/// absolute path, or one that climbs out of the folder it is relative to
/// (`../x.jpg`, `a/../../x.jpg`); either would read files outside the scene.
std::string image_name_problem(const std::string& name);

/// The NAME without its extension (`sub/img_01.jpg` -> `sub/img_01`).
std::string image_stem(const std::string& name);

/// Remembers the stem of every image: add() returns "" or, when `name`'s stem
/// is already taken by another image, the message naming both.
class Image_stems
{
public:
  std::string add(const std::string& stem, const std::string& name, const std::string& where);

private:
  std::map<std::string, std::pair<std::string, std::string>> m_first;  // stem -> (NAME, where it was)
};

} // namespace sml::internal

#endif // SML_IO_IMAGE_NAMES_H
