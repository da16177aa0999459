// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_MESH_H
#define SML_MESH_H

/// \file mesh.h
/// The mesh type of the library and the flat views of it that the heavy stages use.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Core>
#include <Eigen/Geometry> // cross(), used by the inline-free helpers of mesh.cpp

#include <array>
#include <cstdint>
#include <vector>

namespace sml {

/// Kernel of the library: exact predicates, inexact constructions, doubles.
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point_3 = Kernel::Point_3;
using Vector_3 = Kernel::Vector_3;

/// The mesh: a `CGAL::Surface_mesh` of triangles. Faces are indexed 0..F-1 in
/// the order of the input file; labels and normals live in face property maps
/// named `"f:label"` and `"f:normal"`.
using Mesh = CGAL::Surface_mesh<Point_3>;
using vertex_descriptor = Mesh::Vertex_index;
using face_descriptor = Mesh::Face_index;
using halfedge_descriptor = Mesh::Halfedge_index;

/// A flat, cache-friendly copy of a triangle mesh: vertex positions and
/// triangles as vertex index triples, face `f` of the mesh being triangle `f`.
/// The rasterizer and the data term read this instead of walking halfedges.
struct Triangle_arrays
{
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  std::size_t num_faces() const { return triangles.size(); }
};

/// Copies `mesh` (which must be a triangle mesh without removed elements)
/// into flat arrays, keeping the face order.
Triangle_arrays make_triangle_arrays(const Mesh& mesh);

/// Unit face normals in face order; a degenerate face gets the zero vector.
std::vector<Eigen::Vector3d> compute_face_normals(const Triangle_arrays& tris);

/// Face centroids in face order.
std::vector<Eigen::Vector3d> compute_face_centroids(const Triangle_arrays& tris);

/// Face areas in face order.
std::vector<double> compute_face_areas(const Triangle_arrays& tris);

} // namespace sml

#endif // SML_MESH_H
