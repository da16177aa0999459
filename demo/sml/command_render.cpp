// SPDX-License-Identifier: GPL-3.0-or-later
// sml render --scene DIR --labels FILE --view NAME|INDEX --out PNG [--width W --height H]
#include "command.h"

#include <sml/internal/label_pictures.h>
#include <sml/io/scene_io.h>
#include <sml/visibility.h>

#include <cmath>

namespace sml::cli {

namespace {

/// The view by its NAME (images.txt) or stem, else by its 0-based position in the scene's views.
const View& find_view(const Scene& scene, const std::string& key)
{
  for (const View& v : scene.views)
    if (v.name == key || v.stem == key) return v;
  if (!key.empty() && key.find_first_not_of("0123456789") == std::string::npos) {
    const unsigned long long index = std::stoull(key);
    if (index < scene.views.size()) return scene.views[std::size_t(index)];
  }
  throw CLI::ValidationError("--view", "no view named '" + key + "' and no view index " + key + " (the scene has " +
                                         std::to_string(scene.views.size()) + " views, 0.." +
                                         std::to_string(scene.views.size()) + "-1, or their NAMEs from images.txt)");
}

} // namespace

Run add_render_command(CLI::App& app)
{
  struct Args
  {
    std::filesystem::path scene, labels, out, cameras;
    std::string view;
    int width = 0, height = 0;
    std::string backend = "rasterize";
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("render", "Draw the labeled mesh from a view of the scene (PNG)");
  cmd->add_option("--scene", a->scene, "Scene folder")->required();
  cmd->add_option("--labels", a->labels, "labels.txt or labeled.ply")->required();
  cmd->add_option("--view", a->view, "The view: its NAME in images.txt (or NAME without extension), or its 0-based index")
    ->required();
  cmd->add_option("--out", a->out, "The PNG to write")->required();
  cmd->add_option("--width", a->width, "Picture width (default: the camera's; alone, keeps the aspect ratio)")
    ->check(CLI::Range(1, 65536));
  cmd->add_option("--height", a->height, "Picture height (default: the camera's; alone, keeps the aspect ratio)")
    ->check(CLI::Range(1, 65536));
  cmd->add_option("--cameras", a->cameras, "COLMAP model folder (text or binary) instead of SCENE/sparse");
  cmd->add_option("--visibility", a->backend, "Visibility backend")->check(CLI::IsMember({"rasterize", "ray-cast"}));

  return [a]() {
    Stopwatch clock;
    Scene_read_options read;
    read.require_likelihoods = false;
    read.read_ground_truth = false;
    read.sparse_dir = a->cameras;
    const Scene scene = read_scene(a->scene, read);
    const std::vector<int> labels = read_labels_file(a->labels, scene.mesh.number_of_faces());
    for (std::size_t f = 0; f < labels.size(); ++f)
      if (labels[f] >= scene.num_classes())
        throw Input_error(a->labels, "face " + std::to_string(f) + " has label " + std::to_string(labels[f]) +
                                       "; classes.txt has " + std::to_string(scene.num_classes()) + " classes");
    const View& view = find_view(scene, a->view);

    int w = a->width, h = a->height;
    const double aspect = double(view.camera.height) / double(view.camera.width);
    if (w == 0 && h == 0) w = view.camera.width, h = view.camera.height;
    else if (h == 0) h = std::max(1, int(std::lround(w * aspect)));
    else if (w == 0) w = std::max(1, int(std::lround(h / aspect)));
    const Camera camera = (w == view.camera.width && h == view.camera.height) ? view.camera : view.camera.scaled_to(w, h);

    const Visibility_context visibility(scene.mesh);
    Visibility_options options;
    options.backend = a->backend == "ray-cast" ? Visibility_backend::ray_cast : Visibility_backend::rasterize;
    options.record_subpixel_faces = false;  // a picture shows pixels only
    const Face_id_buffer faces = visibility.render(camera, view.pose, options);

    std::vector<std::array<std::uint8_t, 3>> rgb;
    for (const Class_info& c : scene.classes) rgb.push_back(c.rgb);
    cv::Mat picture(h, w, CV_8UC3);
    sml::internal::draw_labeled_view(faces, visibility.triangles(), view.pose, labels, sml::internal::class_colours_bgr(rgb),
                                picture);
    sml::internal::write_picture_png(a->out, picture);
    log("rendered view '" + view.name + "' at " + std::to_string(w) + "x" + std::to_string(h) + " to " +
        a->out.string() + " in " + std::to_string(clock.seconds()) + " s");
    return int(exit_ok);
  };
}

} // namespace sml::cli
