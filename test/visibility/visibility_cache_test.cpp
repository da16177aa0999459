// SPDX-License-Identifier: GPL-3.0-or-later
// The visibility cache: entries give back the rendered buffer bit for bit, any
// change of mesh, camera, pose or option makes them stale, damaged entries are
// detected, and the folder is made or refused before any work.
#include <sml/visibility_cache.h>

#include <sml/error.h>

#include "visibility/test_meshes.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_visibility_cache_test {

namespace {

namespace fs = std::filesystem;
using sml::Face_id_buffer;
using sml::Visibility_cache;
using sml::Visibility_cache_outcome;
using sml::Visibility_context;
using sml::Visibility_options;

class Scratch
{
public:
  Scratch()
  {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    m_path = fs::path(SML_BINARY_DIR) / "test_visibility_scratch" /
             (std::string(info->test_suite_name()) + "." + info->name() + "." + std::to_string(::getpid()));
    fs::remove_all(m_path);
    fs::create_directories(m_path);
  }
  ~Scratch()
  {
    std::error_code ec;
    fs::remove_all(m_path, ec);
  }
  const fs::path& path() const { return m_path; }

private:
  fs::path m_path;
};

std::string read_bytes(const fs::path& p)
{
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& p, const std::string& bytes)
{
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// A wavy 120 x 90 grid (21,600 faces) in front of the camera: large faces that
// cover pixels, folds that hide others, and faces smaller than a pixel.
sml::Triangle_arrays wavy_grid()
{
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 3>> tris;
  sml_test::add_grid(points, tris, 120, 90, [](double u, double v) {
    return Eigen::Vector3d(8 * u - 4, 6 * v - 3, 10 + 0.8 * std::sin(9 * u) * std::cos(7 * v));
  });
  sml::Triangle_arrays t;
  t.points = points;
  for (const auto& f : tris) t.triangles.push_back({std::uint32_t(f[0]), std::uint32_t(f[1]), std::uint32_t(f[2])});
  return t;
}

sml::Camera camera() { return sml_test::make_pinhole(64, 48, 40.0, 32.0, 24.0); }

void expect_same_buffer(const Face_id_buffer& a, const Face_id_buffer& b)
{
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  EXPECT_EQ(a.face, b.face);
  ASSERT_EQ(a.subpixel_faces.size(), b.subpixel_faces.size());
  for (std::size_t i = 0; i < a.subpixel_faces.size(); ++i) {
    const sml::Subpixel_face &x = a.subpixel_faces[i], &y = b.subpixel_faces[i];
    EXPECT_EQ(x.face, y.face);
    EXPECT_EQ(x.x, y.x);
    EXPECT_EQ(x.y, y.y);
    EXPECT_EQ(std::memcmp(&x.area, &y.area, sizeof(float)), 0) << "sub-pixel area " << i << " not bit for bit";
  }
}

struct Fixture
{
  sml::Triangle_arrays triangles = wavy_grid();
  Visibility_context context{triangles};
  sml::Mesh_digest digest = sml::mesh_digest(triangles);
  sml::Camera cam = camera();
  sml::Pose pose;  // at the origin, looking along +z
  Visibility_options options;
};

TEST(Visibility_cache, MurmurHash3MatchesTheReferenceVectors)
{
  EXPECT_EQ(sml::internal::murmur3_128("", 0), (std::array<std::uint64_t, 2>{0, 0}));
  const char* fox = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(sml::internal::murmur3_128(fox, std::strlen(fox)),
            (std::array<std::uint64_t, 2>{0xe34bbc7bbc071b6cULL, 0x7a433ca9c49a9347ULL}));
}

TEST(Visibility_cache, AnEntryGivesBackTheRenderedBufferBitForBit)
{
  Scratch dir;
  Fixture s;
  const Face_id_buffer rendered = s.context.render(s.cam, s.pose, s.options);
  ASSERT_GT(rendered.subpixel_faces.size(), 100u) << "the scene must have sub-pixel faces to test them";
  std::size_t background = 0;
  for (const std::int32_t f : rendered.face) background += f < 0;
  ASSERT_GT(background, 0u);

  const Visibility_cache cache(dir.path() / "cache");
  const Visibility_cache::Result first = cache.render(s.context, s.digest, "view_a.png", 0, s.cam, s.pose, s.options);
  EXPECT_EQ(first.outcome, Visibility_cache_outcome::missing);
  EXPECT_TRUE(first.written);
  EXPECT_TRUE(first.problem.empty()) << first.problem;
  EXPECT_TRUE(first.buffer.depth.empty());
  expect_same_buffer(first.buffer, rendered);
  ASSERT_TRUE(fs::is_regular_file(cache.entry_path("view_a.png")));

  const Visibility_cache::Result second = cache.render(s.context, s.digest, "view_a.png", 0, s.cam, s.pose, s.options);
  EXPECT_EQ(second.outcome, Visibility_cache_outcome::hit);
  EXPECT_FALSE(second.written);
  EXPECT_TRUE(second.buffer.depth.empty());
  expect_same_buffer(second.buffer, rendered);

  // The ray caster's buffer too (its own key).
  Visibility_options ray = s.options;
  ray.backend = sml::Visibility_backend::ray_cast;
  EXPECT_EQ(cache.render(s.context, s.digest, "view_a.png", 0, s.cam, s.pose, ray).outcome,
            Visibility_cache_outcome::stale);
  const Visibility_cache::Result ray_hit = cache.render(s.context, s.digest, "view_a.png", 0, s.cam, s.pose, ray);
  EXPECT_EQ(ray_hit.outcome, Visibility_cache_outcome::hit);
  expect_same_buffer(ray_hit.buffer, s.context.render(s.cam, s.pose, ray));
}

TEST(Visibility_cache, AChangedVertexCameraPoseOrOptionMakesTheEntryStale)
{
  Scratch dir;
  Fixture s;
  const Visibility_cache cache(dir.path());
  const auto outcome = [&](const Visibility_context& context, const sml::Mesh_digest& digest, const sml::Camera& cam,
                           const sml::Pose& pose, const Visibility_options& options) {
    const Visibility_cache::Result r = cache.render(context, digest, "v", 0, cam, pose, options);
    expect_same_buffer(r.buffer, context.render(cam, pose, options));  // never the stale entry's
    return r.outcome;
  };
  ASSERT_EQ(outcome(s.context, s.digest, s.cam, s.pose, s.options), Visibility_cache_outcome::missing);
  ASSERT_EQ(outcome(s.context, s.digest, s.cam, s.pose, s.options), Visibility_cache_outcome::hit);

  // One vertex moved by one unit in the last place: another mesh.
  sml::Triangle_arrays moved = s.triangles;
  Eigen::Vector3d& p = moved.points[moved.points.size() / 2];
  p.z() = std::nextafter(p.z(), 1e300);
  const Visibility_context moved_context(moved);
  const sml::Mesh_digest moved_digest = sml::mesh_digest(moved);
  EXPECT_FALSE(moved_digest == s.digest);
  EXPECT_EQ(outcome(moved_context, moved_digest, s.cam, s.pose, s.options), Visibility_cache_outcome::stale);
  EXPECT_EQ(outcome(moved_context, moved_digest, s.cam, s.pose, s.options), Visibility_cache_outcome::hit);
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, s.pose, s.options), Visibility_cache_outcome::stale);

  // The same points, another face order: another mesh.
  sml::Triangle_arrays reordered = s.triangles;
  std::swap(reordered.triangles[0], reordered.triangles[1]);
  EXPECT_FALSE(sml::mesh_digest(reordered) == s.digest);

  // The camera: a focal length, a principal point, the model, the size.
  sml::Camera focal = s.cam;
  focal.params[0] = std::nextafter(focal.params[0], 1e300);
  EXPECT_EQ(outcome(s.context, s.digest, focal, s.pose, s.options), Visibility_cache_outcome::stale);
  sml::Camera centre = s.cam;
  centre.params[3] += 0.25;
  EXPECT_EQ(outcome(s.context, s.digest, centre, s.pose, s.options), Visibility_cache_outcome::stale);
  sml::Camera model = s.cam;
  model.model = sml::Camera_model::opencv;
  model.params = {40.0, 40.0, 32.0, 24.0, 0.0, 0.0, 0.0, 0.0};  // the same projection, another model
  EXPECT_EQ(outcome(s.context, s.digest, model, s.pose, s.options), Visibility_cache_outcome::stale);
  EXPECT_EQ(outcome(s.context, s.digest, s.cam.scaled_to(32, 24), s.pose, s.options), Visibility_cache_outcome::stale);

  // The pose.
  sml::Pose shifted = s.pose;
  shifted.t.x() = 1e-12;
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, shifted, s.options), Visibility_cache_outcome::stale);
  sml::Pose turned = s.pose;
  turned.R = Eigen::AngleAxisd(1e-9, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, turned, s.options), Visibility_cache_outcome::stale);

  // Every visibility option.
  Visibility_options cull = s.options;
  cull.cull_back_faces = true;
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, s.pose, cull), Visibility_cache_outcome::stale);
  Visibility_options no_subpixel = s.options;
  no_subpixel.record_subpixel_faces = false;
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, s.pose, no_subpixel), Visibility_cache_outcome::stale);
  Visibility_options tolerance = s.options;
  tolerance.subpixel_depth_tolerance = 2e-3;
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, s.pose, tolerance), Visibility_cache_outcome::stale);

  // And back: rewritten for the original inputs, then read.
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, s.pose, s.options), Visibility_cache_outcome::stale);
  EXPECT_EQ(outcome(s.context, s.digest, s.cam, s.pose, s.options), Visibility_cache_outcome::hit);
}

TEST(Visibility_cache, ATruncatedOrDamagedEntryIsDetectedAndRecomputed)
{
  Scratch dir;
  Fixture s;
  const Visibility_cache cache(dir.path());
  const Face_id_buffer rendered = s.context.render(s.cam, s.pose, s.options);
  ASSERT_EQ(cache.render(s.context, s.digest, "v", 0, s.cam, s.pose, s.options).outcome,
            Visibility_cache_outcome::missing);
  const fs::path entry = cache.entry_path("v");
  const std::string whole = read_bytes(entry);
  ASSERT_GT(whole.size(), 200u);

  const auto expect_corrupt = [&](const std::string& bytes, const std::string& reason) {
    write_bytes(entry, bytes);
    const Visibility_cache::Result r = cache.render(s.context, s.digest, "v", 0, s.cam, s.pose, s.options);
    EXPECT_EQ(r.outcome, Visibility_cache_outcome::corrupt) << reason;
    EXPECT_NE(r.problem.find(entry.string()), std::string::npos) << r.problem;
    EXPECT_NE(r.problem.find(reason), std::string::npos) << r.problem;
    expect_same_buffer(r.buffer, rendered);
    EXPECT_TRUE(r.written);
    EXPECT_EQ(read_bytes(entry), whole) << "the entry is rewritten whole";
  };
  expect_corrupt(whole.substr(0, whole.size() / 2), "checksum mismatch");
  expect_corrupt(whole.substr(0, whole.size() - 1), "checksum mismatch");
  expect_corrupt(whole.substr(0, 5), "truncated");
  expect_corrupt("", "truncated");
  std::string flipped = whole;
  flipped[flipped.size() / 3] ^= 0x10;  // inside the compressed buffer
  expect_corrupt(flipped, "checksum mismatch");
  std::string key_flipped = whole;
  key_flipped[20] ^= 0x01;  // inside the key: damaged, not another mesh's
  expect_corrupt(key_flipped, "checksum mismatch");
  expect_corrupt(std::string(4096, 'x'), "not a visibility cache entry");
  expect_corrupt(whole + "tail", "checksum mismatch");

  // The decoder alone, on a whole entry of another key: stale, not corrupt.
  Face_id_buffer out;
  std::string problem;
  EXPECT_EQ(sml::internal::decode_visibility_entry(whole, "another key", out, problem),
            Visibility_cache_outcome::stale);
  EXPECT_TRUE(problem.empty());
}

TEST(Visibility_cache, EntriesOfEmptyAndSmallViewsRoundTrip)
{
  Scratch dir;
  Fixture s;
  const Visibility_cache cache(dir.path());
  // A camera looking away: every pixel background, no sub-pixel face.
  sml::Pose away;
  away.R = Eigen::AngleAxisd(EIGEN_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const sml::Pose poses[2] = {away, s.pose};
  for (const sml::Camera& cam : {s.cam, sml_test::make_pinhole(1, 1, 1.0, 0.5, 0.5)}) {
    for (int k = 0; k < 2; ++k) {
      const sml::Pose& pose = poses[k];
      const std::string name = "small_" + std::to_string(cam.width) + "_" + std::to_string(k);
      const Face_id_buffer rendered = s.context.render(cam, pose, s.options);
      EXPECT_EQ(cache.render(s.context, s.digest, name, 0, cam, pose, s.options).outcome,
                Visibility_cache_outcome::missing);
      const Visibility_cache::Result r = cache.render(s.context, s.digest, name, 0, cam, pose, s.options);
      EXPECT_EQ(r.outcome, Visibility_cache_outcome::hit) << name;
      expect_same_buffer(r.buffer, rendered);
    }
  }
}

TEST(Visibility_cache, EntryNamesAreFileSafeAndDistinct)
{
  Scratch dir;
  const Visibility_cache cache(dir.path());
  const fs::path a = cache.entry_path("street/cam 1.jpg"), b = cache.entry_path("street_cam_1.jpg"),
                 c = cache.entry_path(".hidden"), d = cache.entry_path("", 7), e = cache.entry_path("", 8);
  for (const fs::path& p : {a, b, c, d, e}) {
    EXPECT_EQ(p.parent_path(), dir.path()) << p;
    EXPECT_NE(p.filename().string()[0], '.') << p;
    EXPECT_EQ(p.extension(), ".smlvis") << p;
  }
  EXPECT_NE(a, b);
  EXPECT_NE(d, e);
  EXPECT_EQ(a.filename().string().rfind("street_cam_1.jpg-", 0), 0u) << a;
}

TEST(Visibility_cache, TheFolderIsCreatedOrRefusedAtOnce)
{
  Scratch dir;
  const fs::path nested = dir.path() / "a" / "b" / "cache";
  { const Visibility_cache cache(nested); }
  EXPECT_TRUE(fs::is_directory(nested));
  EXPECT_TRUE(fs::is_empty(nested)) << "the writability probe is removed";

  std::ofstream(dir.path() / "a_file") << "x";
  for (const fs::path& bad : {dir.path() / "a_file", dir.path() / "a_file" / "cache"}) {
    try {
      const Visibility_cache cache(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const sml::Output_error& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("visibility cache"), std::string::npos) << e.what();
    }
  }
  if (::geteuid() != 0) {  // root writes anywhere
    const fs::path ro = dir.path() / "read_only";
    fs::create_directories(ro);
    fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(Visibility_cache{ro}, sml::Output_error);
    fs::permissions(ro, fs::perms::owner_all);
  }
}

TEST(Visibility_cache, ThreadsSharingAnEntryNeverSeeAPartialOne)
{
  Scratch dir;
  Fixture s;
  const Visibility_cache cache(dir.path());
  const Face_id_buffer rendered = s.context.render(s.cam, s.pose, s.options);
  Visibility_options cull = s.options;
  cull.cull_back_faces = true;
  const Face_id_buffer culled = s.context.render(s.cam, s.pose, cull);
  // Four threads write and read one entry with two keys in turn: each read is
  // a whole entry (hit or stale), never corrupt.
  std::vector<std::thread> threads;
  std::vector<int> corrupt(4, 0), wrong(4, 0);
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 12; ++i) {
        const Visibility_options& o = (i + t) % 2 ? cull : s.options;
        const Visibility_cache::Result r = cache.render(s.context, s.digest, "shared", 0, s.cam, s.pose, o);
        corrupt[t] += r.outcome == Visibility_cache_outcome::corrupt;
        wrong[t] += r.buffer.face != (&o == &cull ? culled : rendered).face;
      }
    });
  for (std::thread& t : threads) t.join();
  for (int t = 0; t < 4; ++t) {
    EXPECT_EQ(corrupt[t], 0);
    EXPECT_EQ(wrong[t], 0);
  }
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    ++files;
    EXPECT_NE(e.path().filename().string()[0], '.') << "a temporary was left: " << e.path();
  }
  EXPECT_EQ(files, 1u);
}

} // namespace

} // namespace sml_visibility_cache_test
