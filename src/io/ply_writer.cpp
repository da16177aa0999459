// SPDX-License-Identifier: GPL-3.0-or-later
// Binary little-endian PLY output: the mesh, optionally with per-face labels
// and colours (labeled.ply).
#include <sml/atomic_file.h>
#include <sml/error.h>
#include <sml/io/scene_io.h>
#include <sml/io/vertex_labels.h>

#include "io/input_mesh_order.h"

#include <cstring>
#include <sstream>

#if !defined(__BYTE_ORDER__) || __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "sml writes binary_little_endian PLY and .npy files by copying memory: a little-endian host is required"
#endif

namespace sml {

namespace {

// Buffered raw writes: one ofstream::write per 1 MB instead of one per value.
class Byte_sink
{
public:
  explicit Byte_sink(std::ofstream& out) : m_out(out) { m_buffer.reserve(s_capacity); }
  ~Byte_sink() { flush(); }
  template <typename T>
  void put(const T& value)
  {
    const char* p = reinterpret_cast<const char*>(&value);
    m_buffer.insert(m_buffer.end(), p, p + sizeof(T));
    if (m_buffer.size() >= s_capacity) flush();
  }
  void flush()
  {
    if (!m_buffer.empty()) m_out.write(m_buffer.data(), static_cast<std::streamsize>(m_buffer.size()));
    m_buffer.clear();
  }

private:
  static constexpr std::size_t s_capacity = 1 << 20;
  std::ofstream& m_out;
  std::vector<char> m_buffer;
};

void check_size(const char* what, std::size_t found, std::size_t expected)
{
  if (found != expected)
    throw std::invalid_argument(std::string("write_labeled_ply: ") + std::to_string(found) + " " + what + ", expected " +
                                std::to_string(expected));
}

void check_labels(const char* what, const std::vector<int>& labels, std::size_t num_classes)
{
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] < -1 || labels[i] >= static_cast<int>(num_classes))
      throw std::invalid_argument(std::string("write_labeled_ply: ") + what + " " + std::to_string(i) +
                                  " has label " + std::to_string(labels[i]) + ", expected -1 or 0.." +
                                  std::to_string(num_classes - 1));
}

constexpr std::uint8_t void_grey[3] = {128, 128, 128};

void write_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
               const std::vector<int>* labels, const std::vector<Class_info>* classes,
               const Labeled_ply_properties& extra = {})
{
  if (mesh.has_garbage())
    throw std::invalid_argument("write PLY: the mesh has removed elements; call collect_garbage() first");
  const std::size_t num_faces = mesh.number_of_faces();
  const std::vector<float>* probabilities = extra.label_probabilities;
  if (labels) check_size("labels for the faces", labels->size(), num_faces);
  if (probabilities) check_size("probabilities for faces x classes", probabilities->size(), num_faces * classes->size());
  if (extra.view_count) check_size("view counts for the faces", extra.view_count->size(), num_faces);
  if (extra.visible_area) check_size("visible areas for the faces", extra.visible_area->size(), num_faces);
  if (labels) check_labels("face", *labels, classes->size());

  // A repaired mesh is written as the file had it (input_mesh_order.h).
  const internal::Input_mesh_order order(mesh);
  if (extra.vertex_labels) {
    check_size("vertex labels for the vertices", extra.vertex_labels->size(), order.num_vertices());
    check_labels("vertex", *extra.vertex_labels, classes->size());
  }
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\ncomment written by sml\n";
  if (classes)
    for (const Class_info& c : *classes) header << "comment label " << c.index << ' ' << c.name << '\n';
  header << "element vertex " << order.num_vertices() << '\n'
         << "property double x\nproperty double y\nproperty double z\n";
  if (extra.vertex_labels) header << "property int label\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";
  header << "element face " << num_faces << '\n'
         << "property list uchar int vertex_indices\n";
  if (labels) header << "property int label\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (probabilities) header << "property list uchar float label_probabilities\n";
  if (extra.view_count) header << "property uint view_count\n";
  if (extra.visible_area) header << "property float visible_area\n";
  header << "end_header\n";

  Atomic_output_file file(path, true);
  const std::string h = header.str();
  file.stream().write(h.data(), static_cast<std::streamsize>(h.size()));
  {
    Byte_sink sink(file.stream());
    auto put_label = [&](int l) {
      const std::uint8_t* rgb = l >= 0 ? (*classes)[std::size_t(l)].rgb.data() : void_grey;
      sink.put(std::int32_t(l));
      sink.put(rgb[0]);
      sink.put(rgb[1]);
      sink.put(rgb[2]);
    };
    for (std::size_t i = 0; i < order.num_vertices(); ++i) {
      const Point_3 p = order.point(i, origin);
      sink.put(p.x());
      sink.put(p.y());
      sink.put(p.z());
      if (extra.vertex_labels) put_label((*extra.vertex_labels)[i]);
    }
    for (face_descriptor f : mesh.faces()) {
      const halfedge_descriptor h0 = mesh.halfedge(f);
      if (mesh.next(mesh.next(mesh.next(h0))) != h0)
        throw std::invalid_argument("write PLY: face " + std::to_string(f.idx()) + " is not a triangle");
      sink.put(std::uint8_t(3));
      for (const std::uint32_t v : order.face(f)) sink.put(std::int32_t(v));
      if (labels) put_label((*labels)[f.idx()]);
      if (probabilities) {
        const std::size_t C = classes->size();
        sink.put(std::uint8_t(C));
        const float* p = probabilities->data() + f.idx() * C;
        for (std::size_t c = 0; c < C; ++c) sink.put(p[c]);
      }
      if (extra.view_count) sink.put(std::uint32_t((*extra.view_count)[f.idx()]));
      if (extra.visible_area) sink.put(float((*extra.visible_area)[f.idx()]));
    }
  }
  file.commit();
}

} // namespace

void write_labeled_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes)
{
  write_ply(path, mesh, origin, &labels, &classes);
}

void write_labeled_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes,
                       const std::vector<float>& label_probabilities)
{
  Labeled_ply_properties properties;
  properties.label_probabilities = &label_probabilities;
  write_labeled_ply(path, mesh, origin, labels, classes, properties);
}

void write_labeled_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                       const std::vector<int>& labels, const std::vector<Class_info>& classes,
                       const Labeled_ply_properties& properties)
{
  if (properties.label_probabilities && classes.size() > 255)
    throw std::invalid_argument("write_labeled_ply: label_probabilities hold at most 255 classes");
  write_ply(path, mesh, origin, &labels, &classes, properties);
}

void write_plain_color_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin,
                           const std::vector<int>& vertex_labels, const std::vector<Class_info>& classes)
{
  if (mesh.has_garbage()) throw std::invalid_argument("write_plain_color_ply: the mesh has removed elements");
  const internal::Input_mesh_order order(mesh);
  if (vertex_labels.size() != order.num_vertices())
    throw std::invalid_argument("write_plain_color_ply: " + std::to_string(vertex_labels.size()) +
                                " vertex labels, expected " + std::to_string(order.num_vertices()));
  check_labels("vertex", vertex_labels, classes.size());
  std::ostringstream header;
  header << "ply\nformat binary_little_endian 1.0\ncomment written by sml: vertex colours are the classes\n"
         << "element vertex " << order.num_vertices() << '\n'
         << "property double x\nproperty double y\nproperty double z\n"
         << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
         << "element face " << mesh.number_of_faces() << '\n'
         << "property list uchar int vertex_indices\nend_header\n";
  Atomic_output_file file(path, true);
  const std::string h = header.str();
  file.stream().write(h.data(), static_cast<std::streamsize>(h.size()));
  {
    Byte_sink sink(file.stream());
    for (std::size_t i = 0; i < order.num_vertices(); ++i) {
      const Point_3 p = order.point(i, origin);
      sink.put(p.x());
      sink.put(p.y());
      sink.put(p.z());
      const int l = vertex_labels[i];
      const std::uint8_t* rgb = l >= 0 ? classes[std::size_t(l)].rgb.data() : void_grey;
      sink.put(rgb[0]);
      sink.put(rgb[1]);
      sink.put(rgb[2]);
    }
    for (face_descriptor f : mesh.faces()) {
      const halfedge_descriptor h0 = mesh.halfedge(f);
      if (mesh.next(mesh.next(mesh.next(h0))) != h0)
        throw std::invalid_argument("write_plain_color_ply: face " + std::to_string(f.idx()) + " is not a triangle");
      sink.put(std::uint8_t(3));
      for (const std::uint32_t v : order.face(f)) sink.put(std::int32_t(v));
    }
  }
  file.commit();
}

void write_mesh_ply(const std::filesystem::path& path, const Mesh& mesh, const Eigen::Vector3d& origin)
{
  write_ply(path, mesh, origin, nullptr, nullptr);
}

} // namespace sml
