// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_LIKELIHOOD_SOURCE_H
#define SML_LIKELIHOOD_SOURCE_H

/// \file likelihood_source.h
/// Where the class scores of a view come from. The data term asks its source
/// for one view at a time, from several threads at once (at most one image
/// per worker in flight), so memory stays bounded whatever the number of
/// views. Sources that ship with sml: the view's likelihood file
/// (`File_likelihood_source`, the default: .npy, label PNG, palette PNG),
/// images already in memory and a callback that makes one view's scores when
/// asked (`Memory_likelihood_source`). Any class derived from
/// `Likelihood_source` is one too (doc/architecture.md, "How to add an input
/// format").

#include <sml/io/likelihood_io.h>
#include <sml/scene.h>

#include <cstddef>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace sml {

/// A source of per-view class scores.
class Likelihood_source
{
public:
  virtual ~Likelihood_source();
  /// The scores of view `index` (`view` is `views[index]`): an image of
  /// `num_classes` classes whose size is the camera's or a uniform scaling of
  /// it, or nothing when the view has no scores (it is then not used).
  /// Called at most once per view, concurrently for different views.
  /// \throws Input_error for scores that cannot be had (naming what is wrong)
  virtual std::optional<Likelihood_image> load(std::size_t index, const View& view, int num_classes) const = 0;
  /// What errors about view `index`'s scores name (a file, or a description).
  virtual std::filesystem::path origin(std::size_t index, const View& view) const = 0;
};

/// The view's likelihood file (View::likelihood_path; no file: not used),
/// read by read_likelihood_image with the class palette.
class File_likelihood_source : public Likelihood_source
{
public:
  explicit File_likelihood_source(Class_palette palette = {}) : m_palette(std::move(palette)) {}
  std::optional<Likelihood_image> load(std::size_t index, const View& view, int num_classes) const override;
  std::filesystem::path origin(std::size_t index, const View& view) const override;

private:
  Class_palette m_palette;
};

/// Scores held by the caller: one image per view (no copy of their storage:
/// Likelihood_image shares it), or a function called once per view when the
/// data term reaches it, so that only the views in flight are in memory.
class Memory_likelihood_source : public Likelihood_source
{
public:
  /// Makes the scores of view `index`; nothing = the view has none.
  using Loader = std::function<std::optional<Likelihood_image>(std::size_t index)>;

  /// \param images one per view, in view order
  explicit Memory_likelihood_source(std::vector<Likelihood_image> images);
  /// \param loader called once per view, concurrently for different views
  /// \param name what errors name, with the view index (default "memory")
  explicit Memory_likelihood_source(Loader loader, std::string name = "memory");

  std::optional<Likelihood_image> load(std::size_t index, const View& view, int num_classes) const override;
  std::filesystem::path origin(std::size_t index, const View& view) const override;

private:
  Loader m_loader;
  std::string m_name;
};

} // namespace sml

#endif // SML_LIKELIHOOD_SOURCE_H
