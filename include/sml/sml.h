// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_SML_H
#define SML_SML_H

/// \file sml.h
/// Umbrella header: the whole public API of sml, stage by stage.

// Scene input
#include <sml/camera.h>
#include <sml/error.h>
#include <sml/io/likelihood_io.h>
#include <sml/io/scene_io.h>
#include <sml/mesh.h>
#include <sml/scene.h>
// Visibility
#include <sml/visibility.h>
// Data term
#include <sml/data_term.h>
// Priors
#include <sml/priors/global_normal_prior.h>
#include <sml/priors/gravity_prior.h>
#include <sml/priors/local_normal_prior.h>
// MRF solve
#include <sml/mrf/alpha_expansion.h>
#include <sml/mrf/mesh_potts_graph.h>
#include <sml/mrf/potts_problem.h>
// The pipeline
#include <sml/face_graph_labeling.h>
#include <sml/label_faces.h>
#include <sml/likelihood_source.h>
#include <sml/mrf/potts_solver.h>
#include <sml/priors/prior_registry.h>
#include <sml/priors/robust_normal_prior.h>
// Output and evaluation
#include <sml/atomic_file.h>
#include <sml/evaluation.h>
// Test scenes
#include <sml/synth/synthesize.h>

#endif // SML_SML_H
