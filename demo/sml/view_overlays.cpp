// SPDX-License-Identifier: GPL-3.0-or-later
#include "view_overlays.h"

#include "progress.h"

#include <sml/internal/label_pictures.h>
#include <sml/io/likelihood_io.h>

namespace sml::cli {

std::vector<std::filesystem::path> write_view_overlays(const Scene& scene, const std::vector<int>& labels,
                                                       const Visibility_options& visibility,
                                                       const std::filesystem::path& out_dir)
{
  Class_palette palette;
  for (const Class_info& c : scene.classes) palette.push_back(c.rgb);
  const std::vector<cv::Vec3b> colours = sml::internal::class_colours_bgr(palette);
  Visibility_options options = visibility;
  options.record_subpixel_faces = false;  // a picture shows pixels only
  const Visibility_context context(scene.mesh);
  std::vector<std::filesystem::path> written;
  Progress progress("overlays, views");
  for (std::size_t v = 0; v < scene.views.size(); ++v) {
    const View& view = scene.views[v];
    if (!view.likelihood_path.empty()) {
      const Likelihood_image image = read_likelihood_image(view.likelihood_path, scene.num_classes(), palette);
      // The data term has already checked that the image is a uniform scaling of the camera.
      const Camera camera = (image.width() == view.camera.width && image.height() == view.camera.height)
                              ? view.camera
                              : view.camera.scaled_to(image.width(), image.height());
      const Face_id_buffer faces = context.render(camera, view.pose, options);
      cv::Mat panels;
      sml::internal::draw_view_overlay(image, faces, context.triangles(), view.pose, labels, colours, panels);
      const std::filesystem::path path = out_dir / "overlays" / (view.stem + ".png");
      sml::internal::write_picture_png(path, panels);
      written.push_back(path);
    }
    progress.update(v + 1, scene.views.size());
  }
  progress.finish();
  return written;
}

} // namespace sml::cli
