# libFuzzer targets (clang, -DSML_FUZZ=ON). Configure the whole build with
# CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined" so that the
# libraries under test are instrumented; the targets link libFuzzer's main.
# SPDX-License-Identifier: GPL-3.0-or-later
foreach(target colmap_text colmap_binary npy classes mesh)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE sml_io)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
# Invariance of the visibility stage to unused vertices (issue 16): links the visibility library.
add_executable(fuzz_unused_vertices fuzz_unused_vertices.cpp)
target_link_libraries(fuzz_unused_vertices PRIVATE sml_visibility)
target_compile_options(fuzz_unused_vertices PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(fuzz_unused_vertices PRIVATE -fsanitize=fuzzer,address,undefined)
