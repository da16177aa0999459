# sml -- semantic mesh labeling (Romanoni & Matteucci, 3DV 2018)
# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.16)
project(sml VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(SML_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SML_BUILD_DEMO "Build the sml program and the examples" ON)
# Unity builds: each target's sources compiled in batches of 8, so CGAL's and
# Eigen's templates are instantiated and compiled once per batch instead of
# once per file (doc/bad_input.md, "Build time": -36% CPU for sml_io's 26
# files, -58% for test_io's 7). A batch recompiles as a whole when one of its
# files changes: for edit-compile cycles, -DSML_UNITY_BUILD=OFF.
option(SML_UNITY_BUILD "Compile each target's sources in batches (faster full builds)" ON)
if(SML_UNITY_BUILD AND NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
endif()

find_program(SML_CCACHE ccache)
if(SML_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SML_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SmlDependencies)
include(SmlModules)
include(SmlPrecompiledHeaders)
include(GNUInstallDirs)

# The pipeline, one library per stage (scene input -> visibility -> data term
# -> priors -> MRF solve -> output/evaluation); sml::sml gathers them all.
sml_add_module(core        DEPENDS sml_deps)
# The processes of one labeling (include/sml/internal/process_group.h): serial,
# or MPI when the program is started by mpirun (doc/scale_out.md, "MPI").
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  option(SML_MPI "Build the MPI engine (mpirun -np P sml label ...)" ON)
else()
  option(SML_MPI "Build the MPI engine (mpirun -np P sml label ...)" OFF)
  if(SML_MPI)
    message(FATAL_ERROR "SML_MPI is ON but no MPI was found (Debian: openmpi-bin libopenmpi-dev)")
  endif()
  message(STATUS "MPI engine off: no MPI found (Debian: openmpi-bin libopenmpi-dev)")
endif()
sml_add_module(distributed DEPENDS sml_core)
if(SML_MPI)
  # Plain paths, not MPI::MPI_CXX: the installed package then needs no find_dependency(MPI).
  target_compile_definitions(sml_distributed PRIVATE SML_WITH_MPI)
  target_include_directories(sml_distributed SYSTEM PRIVATE ${MPI_CXX_INCLUDE_DIRS})
  target_compile_options(sml_distributed PRIVATE ${MPI_CXX_COMPILE_OPTIONS})
  target_link_libraries(sml_distributed PRIVATE ${MPI_CXX_LIBRARIES})
endif()
sml_add_module(io          DEPENDS sml_core)
target_include_directories(sml_io PRIVATE ${SML_TINYGLTF_INCLUDE_DIR})  # labeled.glb (gltf_writer.cpp)
# tinygltf's implementation must be compiled alone: in a batch after a file that
# included tinygltf.h, its include guard would drop the implementation.
set_source_files_properties(src/io/tinygltf_implementation.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
sml_add_module(visibility  DEPENDS sml_core)
target_link_libraries(sml_visibility PRIVATE ${SML_ZSTD_LIBRARY})  # the visibility cache's entries (visibility_cache.cpp)
sml_add_module(data_term   DEPENDS sml_io sml_visibility sml_distributed)
sml_add_module(priors      DEPENDS sml_core)
sml_add_module(mrf         DEPENDS sml_core sml_distributed)
sml_add_module(evaluation  DEPENDS sml_io sml_visibility)
sml_add_module(synth       DEPENDS sml_io sml_visibility)
sml_add_module(pipeline    DEPENDS sml_data_term sml_priors sml_mrf sml_evaluation)
# Scores from the photos by a segmentation network (OpenCV DNN), a likelihood source of the data term.
sml_add_module(segmentation DEPENDS sml_data_term)
target_link_libraries(sml_segmentation PRIVATE opencv_dnn)
# Models named on the command line (`--segmentation-model espnet_cityscapes`)
# are looked for where they are installed, then in the source tree (a program
# run from its build tree).
target_compile_definitions(sml_segmentation PRIVATE
  SML_MODELS_INSTALL_DIR="${CMAKE_INSTALL_FULL_DATADIR}/sml/models"
  SML_MODELS_SOURCE_DIR="${PROJECT_SOURCE_DIR}/models")

add_library(sml INTERFACE)
target_link_libraries(sml INTERFACE sml_core sml_distributed sml_io sml_visibility sml_data_term
  sml_priors sml_mrf sml_evaluation sml_synth sml_pipeline sml_segmentation)
add_library(sml::sml ALIAS sml)

# The installed package: find_package(sml CONFIG) and target sml::sml. Only
# the libraries and headers (component sml_dev), so that a consumer needs no
# program built.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(SML_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sml)
install(TARGETS sml_deps sml_core sml_distributed sml_io sml_visibility sml_data_term sml_priors sml_mrf sml_evaluation
                sml_synth sml_pipeline sml_segmentation sml
        EXPORT smlTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT sml_dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# label_pictures.h draws into OpenCV images for the evaluation and the program
# only: no installed header holds an OpenCV type.
# The shipped segmentation model, with its licence (models/*/LICENSE).
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/sml/models)
install(DIRECTORY include/sml DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT sml_dev
        PATTERN "label_pictures.h" EXCLUDE)
install(EXPORT smlTargets NAMESPACE sml:: DESTINATION ${SML_INSTALL_CMAKEDIR} COMPONENT sml_dev)
configure_package_config_file(cmake/smlConfig.cmake.in ${PROJECT_BINARY_DIR}/smlConfig.cmake
                              INSTALL_DESTINATION ${SML_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/smlConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/smlConfig.cmake ${PROJECT_BINARY_DIR}/smlConfigVersion.cmake
        DESTINATION ${SML_INSTALL_CMAKEDIR} COMPONENT sml_dev)

# `cmake --build BUILD --target doc`: the reference from the Doxygen comments of
# the public headers, in doc/reference (when Doxygen is installed).
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(SML_DOC_OUTPUT ${PROJECT_SOURCE_DIR}/doc/reference)
  configure_file(doc/Doxyfile.in ${PROJECT_BINARY_DIR}/Doxyfile @ONLY)
  add_custom_target(doc COMMAND ${DOXYGEN_EXECUTABLE} ${PROJECT_BINARY_DIR}/Doxyfile
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} COMMENT "Doxygen reference in doc/reference" VERBATIM)
endif()

if(SML_BUILD_DEMO)
  add_subdirectory(demo)
endif()

# The Python module `import sml` (python/, doc/python.md): ON when pybind11,
# Python 3's development files and NumPy are found. On Debian the system
# interpreter (which has python3-numpy) is preferred over another python3 on PATH.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
if(Python3_FOUND AND Python3_NumPy_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
  option(SML_PYTHON "Build the Python module sml (pybind11)" ON)
else()
  option(SML_PYTHON "Build the Python module sml (pybind11)" OFF)
  if(SML_PYTHON)
    message(FATAL_ERROR "SML_PYTHON is ON but pybind11, Python 3 development files or NumPy are missing "
                        "(Debian: pybind11-dev python3-dev python3-numpy; cmake/install_dependencies.sh)")
  endif()
  message(STATUS "Python module off: pybind11, Python 3 development files or NumPy not found "
                 "(Debian: pybind11-dev python3-dev python3-numpy)")
endif()
if(SML_PYTHON)
  add_subdirectory(python)
endif()

if(SML_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
  if(SML_PYTHON)
    add_subdirectory(test/python)
  endif()
endif()
