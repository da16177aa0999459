// SPDX-License-Identifier: GPL-3.0-or-later
// The default visibility backend: a face-ID z-buffer rasterizer.
//
// Vertices are projected through Camera::project, lens distortion included,
// and each triangle is rasterized between its projected vertices with straight
// edges. Under distortion that is an approximation (a straight 3D edge images
// to a curve); the ray-casting backend is exact. Projected positions are
// snapped to 1/256 pixel and edge functions are evaluated in 64-bit integers,
// as GPUs do: it makes the top-left fill rule exact, so a pixel centre on an
// edge shared by two faces belongs to exactly one of them.
#include "visibility/backends.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <limits>

namespace sml {
namespace internal {

namespace {

constexpr int subpixel_bits = 8;
constexpr std::int64_t fixed_one = std::int64_t(1) << subpixel_bits;
constexpr std::int64_t fixed_half = fixed_one / 2;
// Bounds |coordinate| to 2^28 in fixed point, so that edge functions (products
// of two differences) stay below 2^60. Only a distortion model that runs wild
// inside the frustum can reach it.
constexpr double max_abs_pixel = double(1 << 20);

std::int64_t to_fixed(double pixel)
{
  // Rounds half away from zero, as std::llround, without its libm call.
  const double v = std::clamp(pixel, -max_abs_pixel, max_abs_pixel) * double(fixed_one);
  return std::int64_t(v >= 0.0 ? v + 0.5 : v - 0.5);
}

std::int64_t floor_div(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// First index whose pixel centre (i + 0.5) is at or after the fixed-point `lo`,
// last one at or before `hi`.
std::int64_t first_centre_from(std::int64_t lo) { return -floor_div(-(lo - fixed_half), fixed_one); }
std::int64_t last_centre_to(std::int64_t hi) { return floor_div(hi - fixed_half, fixed_one); }

/// A vertex in screen space: fixed-point pixel position and 1/z (which is
/// affine in the image plane of a pinhole camera, hence interpolated).
struct Screen_point
{
  std::int64_t x = 0, y = 0;
  double inv_z = 0.0;
};

/// Edge rule: the edge from a to b (triangles ordered so that the interior has
/// positive edge functions; with y down, that is clockwise on screen) is a top
/// edge if horizontal going right, a left edge if going up. The rule is
/// antisymmetric in the direction, which is what makes ownership unique.
bool is_top_left(std::int64_t dx, std::int64_t dy) { return dy < 0 || (dy == 0 && dx > 0); }

constexpr int max_polygon = 3 + 5; // a triangle clipped by five planes

class Rasterizer
{
public:
  Rasterizer(const Triangle_arrays& tris, const Camera& camera, const Pose& pose, const View_frustum& frustum,
             Face_id_buffer& buffer, Raster_scratch& scratch)
    : m_tris(tris), m_camera(camera), m_pose(pose), m_frustum(frustum), m_buffer(buffer),
      m_vertices(scratch.vertices), m_live(scratch.live), m_row_begin(scratch.row_begin), m_row_last(scratch.row_last),
      m_pinhole(!camera.has_distortion()), m_fx(camera.fx()), m_fy(camera.fy()), m_cx(camera.cx()), m_cy(camera.cy())
  {}

  /// Chooses the faces to look at: with `blocks`, those of blocks not wholly
  /// outside the frustum (each face of the others would fail the culling test
  /// of find_row_ranges: its three vertices are outside one plane), else
  /// every face; `culled` flags the faces skipped. Then projects the vertices
  /// those faces use (with blocks, only the vertices of live faces).
  void choose_faces_and_project(const Face_blocks* blocks, Raster_scratch& scratch)
  {
    const std::size_t num_faces = m_tris.num_faces(), num_vertices = m_tris.points.size();
    // Every projected entry gets its code, and its position wherever the code
    // is 0 (the only entries read), so the array is not cleared between views:
    // entries of vertices not projected this view are never read.
    m_vertices.resize(num_vertices);
    if (blocks == nullptr) {
      if (!scratch.live_is_every_face || m_live.size() != num_faces) {  // else still the list of every face
        m_live.resize(num_faces);
        for (std::size_t f = 0; f < num_faces; ++f) m_live[f] = std::uint32_t(f);
        scratch.live_is_every_face = true;
      }
      scratch.culled.assign(num_faces, 0);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, num_vertices, 4096),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t v = r.begin(); v != r.end(); ++v) project(v);
                        });
      return;
    }
    scratch.live_is_every_face = false;
    faces_of_live_blocks(*blocks, num_faces, m_pose, m_frustum, m_live, scratch.culled);
    // A vertex shared by live faces is projected once: by the task that
    // stamps it first with this view's number.
    if (scratch.stamps_size != num_vertices) {
      scratch.stamps.reset(new std::atomic<std::uint32_t>[num_vertices]);
      for (std::size_t v = 0; v < num_vertices; ++v) scratch.stamps[v].store(0, std::memory_order_relaxed);
      scratch.stamps_size = num_vertices;
      scratch.stamp = 0;
    }
    if (++scratch.stamp == 0) {  // the counter wrapped: start again
      for (std::size_t v = 0; v < num_vertices; ++v) scratch.stamps[v].store(0, std::memory_order_relaxed);
      scratch.stamp = 1;
    }
    const std::uint32_t stamp = scratch.stamp;
    std::atomic<std::uint32_t>* const stamps = scratch.stamps.get();
    // The live faces' vertices: each is checked by a plain load first, so
    // the exchange (a locked instruction) runs about once per vertex.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m_live.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i != r.end(); ++i)
                          for (const std::uint32_t v : m_tris.triangles[m_live[i]])
                            if (stamps[v].load(std::memory_order_relaxed) != stamp &&
                                stamps[v].exchange(stamp, std::memory_order_relaxed) != stamp)
                              project(v);
                      });
  }

  /// Culls faces and finds the rows each one may cover (empty when it covers
  /// no pixel centre); `culled` flags faces that cannot be visible at all.
  /// Looks at the faces choose_faces_and_project chose.
  void find_row_ranges(bool cull_back_faces, std::vector<std::uint8_t>& culled)
  {
    const std::size_t num_live = m_live.size();
    m_row_begin.assign(num_live, INT32_MAX);
    m_row_last.assign(num_live, INT32_MIN);
    const Eigen::Vector3d eye = m_pose.center();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, num_live, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      Screen_point poly[max_polygon];
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const std::size_t f = m_live[i];
        const auto& t = m_tris.triangles[f];
        const std::uint8_t c0 = m_vertices[t[0]].code, c1 = m_vertices[t[1]].code, c2 = m_vertices[t[2]].code;
        if ((c0 & c1 & c2) != 0 || (cull_back_faces && is_back_face(m_tris, f, eye))) {
          culled[f] = 1;
          continue;
        }
        const int n = screen_polygon(f, c0 | c1 | c2, poly);
        if (n < 3) continue;
        std::int64_t xmin = poly[0].x, xmax = xmin, ymin = poly[0].y, ymax = ymin;
        for (int k = 1; k < n; ++k) {
          xmin = std::min(xmin, poly[k].x);
          xmax = std::max(xmax, poly[k].x);
          ymin = std::min(ymin, poly[k].y);
          ymax = std::max(ymax, poly[k].y);
        }
        const std::int64_t col0 = std::max<std::int64_t>(0, first_centre_from(xmin));
        const std::int64_t col1 = std::min<std::int64_t>(m_buffer.width - 1, last_centre_to(xmax));
        const std::int64_t row0 = std::max<std::int64_t>(0, first_centre_from(ymin));
        const std::int64_t row1 = std::min<std::int64_t>(m_buffer.height - 1, last_centre_to(ymax));
        if (col0 > col1 || row0 > row1) continue; // covers no pixel centre
        m_row_begin[i] = std::int32_t(row0);
        m_row_last[i] = std::int32_t(row1);
      }
    });
  }

  /// Rasterizes, in face order, every face overlapping rows [row_begin, row_end).
  /// A pixel keeps the nearest face, the lowest index among equally near ones:
  /// the result does not depend on how rows are split into bands.
  void rasterize_rows(int row_begin, int row_end)
  {
    Screen_point poly[max_polygon];
    const std::size_t num_live = m_live.size();
    for (std::size_t i = 0; i < num_live; ++i) {
      if (m_row_last[i] < row_begin || m_row_begin[i] >= row_end) continue;
      const std::size_t f = m_live[i];
      const auto& t = m_tris.triangles[f];
      const std::uint8_t codes = m_vertices[t[0]].code | m_vertices[t[1]].code | m_vertices[t[2]].code;
      const int n = screen_polygon(f, codes, poly);
      for (int k = 1; k + 1 < n; ++k)
        triangle(poly[0], poly[k], poly[k + 1], std::int32_t(f), row_begin, row_end);
    }
  }

private:
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p) const { return m_pose.R * p + m_pose.t; }

  void project(std::size_t v)
  {
    const Eigen::Vector3d c = to_camera(m_tris.points[v]);
    Projected_vertex& pv = m_vertices[v];
    pv.code = m_frustum.outcode(c);
    if (pv.code != 0) return;
    Eigen::Vector2d px;
    // Without distortion, Camera::project reduces to this (same operations,
    // same bits), inlined here because it is the per-vertex cost.
    if (m_pinhole)
      px = Eigen::Vector2d(m_fx * (c.x() / c.z()) + m_cx, m_fy * (c.y() / c.z()) + m_cy);
    else
      m_camera.project(c, px);
    pv.x = std::int32_t(to_fixed(px.x()));
    pv.y = std::int32_t(to_fixed(px.y()));
    pv.inv_z = 1.0 / c.z();
  }

  /// The face as a convex screen polygon: its triangle, or what remains of it
  /// after clipping against the planes in `codes`. Returns the vertex count.
  int screen_polygon(std::size_t f, std::uint8_t codes, Screen_point* out) const
  {
    const auto& t = m_tris.triangles[f];
    if (codes == 0) {
      for (int i = 0; i < 3; ++i) {
        const Projected_vertex& v = m_vertices[t[i]];
        out[i] = Screen_point{v.x, v.y, v.inv_z};
      }
      return 3;
    }
    // Sutherland-Hodgman in camera space, one plane at a time, in a fixed order.
    struct Clip_vertex { Eigen::Vector3d c; std::int64_t vertex; }; // vertex: mesh index or -1
    Clip_vertex a[max_polygon + 1], b[max_polygon + 1];
    int n = 3;
    for (int i = 0; i < 3; ++i) a[i] = Clip_vertex{to_camera(m_tris.points[t[i]]), std::int64_t(t[i])};
    Clip_vertex* cur = a;
    Clip_vertex* next = b;
    for (std::uint8_t plane = outside_near; plane <= outside_bottom; plane <<= 1) {
      if (!(codes & plane)) continue;
      int m = 0;
      for (int i = 0; i < n; ++i) {
        const Clip_vertex& p = cur[i];
        const Clip_vertex& q = cur[(i + 1) % n];
        const double dp = m_frustum.plane_value(plane, p.c), dq = m_frustum.plane_value(plane, q.c);
        if (dp >= 0) next[m++] = p;
        if ((dp >= 0) != (dq >= 0)) {
          // The same edge seen from the neighbouring face must give the same
          // point, bit for bit: interpolate from the lexicographically smaller end.
          const bool p_first = std::lexicographical_compare(p.c.data(), p.c.data() + 3, q.c.data(), q.c.data() + 3);
          const Clip_vertex& s = p_first ? p : q;
          const Clip_vertex& e = p_first ? q : p;
          const double ds = p_first ? dp : dq, de = p_first ? dq : dp;
          const double u = ds / (ds - de);
          next[m++] = Clip_vertex{s.c + u * (e.c - s.c), -1};
        }
      }
      std::swap(cur, next);
      n = m;
      if (n < 3) return 0;
    }
    for (int i = 0; i < n; ++i) {
      if (cur[i].vertex >= 0) { // a mesh vertex inside every plane: reuse its projection
        const Projected_vertex& v = m_vertices[std::size_t(cur[i].vertex)];
        out[i] = Screen_point{v.x, v.y, v.inv_z};
        continue;
      }
      const Eigen::Vector3d& c = cur[i].c;
      Eigen::Vector2d px;
      // Only a face passing within rounding of the camera centre can get here
      // (its near-plane point rounded to z <= 0): it is edge-on, nothing to draw.
      if (!(c.z() > 0.0) || !m_camera.project(c, px)) return 0;
      out[i] = Screen_point{to_fixed(px.x()), to_fixed(px.y()), 1.0 / c.z()};
    }
    return n;
  }

  void triangle(const Screen_point& p0, const Screen_point& p1, const Screen_point& p2, std::int32_t face,
                int row_begin, int row_end)
  {
    std::int64_t area2 = (p1.x - p0.x) * (p2.y - p0.y) - (p1.y - p0.y) * (p2.x - p0.x);
    if (area2 == 0) return;
    const Screen_point* v[3] = {&p0, &p1, &p2};
    if (area2 < 0) { // back faces are kept here; culling, if asked, was done before
      std::swap(v[1], v[2]);
      area2 = -area2;
    }
    const std::int64_t xmin = std::min({p0.x, p1.x, p2.x}), xmax = std::max({p0.x, p1.x, p2.x});
    const std::int64_t ymin = std::min({p0.y, p1.y, p2.y}), ymax = std::max({p0.y, p1.y, p2.y});
    const std::int64_t col0 = std::max<std::int64_t>(0, first_centre_from(xmin));
    const std::int64_t col1 = std::min<std::int64_t>(m_buffer.width - 1, last_centre_to(xmax));
    const std::int64_t row0 = std::max<std::int64_t>(row_begin, first_centre_from(ymin));
    const std::int64_t row1 = std::min<std::int64_t>(row_end - 1, last_centre_to(ymax));
    if (col0 > col1 || row0 > row1) return;

    // Edge k is the one opposite vertex k; its function is the barycentric
    // weight of vertex k times area2. Pixel centres on an edge that is not
    // top-left are excluded by a bias of -1 folded into the function (they
    // are integers), and taken back out of the interpolation by `offset`.
    std::int64_t dx[3], dy[3], e_row[3];
    double weight[3], offset = 0.0;
    const std::int64_t px0 = col0 * fixed_one + fixed_half, py0 = row0 * fixed_one + fixed_half;
    const double inv_area2 = 1.0 / double(area2);
    for (int k = 0; k < 3; ++k) {
      const Screen_point& a = *v[(k + 1) % 3];
      const Screen_point& b = *v[(k + 2) % 3];
      const std::int64_t ex = b.x - a.x, ey = b.y - a.y;
      const std::int64_t bias = is_top_left(ex, ey) ? 0 : -1;
      dx[k] = -ey * fixed_one; // step of the function per column
      dy[k] = ex * fixed_one;  // per row
      e_row[k] = -ey * (px0 - a.x) + ex * (py0 - a.y) + bias;
      weight[k] = v[k]->inv_z * inv_area2;
      offset -= double(bias) * weight[k];
    }
    // The buffer holds 1/z while rasterizing (larger is nearer, background
    // 0): no division per pixel. Every value is computed from the exact
    // integer edge functions, never accumulated, so a pixel gets the same bits
    // whichever band it is rasterized in.
    const int width = m_buffer.width;
    std::int32_t* face_row = m_buffer.face.data() + row0 * width;
    float* inv_depth_row = m_buffer.depth.data() + row0 * width;
    // A wide box is scanned only over each row's span inside the triangle
    // (where every edge function is >= 0, found by one division per edge):
    // about half of a box is outside its triangle, and those pixels cost a
    // mispredicted branch each. The per-pixel test stays, so the same pixels get
    // the same values either way; narrow boxes skip the divisions.
    const bool spans = col1 - col0 >= 8;
    for (std::int64_t r = row0; r <= row1; ++r, face_row += width, inv_depth_row += width) {
      std::int64_t first = col0, last = col1;
      if (spans) {
        for (int k = 0; k < 3; ++k) {
          const std::int64_t e = e_row[k], step = dx[k];
          if (step > 0) {
            if (e < 0) first = std::max(first, col0 + (-e + step - 1) / step);
          } else if (step < 0) {
            if (e < 0) { last = first - 1; break; }
            last = std::min(last, col0 + e / -step);
          } else if (e < 0) {
            last = first - 1;
            break;
          }
        }
      }
      std::int64_t e0 = e_row[0] + (first - col0) * dx[0], e1 = e_row[1] + (first - col0) * dx[1],
                   e2 = e_row[2] + (first - col0) * dx[2];
      for (std::int64_t c = first; c <= last; ++c, e0 += dx[0], e1 += dx[1], e2 += dx[2]) {
        if ((e0 | e1 | e2) < 0) continue;
        const float inv_z = float(double(e0) * weight[0] + double(e1) * weight[1] + double(e2) * weight[2] + offset);
        if (inv_z > inv_depth_row[c]) {
          inv_depth_row[c] = inv_z;
          face_row[c] = face;
        }
      }
      e_row[0] += dy[0];
      e_row[1] += dy[1];
      e_row[2] += dy[2];
    }
  }

  const Triangle_arrays& m_tris;
  const Camera& m_camera;
  const Pose& m_pose;
  const View_frustum& m_frustum;
  Face_id_buffer& m_buffer;
  // The scratch's (Raster_scratch): kept from view to view.
  std::vector<Projected_vertex>& m_vertices;
  std::vector<std::uint32_t>& m_live;                  ///< faces looked at, ascending
  std::vector<std::int32_t>& m_row_begin, & m_row_last; ///< per entry of m_live
  const bool m_pinhole;
  const double m_fx, m_fy, m_cx, m_cy;
};

} // namespace

void rasterize(const Triangle_arrays& tris, const Camera& camera, const Pose& pose, const View_frustum& frustum,
               const Visibility_options& options, const Face_blocks* blocks, Face_id_buffer& buffer,
               Raster_scratch& scratch)
{
  if (buffer.width <= 0 || buffer.height <= 0) {
    scratch.live.clear();
    scratch.live_is_every_face = false;
    scratch.culled.clear();
    return;
  }
  Rasterizer raster(tris, camera, pose, frustum, buffer, scratch);
  raster.choose_faces_and_project(blocks, scratch);
  raster.find_row_ranges(options.cull_back_faces, scratch.culled);
  // Row bands are owned by one task each; every band scans the face ranges,
  // which is cheap next to rasterizing, so one band per thread is enough.
  const int num_bands = std::clamp(tbb::this_task_arena::max_concurrency(), 1, buffer.height);
  std::fill(buffer.depth.begin(), buffer.depth.end(), 0.0f); // 1/z of the background
  tbb::parallel_for(0, num_bands, [&](int band) {
    const int begin = int(std::int64_t(buffer.height) * band / num_bands);
    const int end = int(std::int64_t(buffer.height) * (band + 1) / num_bands);
    raster.rasterize_rows(begin, end);
    float* d = buffer.depth.data() + std::size_t(begin) * buffer.width;
    float* const d_end = buffer.depth.data() + std::size_t(end) * buffer.width;
    // 1 / 0 = +inf: the background needs no branch, and the loop vectorizes.
    for (; d != d_end; ++d) *d = 1.0f / *d;
  });
}

} // namespace internal
} // namespace sml
