// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_DEMO_OPTION_NAMES_H
#define SML_DEMO_OPTION_NAMES_H

// The words of the program's options and of report.json for the library's
// enumerations, in one table each: the flags, their defaults (read from the
// library's option structs) and the report use the same words.

#include <sml/labeling_options.h>

#include <string>
#include <utility>
#include <vector>

namespace sml::cli {

template <typename Enum>
using Option_words = std::vector<std::pair<Enum, const char*>>;

inline const Option_words<Labeling_method>& words(Labeling_method)
{
  static const Option_words<Labeling_method> w{{Labeling_method::mrf, "mrf"}, {Labeling_method::argmax, "argmax"}};
  return w;
}
inline const Option_words<Histogram_normalization>& words(Histogram_normalization)
{
  static const Option_words<Histogram_normalization> w{{Histogram_normalization::per_class, "per-class"},
                                                       {Histogram_normalization::per_cell, "per-cell"}};
  return w;
}
inline const Option_words<Histogram_source>& words(Histogram_source)
{
  static const Option_words<Histogram_source> w{{Histogram_source::coarse, "coarse"},
                                                {Histogram_source::ground_truth, "gt"}};
  return w;
}
inline const Option_words<Unseen_faces>& words(Unseen_faces)
{
  static const Option_words<Unseen_faces> w{{Unseen_faces::neighbours, "neighbours"}, {Unseen_faces::void_label, "void"}};
  return w;
}
inline const Option_words<Visibility_backend>& words(Visibility_backend)
{
  static const Option_words<Visibility_backend> w{{Visibility_backend::rasterize, "rasterize"},
                                                  {Visibility_backend::ray_cast, "ray-cast"}};
  return w;
}

/// The word of a value.
template <typename Enum>
std::string word(Enum value)
{
  for (const auto& [v, w] : words(value))
    if (v == value) return w;
  return "?";
}

/// The value of a word (one of choices(), checked by CLI11 before).
template <typename Enum>
Enum from_word(const std::string& text, Enum fallback)
{
  for (const auto& [v, w] : words(fallback))
    if (text == w) return v;
  return fallback;
}

/// Every word, for CLI::IsMember.
template <typename Enum>
std::vector<std::string> choices(Enum any)
{
  std::vector<std::string> out;
  for (const auto& [v, w] : words(any)) out.push_back(w);
  return out;
}

} // namespace sml::cli

#endif // SML_DEMO_OPTION_NAMES_H
