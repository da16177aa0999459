// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_VISIBILITY_CACHE_H
#define SML_VISIBILITY_CACHE_H

/// \file visibility_cache.h
/// Fast re-runs: what the rasterizer (or the ray caster) found in each view,
/// kept in a folder so that relabeling the same mesh from the same cameras
/// with new likelihoods, or other MRF options, skips visibility.
///
/// A view's entry is the file `FOLDER/<name>-<hash>.smlvis` (the view's name
/// made file-safe, and 8 hex digits of a hash of the name). It holds the
/// view's face-ID buffer and sub-pixel faces, which are all the data term
/// reads of a view (not the depth buffer), compressed losslessly (each row's
/// face IDs as differences from the pixel before, zstd level 1), behind a key:
/// - the format and visibility revision (visibility_cache_revision),
/// - the mesh as it is labeled: its vertex and face counts and two 128-bit
///   MurmurHash3 digests of its flat arrays (coordinates after the scene's
///   recentring, the face index triples; mesh_digest),
/// - the camera the view is rendered with (model, every parameter, width and
///   height, after the scaling to the likelihood image) and its pose (R, t),
/// - every option that changes what a view sees (Visibility_options: backend,
///   back-face culling, sub-pixel faces and their depth tolerance).
/// Numbers are compared bit for bit: an entry whose key differs in anything is
/// stale, recomputed and rewritten. The whole file is covered by a 64-bit
/// checksum: a truncated or corrupt entry is detected, reported (outcome
/// `corrupt`, with the reason) and recomputed, never trusted.
///
/// Entries are written to a temporary file beside them and renamed
/// (atomic_file.h), so a reader sees a whole entry or none, and two runs that
/// share a folder never corrupt it (the last writer of an entry wins; each
/// reader checks the key). A run killed while writing can leave a hidden
/// temporary `.<name>.tmp<pid>_<n>.smlvis`; it is never read.

#include <sml/camera.h>
#include <sml/mesh.h>
#include <sml/visibility.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

namespace sml {

/// Bumped whenever an entry's layout or what the visibility backends return
/// for the same inputs changes, so that entries of another revision are stale.
constexpr std::uint32_t visibility_cache_revision = 1;

/// The identity of a mesh as the views see it: counts and MurmurHash3 x64 128
/// digests of the coordinates (`points`, as doubles) and of the face index
/// triples (`triangles`).
struct Mesh_digest
{
  std::uint64_t num_points = 0, num_faces = 0;
  std::array<std::uint64_t, 2> points{}, triangles{};
  friend bool operator==(const Mesh_digest& a, const Mesh_digest& b)
  {
    return a.num_points == b.num_points && a.num_faces == b.num_faces && a.points == b.points &&
           a.triangles == b.triangles;
  }
};

/// The digest of flat triangle arrays (a few milliseconds per million faces).
Mesh_digest mesh_digest(const Triangle_arrays& triangles);

/// How a view's visibility was obtained.
enum class Visibility_cache_outcome
{
  not_used, ///< no cache, or the view was not rendered (it has no likelihoods)
  hit,      ///< read from its entry
  missing,  ///< no entry: rendered, and the entry written
  stale,    ///< an entry of another mesh, camera, option or revision: rendered and rewritten
  corrupt   ///< an entry that is not whole (truncated, checksum, not an entry): rendered and rewritten
};

/// "not_used", "hit", "missing", "stale", "corrupt".
const char* visibility_cache_outcome_name(Visibility_cache_outcome outcome);

/// A folder of visibility entries (see the file's description). Thread-safe:
/// `render` may be called concurrently for different views.
class Visibility_cache
{
public:
  /// Uses `folder`, creating it (and its parents) when missing, and checks
  /// that a file can be written into it, so that a cache that cannot be
  /// written is said before any work.
  /// \throws Output_error naming the folder when it cannot be created or written
  explicit Visibility_cache(std::filesystem::path folder);

  const std::filesystem::path& folder() const { return m_folder; }

  /// The entry of the view named `view_name` (`view_index` names views without a name).
  std::filesystem::path entry_path(const std::string& view_name, std::size_t view_index = 0) const;

  /// What render() did.
  struct Result
  {
    /// The face IDs and sub-pixel faces of the view; `depth` is empty, whether
    /// the buffer was read or rendered (the data term does not read it).
    Face_id_buffer buffer;
    Visibility_cache_outcome outcome = Visibility_cache_outcome::not_used;
    /// Why a corrupt entry was not used, or why an entry could not be written
    /// (the run goes on: the buffer is right, the next run renders again); empty otherwise.
    std::string problem;
    /// The entry was (re)written by this call.
    bool written = false;
  };

  /// The view's buffer: its entry's when the entry is whole and its key is
  /// this mesh's, camera's, pose's and options'; otherwise
  /// `context.render(camera, pose, options)`, written into the entry.
  /// The buffer is the same, bit for bit, either way.
  /// \param mesh mesh_digest(context.triangles()), computed once for all views
  /// \throws what Visibility_context::render throws
  Result render(const Visibility_context& context, const Mesh_digest& mesh, const std::string& view_name,
                std::size_t view_index, const Camera& camera, const Pose& pose,
                const Visibility_options& options) const;

private:
  std::filesystem::path m_folder;
};

namespace internal {
/// MurmurHash3 x64 128 (Austin Appleby's, public domain) of `size` bytes.
/// Written here because none of sml's dependencies offers a stable 128-bit
/// digest: std::hash and boost::hash are 64-bit and may change between
/// versions (a cache key must not), and zstd's XXH64 is not its public API.
std::array<std::uint64_t, 2> murmur3_128(const void* data, std::size_t size, std::uint64_t seed = 0);
/// The bytes of an entry, and back: for tests and measurements. decode
/// returns the outcome (hit, stale or corrupt) and fills `buffer` on a hit.
std::string encode_visibility_entry(const std::string& key, const Face_id_buffer& buffer);
Visibility_cache_outcome decode_visibility_entry(const std::string& bytes, const std::string& key,
                                                 Face_id_buffer& buffer, std::string& problem);
/// The key of a view (see the file's description).
std::string visibility_entry_key(const Mesh_digest& mesh, const Camera& camera, const Pose& pose,
                                 const Visibility_options& options);
} // namespace internal

} // namespace sml

#endif // SML_VISIBILITY_CACHE_H
