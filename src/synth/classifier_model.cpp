// SPDX-License-Identifier: GPL-3.0-or-later
#include "synth/classifier_model.h"
#include "synth/procedural_noise.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace sml {
namespace synth {
namespace internal {

namespace {

constexpr int C = num_synth_classes;

// Stream identifiers: each kind of random value has its own key.
enum Stream : std::uint64_t {
  stream_field = 11,
  stream_facet,
  stream_mask_other_vertical,
  stream_mask_roof,
  stream_mask_wall_base,
  stream_blob,
  stream_pixel
};

std::uint64_t stream_key(const Synth_options& options, Stream s) { return hash_key(options.seed, 0x5EEDull, s); }

// Value noise over an image: lattice values (of unit variance, from a
// triangular distribution) on a grid of spacing `spacing` pixels,
// interpolated with a quintic fade. Tabulated once per view, so a pixel
// costs four lookups per class instead of four hashes.
class Image_lattice
{
public:
  Image_lattice(std::uint64_t key, int width, int height, double spacing)
    : m_inv_spacing(1.0 / spacing), m_gw(int(width / spacing) + 2), m_gh(int(height / spacing) + 2),
      m_values(std::size_t(m_gw) * m_gh * C)
  {
    for (int y = 0; y < m_gh; ++y)
      for (int x = 0; x < m_gw; ++x) {
        float z[4];
        unit_noise4(hash_key(key, std::uint64_t(y) * std::uint64_t(m_gw) + std::uint64_t(x)), z);
        for (int c = 0; c < C; ++c) m_values[(std::size_t(y) * m_gw + x) * C + c] = z[c];
      }
  }

  /// Adds `scale` times the field at pixel centre (x + 0.5, y + 0.5) to `out`.
  void add(int x, int y, float scale, float* out) const
  {
    const double gx = (x + 0.5) * m_inv_spacing, gy = (y + 0.5) * m_inv_spacing;
    const int ix = std::min(int(gx), m_gw - 2), iy = std::min(int(gy), m_gh - 2);
    const float tx = float(fade(gx - ix)), ty = float(fade(gy - iy));
    const float* v00 = &m_values[(std::size_t(iy) * m_gw + ix) * C];
    const float* v10 = v00 + C;
    const float* v01 = v00 + std::size_t(m_gw) * C;
    const float* v11 = v01 + C;
    for (int c = 0; c < C; ++c) {
      const float a = v00[c] + (v10[c] - v00[c]) * tx, b = v01[c] + (v11[c] - v01[c]) * tx;
      out[c] += scale * (a + (b - a) * ty);
    }
  }

private:
  double m_inv_spacing;
  int m_gw, m_gh;
  std::vector<float> m_values;
};

double mask(std::uint64_t key, const Eigen::Vector3d& x, double wavelength)
{
  return smoothstep(-0.3, 0.6, smooth_field_3d(key, x, 1.0 / wavelength));
}

} // namespace

std::vector<float> compute_face_logits(const Mesh& mesh, const std::vector<int>& labels,
                                       const std::vector<Shade_disc>& shades, const Synth_options& options,
                                       const Classifier_model& model)
{
  const Triangle_arrays tris = make_triangle_arrays(mesh);
  const std::size_t nf = tris.num_faces();
  std::vector<float> logits(nf * C, 0.0f);
  const double d = options.difficulty;
  // The clustered, view-shared terms: d x confusion (exactly d when confusion is 1).
  const double dc = d * options.confusion;
  const bool failure = options.preset == Preset::failure;
  std::array<std::uint64_t, C> field_keys;
  for (int c = 0; c < C; ++c) field_keys[c] = hash_key(stream_key(options, stream_field), std::uint64_t(c));
  const std::uint64_t facet_key = stream_key(options, stream_facet);
  const std::uint64_t other_vertical_key = stream_key(options, stream_mask_other_vertical);
  const std::uint64_t roof_key = stream_key(options, stream_mask_roof);
  const std::uint64_t wall_base_key = stream_key(options, stream_mask_wall_base);

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const auto& t = tris.triangles[f];
      const Eigen::Vector3d &p0 = tris.points[t[0]], &p1 = tris.points[t[1]], &p2 = tris.points[t[2]];
      const Eigen::Vector3d x = (p0 + p1 + p2) / 3.0;
      Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
      const double len = n.norm();
      n = len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
      const int label = labels[f];
      double l[C] = {0.0, 0.0, 0.0, 0.0};

      l[label] += model.evidence * ((failure && label == ground) ? model.failure_ground_evidence : 1.0);

      // (d) the same surface is wrong the same way from every view.
      for (int c = 0; c < C; ++c)
        l[c] += dc * model.field_sigma * smooth_field_3d(field_keys[c], x, 1.0 / model.field_wavelength);
      float z[4];
      unit_noise4(hash_key(facet_key, f), z);
      for (int c = 0; c < C; ++c) l[c] += d * model.facet_sigma * z[c];

      // (c) class-specific confusions.
      if (label == other && std::abs(n.z()) < 0.5)
        l[wall] += dc * model.other_vertical_as_wall * mask(other_vertical_key, x, model.mask_wavelength);
      if (label == other && n.z() > 0.7)
        l[ground] += dc * model.roof_as_ground * mask(roof_key, x, model.mask_wavelength);
      if (label == ground) {
        double shade = 0.0;
        for (const Shade_disc& s : shades) {
          const double dist = (Eigen::Vector2d(x.x(), x.y()) - s.center).norm();
          shade = std::max(shade, 1.0 - smoothstep(0.8 * s.radius, 1.3 * s.radius, dist));
        }
        l[vegetation] += dc * model.shaded_ground_as_vegetation * shade;
      }
      if (label == wall && x.z() < 1.5)
        l[other] += dc * model.wall_base_as_other * (1.0 - smoothstep(1.0, 1.5, x.z())) *
                    mask(wall_base_key, x, model.mask_wavelength);

      if (failure) {
        l[ground] += model.failure_ground_bias;
        if (label == ground) {
          l[other] += model.failure_ground_as_other;
          l[wall] += model.failure_ground_as_wall;
        }
      }
      for (int c = 0; c < C; ++c) logits[f * C + c] = float(l[c]);
    }
  });
  return logits;
}

Likelihood_image draw_view_likelihoods(const Face_id_buffer& visibility, const std::vector<float>& face_logits,
                                       std::size_t view_index, const Synth_options& options,
                                       const Classifier_model& model)
{
  const int w = visibility.width, h = visibility.height;
  const std::size_t n = std::size_t(w) * h;
  const float d = float(options.difficulty);
  const std::uint64_t view_blob_key = hash_key(stream_key(options, stream_blob), view_index);
  const std::uint64_t pixel_key = hash_key(stream_key(options, stream_pixel), view_index);
  const double spacing = std::max(2.0, model.blob_wavelength * w);
  const Image_lattice blobs0(hash_key(view_blob_key, 0), w, h, spacing);
  const Image_lattice blobs1(hash_key(view_blob_key, 1), w, h, std::max(2.0, spacing / 2.3));
  const float blob0 = float(options.difficulty * options.confusion) * float(model.blob_sigma), blob1 = 0.5f * blob0;
  const float pixel_sigma = d * float(model.pixel_sigma);
  const float inv_t = float(1.0 / model.temperature);

  std::vector<float> f32;
  std::vector<std::uint16_t> f16;
  std::vector<std::uint8_t> u8;
  switch (options.dtype) {
  case Likelihood_dtype::float32: f32.resize(n * C); break;
  case Likelihood_dtype::float16: f16.resize(n * C); break;
  case Likelihood_dtype::uint8: u8.resize(n * C); break;
  }

  tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& rows) {
    for (int y = rows.begin(); y != rows.end(); ++y)
      for (int x = 0; x < w; ++x) {
        const std::size_t i = std::size_t(y) * w + x;
        const std::int32_t face = visibility.face[i];
        float l[C] = {0.0f, 0.0f, 0.0f, 0.0f};
        if (face >= 0)
          for (int c = 0; c < C; ++c) l[c] = face_logits[std::size_t(face) * C + c];
        blobs0.add(x, y, blob0, l);
        blobs1.add(x, y, blob1, l);
        float z[4];
        unit_noise4(hash_key(pixel_key, i), z);
        float m = -1e30f;
        for (int c = 0; c < C; ++c) {
          l[c] = (l[c] + pixel_sigma * z[c]) * inv_t;
          m = std::max(m, l[c]);
        }
        float sum = 0.0f;
        for (int c = 0; c < C; ++c) sum += (l[c] = std::exp(l[c] - m));
        const float inv = 1.0f / sum;
        for (int c = 0; c < C; ++c) {
          const float p = l[c] * inv;
          switch (options.dtype) {
          case Likelihood_dtype::float32: f32[i * C + c] = p; break;
          case Likelihood_dtype::float16: f16[i * C + c] = sml::internal::float_to_half(p); break;
          case Likelihood_dtype::uint8: u8[i * C + c] = std::uint8_t(std::lround(p * 255.0f)); break;
          }
        }
      }
  });

  switch (options.dtype) {
  case Likelihood_dtype::float32: return Likelihood_image::from_float32(w, h, C, std::move(f32));
  case Likelihood_dtype::float16: return Likelihood_image::from_float16(w, h, C, std::move(f16));
  case Likelihood_dtype::uint8: break;
  }
  return Likelihood_image::from_uint8(w, h, C, std::move(u8));
}

} // namespace internal
} // namespace synth
} // namespace sml
