// SPDX-License-Identifier: GPL-3.0-or-later
// sml export (--scene DIR | --mesh FILE) --labels FILE --out DIR: labeled.glb and tileset.json of an existing labeling.
#include "command_labels_out.h"
#include "labeled_mesh_input.h"

#include <sml/atomic_file.h>
#include <sml/io/gltf_writer.h>

#include <memory>

namespace sml::cli {

Run add_export_command(CLI::App& app)
{
  struct Args
  {
    std::filesystem::path scene, mesh, labels, out, classes, crs;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
    "export", "Write labeled.glb (glTF 2.0, class feature IDs) and tileset.json (3D Tiles 1.1) of a labeling");
  auto* scene = cmd->add_option("--scene", a->scene, "Scene folder: its mesh, classes.txt and crs.txt");
  auto* mesh = cmd->add_option("--mesh", a->mesh,
                               "Mesh file instead of a scene (classes.txt and crs.txt beside it unless --classes, --crs)")
                 ->excludes(scene);
  scene->excludes(mesh);
  cmd->add_option("--labels", a->labels, "labels.txt or labeled.ply of that mesh")->required();
  cmd->add_option("--out", a->out, "Output folder (may be sml label's: its other outputs stay)")->required();
  cmd->add_option("--classes", a->classes, "Classes file instead of the scene's (or the mesh's folder's) classes.txt");
  cmd->add_option("--crs", a->crs, "CRS file (WKT or EPSG:<code>) instead of the scene's crs.txt");

  return [a]() {
    Stopwatch clock;
    if (a->scene.empty() && a->mesh.empty()) throw CLI::ValidationError("--scene", "give --scene DIR or --mesh FILE");
    const Labeled_mesh_input in = read_labeled_mesh_input(a->scene, a->mesh, a->labels, a->classes, a->crs, {});
    if (in.mesh.number_of_faces() == 0) throw Input_error(in.mesh_path, "the mesh has no face: nothing to export");
    make_output_dir(a->out);
    // The plain layout: the two files are renamed into --out, which may hold
    // `sml label`'s linked set; the linked layout would switch that set for
    // this one, and labels.txt, labeled.ply, ... would go.
    Staged_output_folder staged(a->out, Output_layout::plain);
    Gltf_write_options options;
    options.crs = in.crs;
    options.generator = std::string("sml ") + SML_VERSION;
    write_labeled_glb(staged.path("labeled.glb"), in.mesh, in.origin, in.labels, in.classes, options);
    write_labeled_tileset(staged.path("tileset.json"), "labeled.glb", in.mesh, in.origin, options);
    staged.commit();
    log("wrote " + (a->out / "labeled.glb").string() + " and " + (a->out / "tileset.json").string() + " (" +
        std::to_string(in.mesh.number_of_faces()) + " faces" + (in.crs ? ", CRS " + in.crs->source.string() : "") +
        ") in " + std::to_string(clock.seconds()) + " s");
    return int(exit_ok);
  };
}

} // namespace sml::cli
