// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_IO_SCENE_IO_H
#define SML_IO_SCENE_IO_H

/// \file scene_io.h
/// Reading and writing scene folders (doc/scene_format.md).

#include <sml/scene.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace sml {

struct Scene_read_options
{
  /// Read gt_faces.txt and locate gt/ images.
  bool read_ground_truth = true;
  /// Require a likelihood file for every view (false: views without one are kept, with an empty path).
  bool require_likelihoods = true;
  /// The COLMAP model folder (text or binary); empty: `<folder>/sparse`.
  std::filesystem::path sparse_dir;
  /// The classes file; empty: `<folder>/classes.txt`.
  std::filesystem::path classes_file;
  /// Refuse to repair the mesh: when it is not a valid polygon mesh as read
  /// (see Mesh_read_report: non-manifold edges or vertices, inconsistent
  /// orientation, a face with a repeated vertex index), throw Input_error
  /// naming the file, the counts and the first offending face or edge.
  bool strict = false;
};

/// Loads a scene folder: mesh (mesh.ply | mesh.off | mesh.obj, the first that
/// exists), classes.txt, the COLMAP model of sparse/ (cameras.txt and images.txt,
/// else cameras.bin and images.bin; see colmap_binary.h), and the
/// paths of likelihoods/ and gt/ files. The mesh is recentred (Scene::origin).
/// \throws Input_error for any missing or malformed file.
Scene read_scene(const std::filesystem::path& folder, const Scene_read_options& options = Scene_read_options());

/// Reads a triangle mesh (PLY ASCII/binary, OFF, OBJ); polygons are
/// triangulated (fan), keeping the face order: face i of the output is
/// the i-th triangle of the file, polygons expanding in place.
/// \throws Input_error
Mesh read_mesh(const std::filesystem::path& path);

/// What read_mesh did to turn the polygons of a file into a `Surface_mesh`.
/// Vertex and face numbers are the file's (0-based, faces counted after the
/// fan triangulation).
///
/// The mesh read is the repaired one; the input stays the input: a repaired
/// mesh carries the property maps `v:sml_input_vertex` (std::uint32_t, the
/// file vertex each mesh vertex is or copies) and `f:sml_input_reversed`
/// (std::uint8_t, 1 where the repair reversed the face), by which
/// write_labeled_ply, write_mesh_ply and write_labeled_obj write the file's
/// vertices and faces, in the file's order, not the repaired ones.
struct Mesh_read_report
{
  static constexpr std::size_t none = std::size_t(-1);
  std::size_t num_points = 0;          ///< vertices in the file
  std::size_t num_polygons = 0;        ///< polygons in the file
  std::size_t num_triangles = 0;       ///< faces of the mesh (fan triangulation of the polygons)
  /// The soup was not a valid polygon mesh (non-manifold edges or vertices,
  /// inconsistent orientation) and was repaired by
  /// `CGAL::Polygon_mesh_processing::orient_polygon_soup`: face order is
  /// kept, but some faces may be reversed and some vertices duplicated.
  bool repaired = false;
  std::size_t non_manifold_edges = 0;    ///< edges of more than two faces, split by the repair
  std::size_t non_manifold_vertices = 0; ///< vertices whose faces form several fans, split by the repair
  std::size_t duplicated_vertices = 0; ///< vertices added by the repair
  std::size_t reversed_faces = 0;      ///< faces whose vertex order the repair reversed
  /// Triangles with a repeated vertex index, (a, a, b) or (a, a, a): kept in
  /// place as zero-area faces on copies of the repeated vertex (appended after
  /// the file's vertices), so that face i is still triangle i of the file.
  std::size_t repeated_index_faces = 0;
  std::size_t copied_vertices = 0;     ///< vertices appended for them
  /// Found, not repaired: triangles of three distinct but collinear vertices
  /// (zero area, exact predicate), and file vertices at exactly the
  /// coordinates of an earlier one (kept as separate vertices, not merged).
  std::size_t zero_area_faces = 0;
  std::size_t coincident_vertices = 0;
  /// The first of each (file numbers; `none` when there is none).
  std::size_t first_repeated_index_face = none, first_reversed_face = none, first_non_manifold_vertex = none;
  std::array<std::size_t, 2> first_non_manifold_edge{{none, none}};

  /// Something was changed to make a Surface_mesh (what `strict` refuses).
  bool needs_repair() const { return repaired || repeated_index_faces > 0; }
};

/// One line for logs and errors: "3 non-manifold edges split (first: vertices
/// 4-5), ..., 1 vertex duplicated", the repairs first, then what was found and
/// kept (zero-area faces, coincident vertices); empty when there is nothing to say.
std::string describe_mesh_repairs(const Mesh_read_report& report);

/// read_mesh, also telling what was done (triangulation, repair).
/// \param path a .ply, .off or .obj file
/// \param report filled when not null
/// \param strict refuse to repair (Scene_read_options::strict)
/// \throws Input_error
Mesh read_mesh(const std::filesystem::path& path, Mesh_read_report* report, bool strict = false);

/// read_scene, also telling what reading the mesh did (`mesh_report`, filled when not null).
Scene read_scene(const std::filesystem::path& folder, const Scene_read_options& options,
                 Mesh_read_report* mesh_report);

/// classes.txt: "<index> <name> <r> <g> <b> [orientation]", '#' comments.
std::vector<Class_info> read_classes(const std::filesystem::path& path);
void write_classes(const std::filesystem::path& path, const std::vector<Class_info>& classes);

/// COLMAP text model. `cameras` are returned by CAMERA_ID via the views.
std::vector<View> read_colmap_text(const std::filesystem::path& cameras_txt, const std::filesystem::path& images_txt);
/// Writes cameras.txt and images.txt for `views` (one camera per view, CAMERA_ID = view.camera.id).
void write_colmap_text(const std::filesystem::path& sparse_dir, const std::vector<View>& views);

/// One integer per face, mesh order (labels.txt, gt_faces.txt).
std::vector<int> read_face_labels(const std::filesystem::path& path, std::size_t expected_faces);
/// The same, also checking that every label is -1 or a class index < `num_classes`.
/// \throws Input_error naming the file and the line
std::vector<int> read_face_labels(const std::filesystem::path& path, std::size_t expected_faces, int num_classes);
void write_face_labels(const std::filesystem::path& path, const std::vector<int>& labels);

/// Reads per-face labels from labels.txt or from a labeled.ply written by sml.
std::vector<int> read_labels_file(const std::filesystem::path& path, std::size_t expected_faces);

/// Writes labeled.ply: binary little-endian PLY, vertex x y z (double, original
/// coordinates: origin added back), face vertex_indices, int label and uchar
/// red green blue from the classes; header lines "comment label <i> <name>".
/// Faces with label -1 get grey. A mesh that read_mesh or read_scene repaired
/// is written as the file had it (Mesh_read_report): the file's vertices and,
/// for each face, its vertex indices in the file's order.
void write_labeled_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes);

/// write_labeled_ply, each face also carrying `property list uchar float
/// label_probabilities` (after red green blue): its C values of
/// `label_probabilities`, row-major faces x classes (Scene_labeling::posteriors).
/// \throws std::invalid_argument if the size is not faces x classes
void write_labeled_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes,
                       const std::vector<float>& label_probabilities);

/// The optional properties of labeled.ply; a null pointer leaves its property out.
struct Labeled_ply_properties
{
  /// Face `list uchar float label_probabilities`, faces x classes (Scene_labeling::posteriors).
  const std::vector<float>* label_probabilities = nullptr;
  /// Face `uint view_count` and `float visible_area` (Scene_labeling::view_count, visible_area).
  const std::vector<std::uint32_t>* view_count = nullptr;
  const std::vector<float>* visible_area = nullptr;
  /// Vertex `int label` and `uchar red green blue` (its class colour, grey for -1), one per
  /// written vertex: input_vertex_labels() (io/vertex_labels.h).
  const std::vector<int>* vertex_labels = nullptr;
};

/// write_labeled_ply with the properties of `properties` that are given: the
/// vertex element `double x y z [int label uchar red green blue]`, the face
/// element `list uchar int vertex_indices, int label, uchar red green blue
/// [list uchar float label_probabilities] [uint view_count] [float
/// visible_area]`, in that order. With none given, the file is byte for byte
/// the one of the overloads above.
/// 	hrows std::invalid_argument for a property of the wrong size
void write_labeled_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes,
                       const Labeled_ply_properties& properties);

/// Writes `mesh` (with origin added back) as binary PLY (a repaired mesh as the file had it, as write_labeled_ply).
void write_mesh_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin);

/// Reads an 8-bit single-channel PNG (gt/ images, hard label images).
/// \throws Input_error if missing, not 8-bit single channel, or of the wrong size (when width, height > 0).
std::vector<std::uint8_t> read_label_png(const std::filesystem::path& path, int expected_width, int expected_height,
                                         int* width = nullptr, int* height = nullptr);
void write_label_png(const std::filesystem::path& path, int width, int height, const std::vector<std::uint8_t>& labels);

} // namespace sml

#endif // SML_IO_SCENE_IO_H
