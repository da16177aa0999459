// SPDX-License-Identifier: GPL-3.0-or-later
#include "synth/patch_mesh.h"
#include "synth/procedural_noise.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sml {
namespace synth {
namespace internal {

namespace {


// Where the vertices and faces of one patch go in the flat arrays.
struct Patch_layout
{
  Grid_size grid;
  std::size_t first_vertex = 0;
  std::size_t first_face = 0;

  std::size_t row_start(const Patch& p, int j) const
  {
    if (j == 0) return first_vertex;
    return first_vertex + (p.pole_v0 ? 1 : std::size_t(grid.nu) + 1) + std::size_t(j - 1) * (grid.nu + 1);
  }
  std::size_t vertex(const Patch& p, int i, int j) const
  {
    const bool pole = (j == 0 && p.pole_v0) || (j == grid.nv && p.pole_v1);
    return row_start(p, j) + (pole ? 0 : std::size_t(i));
  }
  std::size_t num_vertices(const Patch& p) const
  {
    return std::size_t(grid.nv + 1 - int(p.pole_v0) - int(p.pole_v1)) * (grid.nu + 1) + int(p.pole_v0) +
           int(p.pole_v1);
  }
  std::size_t row_faces(const Patch& p, int j) const
  {
    const bool fan = (j == 0 && p.pole_v0) || (j == grid.nv - 1 && p.pole_v1);
    return fan ? std::size_t(grid.nu) : 2 * std::size_t(grid.nu);
  }
  std::size_t face_row_start(const Patch& p, int j) const
  {
    if (j == 0) return first_face;
    return first_face + row_faces(p, 0) + std::size_t(j - 1) * 2 * grid.nu;
  }
};

std::size_t count_faces(const std::vector<Patch>& patches, double edge)
{
  std::size_t n = 0;
  for (const Patch& p : patches) n += grid_faces(p, grid_size(p, edge));
  return n;
}

double taper(double t, double width)
{
  return smoothstep(0.0, width, t) * smoothstep(0.0, width, 1.0 - t);
}

} // namespace

Grid_size grid_size(const Patch& patch, double edge)
{
  // Cap so that a degenerate request cannot overflow the index type.
  constexpr double max_cells = 1 << 20;
  Grid_size g;
  const int min_u = patch.periodic_u ? 3 : 1;
  const int min_v = (patch.pole_v0 && patch.pole_v1) ? 2 : 1;
  g.nu = std::max(min_u, int(std::min(max_cells, std::round(patch.length_u / edge))));
  g.nv = std::max(min_v, int(std::min(max_cells, std::round(patch.length_v / edge))));
  return g;
}

std::size_t grid_faces(const Patch& patch, const Grid_size& g)
{
  return 2 * std::size_t(g.nu) * g.nv - std::size_t(g.nu) * (int(patch.pole_v0) + int(patch.pole_v1));
}

Mesh tessellate_patches(const std::vector<Patch>& patches, const Tessellation_options& options,
                        std::vector<int>& labels)
{
  if (patches.empty()) throw std::invalid_argument("tessellate_patches: no patches");
  const std::size_t target = std::max<std::size_t>(options.target_faces, 2 * patches.size());

  // One edge length for the whole scene: uniform density. The count is a
  // step function of the edge length (rounding per patch), nearly monotone,
  // so bisect in log space and keep the closest count seen.
  double area = 0.0;
  for (const Patch& p : patches) area += p.length_u * p.length_v;
  double lo = std::sqrt(2.0 * area / double(target)) / 8.0, hi = lo * 64.0;
  double best_edge = lo * 8.0;
  std::size_t best_diff = std::numeric_limits<std::size_t>::max();
  for (int it = 0; it < 60; ++it) {
    const double mid = std::sqrt(lo * hi);
    const std::size_t n = count_faces(patches, mid);
    const std::size_t diff = n > target ? n - target : target - n;
    if (diff < best_diff) {
      best_diff = diff;
      best_edge = mid;
    }
    if (n == target) break;
    if (n > target)
      lo = mid;
    else
      hi = mid;
  }

  std::vector<Patch_layout> layout(patches.size());
  std::size_t nv = 0, nf = 0;
  for (std::size_t k = 0; k < patches.size(); ++k) {
    layout[k].grid = grid_size(patches[k], best_edge);
    layout[k].first_vertex = nv;
    layout[k].first_face = nf;
    nv += layout[k].num_vertices(patches[k]);
    nf += grid_faces(patches[k], layout[k].grid);
  }
  if (nv >= std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("tessellate_patches: too many vertices");

  std::vector<Eigen::Vector3d> points(nv);
  std::vector<std::array<std::uint32_t, 3>> triangles(nf);
  labels.assign(nf, 0);

  const double amplitude = options.detail_amplitude;
  const double frequency = 1.0 / options.detail_wavelength;
  tbb::parallel_for(std::size_t(0), patches.size(), [&](std::size_t k) {
    const Patch& p = patches[k];
    const Patch_layout& L = layout[k];
    const int nu = L.grid.nu, nvv = L.grid.nv;
    const double wu = std::min(0.5, options.detail_wavelength / std::max(p.length_u, 1e-9));
    const double wv = std::min(0.5, options.detail_wavelength / std::max(p.length_v, 1e-9));
    tbb::parallel_for(tbb::blocked_range<int>(0, nvv + 1), [&](const tbb::blocked_range<int>& rows) {
      for (int j = rows.begin(); j != rows.end(); ++j) {
        const double v = double(j) / nvv;
        const bool pole = (j == 0 && p.pole_v0) || (j == nvv && p.pole_v1);
        const int ni = pole ? 1 : nu + 1;
        for (int i = 0; i < ni; ++i) {
          const double u = pole ? 0.0 : double(i) / nu;
          Eigen::Vector3d x = p.at(u, v);
          const double t = (p.periodic_u ? 1.0 : taper(u, wu)) * taper(v, wv) * p.detail * amplitude;
          if (!pole && t > 0.0) {
            // The surface normal by central differences: the patch functions
            // are smooth and defined slightly outside [0, 1].
            constexpr double h = 1e-5;
            const Eigen::Vector3d du = p.at(u + h, v) - p.at(u - h, v);
            const Eigen::Vector3d dv = p.at(u, v + h) - p.at(u, v - h);
            const Eigen::Vector3d n = du.cross(dv);
            const double len = n.norm();
            if (len > 0.0) x += (t * smooth_field_3d(options.detail_key, x, frequency) / len) * n;
          }
          points[L.vertex(p, i, j)] = x;
        }
      }
    });
    tbb::parallel_for(tbb::blocked_range<int>(0, nvv), [&](const tbb::blocked_range<int>& rows) {
      for (int j = rows.begin(); j != rows.end(); ++j) {
        std::size_t f = L.face_row_start(p, j);
        const bool fan0 = j == 0 && p.pole_v0, fan1 = j == nvv - 1 && p.pole_v1;
        for (int i = 0; i < nu; ++i) {
          const auto a = std::uint32_t(L.vertex(p, i, j)), b = std::uint32_t(L.vertex(p, i + 1, j));
          const auto c = std::uint32_t(L.vertex(p, i + 1, j + 1)), d = std::uint32_t(L.vertex(p, i, j + 1));
          if (fan0) {
            triangles[f++] = {a, c, d};
          } else if (fan1) {
            triangles[f++] = {a, b, c};
          } else {
            triangles[f++] = {a, b, c};
            triangles[f++] = {a, c, d};
          }
        }
      }
    });
    std::fill(labels.begin() + std::ptrdiff_t(L.first_face),
              labels.begin() + std::ptrdiff_t(L.first_face + grid_faces(p, L.grid)), p.label);
  });

  Mesh mesh;
  mesh.reserve(Mesh::size_type(nv), Mesh::size_type(3 * nf / 2 + patches.size() * 64), Mesh::size_type(nf));
  for (const Eigen::Vector3d& x : points) mesh.add_vertex(Point_3(x.x(), x.y(), x.z()));
  std::vector<Eigen::Vector3d>().swap(points);
  for (const auto& t : triangles) {
    const face_descriptor f = mesh.add_face(vertex_descriptor(t[0]), vertex_descriptor(t[1]), vertex_descriptor(t[2]));
    if (f == Mesh::null_face()) throw std::logic_error("tessellate_patches: a grid triangle is not manifold");
  }
  return mesh;
}

Patch make_quad(const Eigen::Vector3d& o, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int label)
{
  Patch p;
  p.at = [o, a, b](double u, double v) { return Eigen::Vector3d(o + u * a + v * b); };
  p.length_u = a.norm();
  p.length_v = b.norm();
  p.label = label;
  return p;
}

void add_box(std::vector<Patch>& patches, const Eigen::Vector2d& center, double yaw, double half_x,
             double half_y, double z0, double z1, int label, int top_label)
{
  const Eigen::Vector3d ex(std::cos(yaw), std::sin(yaw), 0.0), ey(-std::sin(yaw), std::cos(yaw), 0.0);
  const Eigen::Vector3d c(center.x(), center.y(), z0), up(0.0, 0.0, z1 - z0);
  auto corner = [&](double sx, double sy) { return Eigen::Vector3d(c + sx * half_x * ex + sy * half_y * ey); };
  // Each side runs counter-clockwise seen from above, so (side x up) points out.
  patches.push_back(make_quad(corner(-1, -1), 2 * half_x * ex, up, label));
  patches.push_back(make_quad(corner(1, -1), 2 * half_y * ey, up, label));
  patches.push_back(make_quad(corner(1, 1), -2 * half_x * ex, up, label));
  patches.push_back(make_quad(corner(-1, 1), -2 * half_y * ey, up, label));
  patches.push_back(make_quad(corner(-1, -1) + up, 2 * half_x * ex, 2 * half_y * ey, top_label));
}

Patch make_cylinder(const Eigen::Vector2d& center, double radius, double z0, double z1, int label, bool inward,
                    int flutes, double flute_depth)
{
  Patch p;
  const double sign = inward ? -1.0 : 1.0;
  p.at = [=](double u, double v) {
    const double theta = sign * 2.0 * pi * u;
    const double r = radius * (1.0 + flute_depth * std::cos(flutes * theta));
    return Eigen::Vector3d(center.x() + r * std::cos(theta), center.y() + r * std::sin(theta), z0 + v * (z1 - z0));
  };
  p.length_u = 2.0 * pi * radius * (1.0 + 2.0 * flute_depth * flutes / pi);
  p.length_v = z1 - z0;
  p.periodic_u = true;
  p.label = label;
  return p;
}

Patch make_disc(const Eigen::Vector2d& center, double radius, double inner_radius, double z, bool up, int label)
{
  Patch p;
  const double sign = up ? 1.0 : -1.0;
  p.at = [=](double u, double v) {
    const double theta = sign * 2.0 * pi * u;
    const double r = radius + v * (inner_radius - radius);
    return Eigen::Vector3d(center.x() + r * std::cos(theta), center.y() + r * std::sin(theta), z);
  };
  p.length_u = pi * (radius + inner_radius);
  p.length_v = radius - inner_radius;
  p.periodic_u = true;
  p.pole_v1 = inner_radius <= 0.0;
  p.label = label;
  return p;
}

Patch make_blob(const Eigen::Vector3d& center, const Eigen::Vector3d& radii, double bumpiness, std::uint64_t key,
                int label)
{
  Patch p;
  p.at = [=](double u, double v) {
    // v = 0 is the bottom pole, v = 1 the top: dp/du x dp/dv points outward.
    const double theta = 2.0 * pi * u, phi = pi * (1.0 - v);
    const Eigen::Vector3d dir(std::sin(phi) * std::cos(theta), std::sin(phi) * std::sin(theta), std::cos(phi));
    const double s = 1.0 + bumpiness * smooth_field_3d(key, dir, 1.3);
    return Eigen::Vector3d(center + s * radii.cwiseProduct(dir));
  };
  const double r = (radii.x() + radii.y() + radii.z()) / 3.0;
  p.length_u = pi * (radii.x() + radii.y());
  p.length_v = pi * r * 0.75; // the rows near the poles are short: fewer rows keep the density even
  p.periodic_u = true;
  p.pole_v0 = p.pole_v1 = true;
  p.label = label;
  return p;
}

} // namespace internal
} // namespace synth
} // namespace sml
