// SPDX-License-Identifier: GPL-3.0-or-later
// labeled.glb (glTF 2.0 with EXT_mesh_features and EXT_structural_metadata,
// through tinygltf) and tileset.json (3D Tiles 1.1).
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/gltf_writer.h>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>

namespace sml {

namespace {

using tinygltf::Value;

double srgb_to_linear(std::uint8_t c)
{
  const double s = c / 255.0;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

constexpr std::array<std::uint8_t, 3> unlabeled_rgb{{128, 128, 128}};

/// Appends `bytes` to the buffer at an offset aligned to 8 (EXT_structural_metadata
/// asks 8 for property table views; 4 would do for the vertex attributes).
int add_buffer_view(tinygltf::Model& model, const void* bytes, std::size_t size, int target)
{
  std::vector<unsigned char>& data = model.buffers[0].data;
  while (data.size() % 8 != 0) data.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  const auto* b = static_cast<const unsigned char*>(bytes);
  data.insert(data.end(), b, b + size);
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, std::size_t count, bool normalized,
                 std::vector<double> min = {}, std::vector<double> max = {})
{
  tinygltf::Accessor a;
  a.bufferView = view;
  a.byteOffset = 0;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.normalized = normalized;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  model.accessors.push_back(a);
  return int(model.accessors.size()) - 1;
}

Value object(std::initializer_list<std::pair<const std::string, Value>> members) { return Value(Value::Object(members)); }

void mesh_bounds(const Mesh& mesh, Eigen::Vector3d& lo, Eigen::Vector3d& hi)
{
  lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const face_descriptor f : mesh.faces())
    for (const vertex_descriptor v : vertices_around_face(mesh.halfedge(f), mesh)) {
      const Point_3& p = mesh.point(v);
      const Eigen::Vector3d e(p.x(), p.y(), p.z());
      lo = lo.cwiseMin(e);
      hi = hi.cwiseMax(e);
    }
}

Value sml_extras(const Eigen::Vector3d& origin, const Gltf_write_options& options)
{
  Value::Object sml;
  sml["origin"] = Value(Value::Array{Value(origin.x()), Value(origin.y()), Value(origin.z())});
  sml["origin_meaning"] = Value(std::string("scene coordinates = origin + (x, -z, y) of POSITION (glTF y-up)"));
  if (options.crs) sml["crs"] = Value(options.crs->definition);
  return object({{"sml", Value(sml)}});
}

} // namespace

void write_labeled_glb(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes,
                       const Gltf_write_options& options)
{
  const std::size_t F = mesh.number_of_faces();
  if (F == 0) throw std::invalid_argument("write_labeled_glb: the mesh has no face");
  if (labels.size() != F) throw std::invalid_argument("write_labeled_glb: one label per face expected");
  const int C = int(classes.size());
  if (C == 0 || C >= (1 << 24)) throw std::invalid_argument("write_labeled_glb: 1 .. 2^24-1 classes expected");

  // Per-vertex arrays, three vertices per face.
  std::vector<float> positions;
  positions.reserve(9 * F);
  std::vector<std::uint8_t> colours;
  colours.reserve(12 * F);
  std::vector<float> feature_ids;
  feature_ids.reserve(3 * F);
  std::vector<std::array<std::uint8_t, 4>> linear_rgba(std::size_t(C) + 1);
  for (int c = 0; c <= C; ++c) {
    const std::array<std::uint8_t, 3>& rgb = c < C ? classes[std::size_t(c)].rgb : unlabeled_rgb;
    for (int k = 0; k < 3; ++k) linear_rgba[std::size_t(c)][std::size_t(k)] = std::uint8_t(std::lround(255.0 * srgb_to_linear(rgb[std::size_t(k)])));
    linear_rgba[std::size_t(c)][3] = 255;
  }
  std::vector<double> pmin(3, std::numeric_limits<double>::infinity()), pmax(3, -std::numeric_limits<double>::infinity());
  std::set<int> present;
  bool any_unlabeled = false;
  std::size_t f_index = 0;
  for (const face_descriptor f : mesh.faces()) {
    const int label = labels[f_index++];
    if (label < -1 || label >= C)
      throw std::invalid_argument("write_labeled_glb: label " + std::to_string(label) + " is not -1 or a class index");
    const int id = label < 0 ? C : label;
    if (label < 0) any_unlabeled = true;
    else present.insert(label);
    for (const vertex_descriptor v : vertices_around_face(mesh.halfedge(f), mesh)) {
      const Point_3& p = mesh.point(v);
      const float g[3] = {float(p.x()), float(p.z()), float(-p.y())};  // z-up -> glTF y-up
      for (int k = 0; k < 3; ++k) {
        positions.push_back(g[k]);
        pmin[std::size_t(k)] = std::min(pmin[std::size_t(k)], double(g[k]));
        pmax[std::size_t(k)] = std::max(pmax[std::size_t(k)], double(g[k]));
      }
      colours.insert(colours.end(), linear_rgba[std::size_t(id)].begin(), linear_rgba[std::size_t(id)].end());
      feature_ids.push_back(float(id));
    }
  }
  const std::size_t V = 3 * F;
  if (positions.size() != 3 * V) throw std::invalid_argument("write_labeled_glb: the mesh is not a triangle mesh");

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = options.generator;
  model.asset.extras = sml_extras(origin, options);
  model.buffers.resize(1);
  model.buffers[0].data.reserve(V * 20 + std::size_t(C) * 64 + 64);

  const int pos_view = add_buffer_view(model, positions.data(), positions.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int col_view = add_buffer_view(model, colours.data(), colours.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
  const int fid_view = add_buffer_view(model, feature_ids.data(), feature_ids.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER);
  const int pos = add_accessor(model, pos_view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V, false, pmin, pmax);
  const int col = add_accessor(model, col_view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4, V, true);
  const int fid = add_accessor(model, fid_view, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, V, false);

  // The property table: names (UTF-8 strings and their UINT32 offsets) and sRGB colours, one row per class.
  std::string names;
  std::vector<std::uint32_t> offsets{0};
  std::vector<std::uint8_t> rgb;
  for (const Class_info& c : classes) {
    names += c.name;
    offsets.push_back(std::uint32_t(names.size()));
    rgb.insert(rgb.end(), c.rgb.begin(), c.rgb.end());
  }
  const int names_view = add_buffer_view(model, names.data(), std::max<std::size_t>(names.size(), 0), 0);
  const int offsets_view = add_buffer_view(model, offsets.data(), offsets.size() * 4, 0);
  const int rgb_view = add_buffer_view(model, rgb.data(), rgb.size(), 0);
  while (model.buffers[0].data.size() % 8 != 0) model.buffers[0].data.push_back(0);

  tinygltf::Material material;
  material.name = "sml class colours";
  material.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 1.0;
  material.doubleSided = true;
  material.extensions["KHR_materials_unlit"] = Value(Value::Object());
  model.materials.push_back(material);

  tinygltf::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.indices = -1;
  primitive.material = 0;
  primitive.attributes["POSITION"] = pos;
  primitive.attributes["COLOR_0"] = col;
  primitive.attributes["_FEATURE_ID_0"] = fid;
  Value::Object feature_id_set{{"featureCount", Value(int(present.size()))},
                               {"attribute", Value(0)},
                               {"propertyTable", Value(0)},
                               {"label", Value(std::string("semantic_class"))}};
  if (any_unlabeled) feature_id_set["nullFeatureId"] = Value(C);
  primitive.extensions["EXT_mesh_features"] = object({{"featureIds", Value(Value::Array{Value(feature_id_set)})}});

  tinygltf::Mesh gltf_mesh;
  gltf_mesh.name = "labeled mesh";
  gltf_mesh.primitives.push_back(primitive);
  model.meshes.push_back(gltf_mesh);
  tinygltf::Node node;
  node.name = "labeled mesh";
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  Value::Object properties{
    {"name", object({{"name", Value(std::string("class name"))}, {"type", Value(std::string("STRING"))}})},
    {"color", object({{"name", Value(std::string("class colour (sRGB, classes.txt)"))},
                      {"type", Value(std::string("VEC3"))},
                      {"componentType", Value(std::string("UINT8"))}})}};
  Value::Object schema{
    {"id", Value(std::string("sml_labels"))},
    {"classes", object({{"semantic_class", object({{"name", Value(std::string("semantic class"))},
                                                    {"properties", Value(properties)}})}})}};
  Value::Object table{
    {"name", Value(std::string("classes"))},
    {"class", Value(std::string("semantic_class"))},
    {"count", Value(C)},
    {"properties",
     object({{"name", object({{"values", Value(names_view)},
                              {"stringOffsets", Value(offsets_view)},
                              {"stringOffsetType", Value(std::string("UINT32"))}})},
             {"color", object({{"values", Value(rgb_view)}})}})}};
  model.extensions["EXT_structural_metadata"] =
    object({{"schema", Value(schema)}, {"propertyTables", Value(Value::Array{Value(table)})}});
  model.extensionsUsed = {"EXT_mesh_features", "EXT_structural_metadata", "KHR_materials_unlit"};

  Atomic_output_file out(path, true);
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, out.stream(), false, true))
    throw Output_error(path.string() + ": the glTF writer failed");
  out.commit();
}

void write_labeled_tileset(const std::filesystem::path& path, const std::string& content_uri, const Mesh& mesh,
                           const Eigen::Vector3d& origin, const Gltf_write_options& options)
{
  if (mesh.number_of_faces() == 0) throw std::invalid_argument("write_labeled_tileset: the mesh has no face");
  Eigen::Vector3d lo, hi;
  mesh_bounds(mesh, lo, hi);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  // A flat axis (a planar mesh) still gets a box of some thickness.
  const double diagonal = (hi - lo).norm();
  Eigen::Vector3d half = 0.5 * (hi - lo);
  for (int a = 0; a < 3; ++a) half[a] = std::max(half[a], 1e-6 * std::max(1.0, diagonal));
  nlohmann::json sml = {{"origin", {origin.x(), origin.y(), origin.z()}},
                        {"generator", options.generator},
                        {"transform_meaning",
                         "translation by the scene origin in the scene's own frame (not ECEF): tile frame + origin "
                         "= the scene's coordinates"}};
  if (options.crs) sml["crs"] = options.crs->definition;
  nlohmann::json tileset = {
    {"asset", {{"version", "1.1"}, {"generator", options.generator}, {"extras", {{"sml", sml}}}}},
    {"geometricError", diagonal},
    {"root",
     {{"boundingVolume",
       {{"box", {centre.x(), centre.y(), centre.z(), half.x(), 0.0, 0.0, 0.0, half.y(), 0.0, 0.0, 0.0, half.z()}}}},
      {"geometricError", 0.0},
      {"refine", "REPLACE"},
      // Column-major 4x4: the translation is the last column.
      {"transform", {1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, origin.x(), origin.y(), origin.z(), 1.0}},
      {"content", {{"uri", content_uri}}}}}};
  write_file_atomically(path, tileset.dump(2) + "\n");
}

} // namespace sml
