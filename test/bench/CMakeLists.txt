# Benchmarks (not tests): built with the project (Release by default), each
# also registered as a small smoke run so that it cannot rot.
# SPDX-License-Identifier: GPL-3.0-or-later
find_package(CLI11 REQUIRED)

# bench_alpha_expansion --faces N: our alpha-expansion against
# CGAL::alpha_expansion_graphcut (Boost adjacency-list and MaxFlow backends) on
# a mesh-dual MRF. The MaxFlow backend is GPL code of CGAL's segmentation
# package, used here as a reference only, never in the library.
# The sanitizer job leaves it out (-DSML_BENCH_SOLVER=OFF): it runs no test there.
option(SML_BENCH_SOLVER "Build the solver's timing program bench_alpha_expansion" ON)
if(SML_BENCH_SOLVER)
  add_executable(bench_alpha_expansion bench_alpha_expansion.cpp)
  target_link_libraries(bench_alpha_expansion PRIVATE sml_mrf CLI11::CLI11)
  sml_precompiled_headers(bench_alpha_expansion program)
  target_include_directories(bench_alpha_expansion PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  add_test(NAME bench_alpha_expansion_20k COMMAND bench_alpha_expansion --faces 20000)
  set_tests_properties(bench_alpha_expansion_20k PROPERTIES LABELS bench)
endif()

# bench_seam_agreement --scene S --reference REF/labels.txt A/labels.txt ...: label
# agreement with a reference run by face count and area, binned by the distance
# to the tile seams (issue 15, tools/scale_out/bench_seam_agreement.py). It needs
# a scene and labeled runs of it, so it has no smoke run in ctest.
add_executable(bench_seam_agreement bench_seam_agreement.cpp)
target_link_libraries(bench_seam_agreement PRIVATE sml CLI11::CLI11)
sml_precompiled_headers(bench_seam_agreement program)

# bench_render_views --scene S: every view rendered looking at every face and
# skipping the blocks of faces outside its frustum (the same buffers, checked;
# the seconds of each). It needs a scene, so it has no smoke run in ctest.
add_executable(bench_render_views bench_render_views.cpp)
target_link_libraries(bench_render_views PRIVATE sml CLI11::CLI11)
sml_precompiled_headers(bench_render_views program)

# sml bench: the label pipeline stage by stage on synthesized street scenes
# (doc/performance.md); the smoke run uses three tiny sizes so that the ratios,
# the scaling fit, the solver comparison and the `sml label` cross-check all run.
if(TARGET sml_program)
  add_test(NAME sml_bench_smoke
    COMMAND sml_program --quiet bench --faces 5000,10000,20000 --views 2 --width 320 --height 240
            --threads-list 1,2 --verify --cache ${CMAKE_CURRENT_BINARY_DIR}/sml-bench-cache
            --json ${CMAKE_CURRENT_BINARY_DIR}/sml-bench-smoke.json)
  set_tests_properties(sml_bench_smoke PROPERTIES LABELS bench TIMEOUT 600)
  # The segmentation bench on the real regression scene (the faster ESPNet): one photo per configuration
  # (two threads: a network per thread, one shared, float32 scores), then one
  # `sml label --images` run (the bench fails when a run fails).
  add_test(NAME sml_bench_segmentation_smoke
    COMMAND sml_program --quiet bench --segmentation-scene ${PROJECT_SOURCE_DIR}/test/data/real_fountain
            --segmentation-model espnet_cityscapes --segmentation-photos 1 --threads-list 2 --cache ${CMAKE_CURRENT_BINARY_DIR}/sml-bench-cache
            --json ${CMAKE_CURRENT_BINARY_DIR}/sml-bench-segmentation-smoke.json)
  set_tests_properties(sml_bench_segmentation_smoke PROPERTIES LABELS "bench;segmentation" TIMEOUT 600)
endif()
