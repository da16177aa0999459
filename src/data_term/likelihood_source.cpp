// SPDX-License-Identifier: GPL-3.0-or-later
// The likelihood sources that ship with sml: files and memory.
#include <sml/likelihood_source.h>

#include <sml/error.h>

namespace sml {

Likelihood_source::~Likelihood_source() = default;

std::optional<Likelihood_image> File_likelihood_source::load(std::size_t, const View& view, int num_classes) const
{
  if (view.likelihood_path.empty()) return std::nullopt;
  return read_likelihood_image(view.likelihood_path, num_classes, m_palette);
}

std::filesystem::path File_likelihood_source::origin(std::size_t, const View& view) const
{
  return view.likelihood_path;
}

Memory_likelihood_source::Memory_likelihood_source(std::vector<Likelihood_image> images) : m_name("memory")
{
  auto shared = std::make_shared<const std::vector<Likelihood_image>>(std::move(images));
  m_loader = [shared](std::size_t index) -> std::optional<Likelihood_image> {
    if (index >= shared->size()) return std::nullopt;
    return (*shared)[index];  // shares the image's storage
  };
}

Memory_likelihood_source::Memory_likelihood_source(Loader loader, std::string name)
  : m_loader(std::move(loader)), m_name(std::move(name))
{
  if (!m_loader) throw std::invalid_argument("Memory_likelihood_source: no loader");
}

std::optional<Likelihood_image> Memory_likelihood_source::load(std::size_t index, const View& view,
                                                                int num_classes) const
{
  std::optional<Likelihood_image> image = m_loader(index);
  if (image && image->num_classes() != num_classes)
    throw Input_error(origin(index, view), "scores have " + std::to_string(image->num_classes()) +
                                               " classes, expected " + std::to_string(num_classes) +
                                               " (classes.txt)");
  return image;
}

std::filesystem::path Memory_likelihood_source::origin(std::size_t index, const View& view) const
{
  return m_name + ": view " + std::to_string(index) + " ('" + view.name + "')";
}

} // namespace sml
