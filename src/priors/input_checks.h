// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_PRIORS_INPUT_CHECKS_H
#define SML_PRIORS_INPUT_CHECKS_H

// Argument checks shared by the priors (not public API). They throw
// std::invalid_argument with a message naming the calling function.

#include <cstddef>
#include <vector>

namespace sml {
namespace internal {

/// `labels` has `num_faces` entries, each in [-1, num_classes), and num_classes >= 1.
void check_labels(const char* who, const std::vector<int>& labels, std::size_t num_faces, int num_classes);

/// `weights` is empty or has `num_faces` finite entries >= 0.
void check_face_weights(const char* who, const std::vector<double>& weights, std::size_t num_faces);

/// `epsilon` is in (0, 1].
void check_epsilon(const char* who, double epsilon);

} // namespace internal
} // namespace sml

#endif // SML_PRIORS_INPUT_CHECKS_H
