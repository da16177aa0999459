# Benchmarks (not tests): built with the project (Release by default), each
# also registered as a small smoke run so that it cannot rot.
# SPDX-License-Identifier: GPL-3.0-or-later
find_package(CLI11 REQUIRED)

# bench_alpha_expansion --faces N: our alpha-expansion against
# CGAL::alpha_expansion_graphcut (Boost adjacency-list and MaxFlow backends) on
# a mesh-dual MRF. The MaxFlow backend is GPL code of CGAL's segmentation
# package, used here as a reference only, never in the library.
add_executable(bench_alpha_expansion bench_alpha_expansion.cpp)
target_link_libraries(bench_alpha_expansion PRIVATE sml_mrf CLI11::CLI11)
target_include_directories(bench_alpha_expansion PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_test(NAME bench_alpha_expansion_20k COMMAND bench_alpha_expansion --faces 20000)
set_tests_properties(bench_alpha_expansion_20k PROPERTIES LABELS bench)
