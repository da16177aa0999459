// SPDX-License-Identifier: GPL-3.0-or-later
// The prior registry is the one list of priors: the built-in entries are
// there with the paper's weights, the manual's table and `sml label --help`
// name every one, and the Prior handle converts from the old enum.
#include "sml_program_runner.h"

#include <sml/priors/prior_registry.h>

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <unistd.h>

// The file's own namespace: its helpers cannot collide with another test file's in a unity batch.
namespace sml_prior_registry_test {

namespace {

TEST(Prior_registry, the_built_in_priors_are_registered_with_the_paper_weights)
{
  std::vector<std::string> names;
  for (const sml::Prior_entry* e : sml::registered_priors()) names.push_back(e->name);
  ASSERT_GE(names.size(), 5u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 5),
            (std::vector<std::string>{"local", "none", "gravity", "global", "robust"}));
  const auto weights = [](const char* name) { return sml::default_energy_weights(sml::Prior(name)); };
  EXPECT_EQ(weights("local").mu1, 0.2);
  EXPECT_EQ(weights("gravity").mu1, 0.4);
  EXPECT_EQ(weights("gravity").mu2, 1.0);
  EXPECT_EQ(weights("global").mu2, 0.4);
  EXPECT_EQ(weights("global").mu3, 0.4);
  for (sml::Prior_kind k : {sml::Prior_kind::local, sml::Prior_kind::none, sml::Prior_kind::gravity,
                            sml::Prior_kind::global, sml::Prior_kind::robust}) {
    const sml::Prior p = k;
    EXPECT_EQ(p.name(), sml::prior_name(k));
    EXPECT_TRUE(p == k);
    EXPECT_EQ(sml::default_energy_weights(k).mu1, p.entry().default_weights.mu1);
  }
  EXPECT_EQ(sml::Labeling_options().prior.name(), "local");
  EXPECT_FALSE(sml::find_prior("none")->costs);
  EXPECT_TRUE(sml::find_prior("local")->needs_coarse(sml::Labeling_options()));
  sml::Labeling_options oracle;
  oracle.histograms_from = sml::Histogram_source::ground_truth;
  EXPECT_FALSE(sml::find_prior("local")->needs_coarse(oracle));
  EXPECT_THROW(sml::Prior("nope").entry(), std::invalid_argument);
  EXPECT_THROW(sml::register_prior(sml::Prior_entry{}), std::invalid_argument);
}

TEST(Prior_registry, the_manual_and_the_program_help_list_every_registered_prior)
{
  std::ifstream in(std::filesystem::path(SML_SOURCE_DIR) / "doc" / "manual.md");
  std::stringstream manual;
  manual << in.rdbuf();
  const std::filesystem::path scratch =
    std::filesystem::path(SML_BINARY_DIR) / "test_pipeline_scratch" / ("registry." + std::to_string(::getpid()));
  std::filesystem::create_directories(scratch);
  const sml_test::Run_result help = sml_test::run_sml("label --help", scratch);
  EXPECT_EQ(help.exit_code, 0) << help.output;
  for (const sml::Prior_entry* e : sml::registered_priors()) {
    // extension_points_test.cpp registers a toy prior when run in this process.
    if (e->description.find("(a test prior)") != std::string::npos) continue;
    EXPECT_NE(manual.str().find("| `" + e->name + "` |"), std::string::npos)
      << "doc/manual.md has no row for the prior " << e->name;
    EXPECT_NE(help.output.find(e->name + ": " + e->description.substr(0, 30)), std::string::npos)
      << "sml label --help does not describe " << e->name << ":\n" << help.output;
  }
  std::filesystem::remove_all(scratch);
}

} // namespace

} // namespace sml_prior_registry_test
