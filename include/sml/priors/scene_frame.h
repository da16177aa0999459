// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_SCENE_FRAME_H
#define SML_PRIORS_SCENE_FRAME_H

/// \file scene_frame.h
/// The orientation frame of the priors, tied to the scene rather than to the
/// axes of its file: the up direction (from the cameras, or the user's) and a
/// horizontal reference direction found in the mesh. Rotating a whole scene
/// (mesh and poses) rotates this frame with it, so the priors' azimuth and
/// inclination bins and the local prior's lattice, which are measured in it,
/// give the same labels in any frame of the file (test/pipeline/frame_invariance_test.cpp).

#include <sml/scene.h>

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <vector>

namespace sml {

/// Where the up direction of a labeling came from.
enum class Up_source {
  cameras, ///< estimated from the views' orientations (estimate_up_from_views)
  user,    ///< given (`--up`, Labeling_options::up)
  fallback ///< neither: +Z, the documented default ("default" in report.json)
};

/// "cameras", "user" or "default".
const char* up_source_word(Up_source source);

/// What estimate_up_from_views found, and how consistent the views were.
struct Up_estimate
{
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ(); ///< unit; the direction used
  Up_source source = Up_source::fallback;
  /// The cameras' estimate even when it was not trusted (then `up` is +Z);
  /// zero when there were no views.
  Eigen::Vector3d cameras_up = Eigen::Vector3d::Zero();
  std::size_t views = 0;   ///< views that voted
  std::size_t inliers = 0; ///< views whose right axis is within max_roll_degrees of horizontal
  /// Mean resultant length of the views' image-up vectors (1: all equal).
  double mean_resultant_length = 0.0;
  /// Angles (degrees) between each view's image-up and the estimate: they
  /// include the views' pitch (a view looking 30 degrees down tilts its
  /// image-up by 30 degrees), so they are large for drone views by nature.
  double median_angle = 0.0, max_angle = 0.0;
  /// Roll (degrees) of each view about its optical axis with respect to the
  /// estimate: asin |x_i . up| for the right axis x_i. Upright photos have 0.
  double median_roll = 0.0, max_roll = 0.0;
  /// Whether the cameras' estimate was consistent enough to be used.
  bool trusted = false;
  /// How it was obtained, or why it was not trusted (for the log and the report).
  std::string note;
};

/// Limits of estimate_up_from_views.
struct Up_estimate_options
{
  /// A view whose right axis is more than this from horizontal (a portrait
  /// photo, a tilted one) is an outlier and does not vote.
  double max_roll_degrees = 20.0;
  /// The estimate is trusted only when the median roll of all views is at most this.
  double max_median_roll_degrees = 10.0;
  /// Below this second eigenvalue of the right axes' scatter (about 8 degrees
  /// of rms heading spread) the right axes are taken as parallel.
  double min_heading_spread = 0.02;
  /// With parallel right axes, the image-ups must have at least this mean resultant length.
  double min_resultant_length = 0.9;
};

/// The up direction from the views' orientations, assuming that photographs
/// are taken upright (no roll), as COLMAP's image-orientation aligner and
/// OpenMVG's upright assumption do. With COLMAP's camera axes (x right, y down,
/// z forward in the image), view i's right axis in the world is x_i = row 0 of
/// R_i, its image-up u_i = -row 1 and its optical axis z_i = row 2. An upright
/// view has a horizontal right axis whatever its pitch, so up is the direction
/// most perpendicular to every x_i: the eigenvector of the smallest eigenvalue
/// of sum x_i x_i^T, on the side of sum (u_i - z_i) (image-up, or straight up
/// for a view looking down: a nadir drone view, whose image-up is horizontal,
/// still says where up is through its optical axis). Views rolled by more than
/// max_roll_degrees are dropped and the estimate recomputed (twice at most).
/// When the right axes are parallel (one heading: a car's forward camera),
/// they leave up free in a plane; then up is the mean image-up projected into
/// that plane. The estimate is trusted when at least 2 views remain, they are
/// more than half of the views, the median roll is at most
/// max_median_roll_degrees, and, with parallel right axes, the image-ups agree
/// (mean resultant length >= min_resultant_length). Otherwise `up` is +Z,
/// `source` is fallback and `note` says why. A set of portrait photos all
/// turned the same way is, from the cameras alone, the same as a set of
/// landscape photos with parallel right axes: no estimator of this kind can
/// tell them apart (pass `--up`).
Up_estimate estimate_up_from_views(const std::vector<View>& views,
                                   const Up_estimate_options& options = Up_estimate_options());

/// The up direction of a labeling: `user_up` normalised when it is non-zero
/// (source user; the cameras' estimate is still computed and reported beside
/// it), else estimate_up_from_views(*views) (null or no views: +Z, fallback).
Up_estimate labeling_up(const Eigen::Vector3d& user_up, const std::vector<View>* views);

/// The priors' orientation frame: a right-handed orthonormal basis (e1, e2, up).
struct Scene_frame
{
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX(); ///< horizontal reference: azimuth 0, lattice axis 0
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY(); ///< up x e1: azimuth 90 degrees, lattice axis 1
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ(); ///< inclination 0, lattice axis 2
  /// What e1 was taken from: "walls" (the dominant direction of the wall-like
  /// normals modulo 90 degrees), "centroids" (the principal horizontal axis of
  /// the face centroids), "axis" (neither says: the file axis least aligned
  /// with up, projected), "file" (the file's axes, not computed).
  std::string reference = "file";
  /// Mean resultant length of the wall-like normals' azimuths times 4 (1: a
  /// perfect Manhattan scene, 0: no dominant direction).
  double wall_alignment = 0.0;

  /// Coordinates of a point or direction in the frame.
  Eigen::Vector3d to_frame(const Eigen::Vector3d& p) const { return {p.dot(e1), p.dot(e2), p.dot(up)}; }
};

/// The frame of a scene for the up direction `up`. e1 is the dominant
/// horizontal direction of the wall-like normals (|n . up| < 0.5, weighted by
/// area) folded modulo 90 degrees: their azimuths in any horizontal basis are
/// multiplied by 4 and averaged as unit vectors, so the four walls of a block
/// (or of a street) vote for one direction, and the result rotates with the
/// scene. It is preferred to the principal axis of the centroids because it
/// aligns the lattice and the azimuth bins with the walls themselves (a square
/// courtyard has no principal axis but clear walls). When the walls do not
/// agree (resultant below 0.05) e1 is the principal horizontal axis of the
/// centroids, and when that is not defined either (eigenvalues within 5%) the
/// file axis least aligned with up, projected: deterministic, but then not
/// invariant. Of the candidates (four for walls, two for centroids), e1 is the
/// one along which the centroids spread most, on the side of positive
/// skewness; the local prior's centred lattice and an azimuth bin count
/// divisible by 4 make the labels independent of that choice anyway.
/// Sums are taken over fixed blocks in a fixed order: the result does not
/// depend on the number of threads. One pass over the normals and two over the
/// centroids.
/// \param normals face normals (zero = undefined, skipped)
/// \param centroids face centroids (same size)
/// \param areas face areas, or empty (every face weighs 1)
/// \param up any non-zero finite direction (+Z if not)
Scene_frame scene_frame(const std::vector<Eigen::Vector3d>& normals, const std::vector<Eigen::Vector3d>& centroids,
                        const std::vector<double>& areas, const Eigen::Vector3d& up);

} // namespace sml

#endif // SML_PRIORS_SCENE_FRAME_H
