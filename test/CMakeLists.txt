# One GoogleTest executable per pipeline stage: test/NAME/*.cpp -> test_NAME.
# SPDX-License-Identifier: GPL-3.0-or-later
find_package(GTest REQUIRED)
include(GoogleTest)

set(SML_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
foreach(stage core io visibility data_term priors mrf evaluation synth pipeline segmentation ecosystem robustness)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/*.cpp)
  if(_tests)
    add_executable(test_${stage} ${_tests})
    # A stage's tests link that stage only (plus the synthesizer, which makes
    # their data), so one stage under construction does not break the others.
    set(_libs sml_${stage})
    if(NOT stage STREQUAL "core" AND NOT stage STREQUAL "io" AND NOT stage STREQUAL "visibility"
       AND NOT stage STREQUAL "mrf" AND NOT stage STREQUAL "priors")
      list(APPEND _libs sml_synth)
    endif()
    if(stage STREQUAL "pipeline" OR stage STREQUAL "ecosystem"
       OR stage STREQUAL "robustness" OR stage STREQUAL "segmentation")
      set(_libs sml)
    endif()
    target_link_libraries(test_${stage} PRIVATE ${_libs} GTest::gtest GTest::gtest_main)
    target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    sml_precompiled_headers(test_${stage} test)
    target_compile_definitions(test_${stage} PRIVATE
      SML_TEST_DATA_DIR="${SML_TEST_DATA_DIR}"
      SML_BINARY_DIR="${PROJECT_BINARY_DIR}"
      SML_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 120
      PROPERTIES LABELS ${stage})
  endif()
endforeach()

# The robustness and program tests run the real sml program.
foreach(_t test_robustness test_pipeline test_segmentation test_ecosystem)
  if(TARGET ${_t} AND TARGET sml_program)
    add_dependencies(${_t} sml_program)
  endif()
endforeach()

# The MPI engine (test/distributed): the program run through mpirun; only with SML_MPI.
if(SML_MPI)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/distributed/*.cpp)
  add_executable(test_distributed ${_tests})
  target_link_libraries(test_distributed PRIVATE sml GTest::gtest GTest::gtest_main)
  target_include_directories(test_distributed PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_distributed PRIVATE
    SML_TEST_DATA_DIR="${SML_TEST_DATA_DIR}" SML_BINARY_DIR="${PROJECT_BINARY_DIR}"
    SML_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  if(TARGET sml_program)
    add_dependencies(test_distributed sml_program)
  endif()
  gtest_discover_tests(test_distributed DISCOVERY_TIMEOUT 120 PROPERTIES LABELS distributed)
endif()

# The examples of demo/examples, run as tests.
include(${CMAKE_CURRENT_SOURCE_DIR}/examples.cmake)

# libFuzzer targets (clang only, opt-in).
option(SML_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(SML_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  add_subdirectory(fuzz)
endif()

# The installed package, used by a separate project (test/consumer).
add_test(NAME consumer_of_installed_package
  COMMAND ${CMAKE_COMMAND} -DSML_BINARY_DIR=${PROJECT_BINARY_DIR} -DSML_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${PROJECT_BINARY_DIR}/consumer_test -DSCENE=${SML_TEST_DATA_DIR}/tiny_scene
          # The consumer is built as this build is (a sanitizer build installs
          # instrumented libraries, which need the same flags to link).
          "-DCONSUMER_CXX_COMPILER=${CMAKE_CXX_COMPILER}" "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
          "-DCONSUMER_LINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
set_tests_properties(consumer_of_installed_package PROPERTIES LABELS consumer TIMEOUT 600)

# Benchmarks (Release programs that print numbers; a small run of each is a CTest smoke test).
add_subdirectory(bench)
