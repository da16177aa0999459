# Precompiled headers. Nearly every file of sml includes CGAL's kernel and
# Surface_mesh (through sml/mesh.h) and Eigen; parsing them is about 10 s of the
# 14 s that a small file such as src/io/classes_io.cpp takes to compile (GCC 12,
# -O3), in every one of the ~150 files, twice per CI run (the Release and the
# sanitizer builds). They are parsed once per kind of target instead:
#   - the libraries (-fPIC): sml_core precompiles them, the other stages reuse it;
#   - the programs (-fPIE): the sml program, the examples, the benchmarks reuse
#     the precompiled headers of sml_pch_programs (one empty main, never installed);
#   - the tests (-fPIE, GoogleTest too): they reuse those of sml_pch_tests.
# GCC only uses a precompiled header made with the same code-generation flags,
# hence three; -Winvalid-pch says so should one ever be skipped. Only
# third-party headers are listed (they never change while one develops), so a
# change to a header of sml rebuilds what it did before and no more. The Python
# module (-fvisibility=hidden) and the fuzzers compile without them.
# SML_PRECOMPILED_HEADERS=OFF turns them off (e.g. for a compiler that lacks them).
# SPDX-License-Identifier: GPL-3.0-or-later
option(SML_PRECOMPILED_HEADERS "Precompile the heavy third-party headers (CGAL, Eigen, OpenCV core, JSON, TBB)" ON)

set(SML_PCH_HEADERS
  <CGAL/Exact_predicates_inexact_constructions_kernel.h>
  <CGAL/Surface_mesh.h>
  <Eigen/Core>
  <Eigen/Geometry>
  <opencv2/core.hpp>
  <nlohmann/json.hpp>
  <tbb/blocked_range.h>
  <tbb/parallel_for.h>
  <algorithm> <array> <cstdint> <filesystem> <fstream> <functional> <map> <memory> <optional> <sstream>
  <string> <vector>)

if(SML_PRECOMPILED_HEADERS)
  # ccache caches compiles that use a precompiled header only with these sloppiness settings.
  if(CMAKE_CXX_COMPILER_LAUNCHER MATCHES "ccache")
    set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env
        "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime" ${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  set(_sml_pch_dir ${PROJECT_BINARY_DIR}/sml_pch)
  file(WRITE ${_sml_pch_dir}/empty_main.cpp "int main() { return 0; }\n")
endif()

# sml_precompiled_headers(TARGET KIND): KIND is library, program or test.
function(sml_precompiled_headers target kind)
  if(NOT SML_PRECOMPILED_HEADERS)
    return()
  endif()
  target_compile_options(${target} PRIVATE -Winvalid-pch)
  if(kind STREQUAL "library")
    if(target STREQUAL "sml_core")
      target_precompile_headers(sml_core PRIVATE ${SML_PCH_HEADERS})
    else()
      target_precompile_headers(${target} REUSE_FROM sml_core)
      add_dependencies(${target} sml_core)  # the Makefile generator does not order them by itself
    endif()
    return()
  endif()
  set(_host sml_pch_${kind}s)
  if(NOT TARGET ${_host})
    add_executable(${_host} EXCLUDE_FROM_ALL ${PROJECT_BINARY_DIR}/sml_pch/empty_main.cpp)
    target_link_libraries(${_host} PRIVATE sml_deps)
    target_compile_options(${_host} PRIVATE -Winvalid-pch)
    if(kind STREQUAL "test")
      target_link_libraries(${_host} PRIVATE GTest::gtest)
      target_precompile_headers(${_host} PRIVATE ${SML_PCH_HEADERS} <gtest/gtest.h>)
    else()
      target_precompile_headers(${_host} PRIVATE ${SML_PCH_HEADERS})
    endif()
  endif()
  target_precompile_headers(${target} REUSE_FROM ${_host})
  add_dependencies(${target} ${_host})  # the Makefile generator does not order them by itself
endfunction()
