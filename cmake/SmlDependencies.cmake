# Third-party dependencies, all from Debian 12 packages (see README).
# SPDX-License-Identifier: GPL-3.0-or-later
find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED COMPONENTS graph)
# dnn: the segmentation stage only (sml_segmentation links it; Debian's
# libopencv-dev depends on libopencv-dnn-dev).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
# tinygltf (Debian libtinygltf-dev): the header only; sml_io compiles its
# implementation itself (src/io/tinygltf_implementation.cpp, without stb_image),
# so neither Debian's libtinygltf.so nor its CMake target is needed.
find_path(SML_TINYGLTF_INCLUDE_DIR tiny_gltf.h)
if(NOT SML_TINYGLTF_INCLUDE_DIR)
  message(FATAL_ERROR "tiny_gltf.h not found (Debian: libtinygltf-dev; cmake/install_dependencies.sh)")
endif()
# zstd (Debian libzstd-dev): the compressed entries of the visibility cache
# (src/visibility/visibility_cache.cpp), linked by sml_visibility.
find_path(SML_ZSTD_INCLUDE_DIR zstd.h)
find_library(SML_ZSTD_LIBRARY zstd)
if(NOT SML_ZSTD_INCLUDE_DIR OR NOT SML_ZSTD_LIBRARY)
  message(FATAL_ERROR "zstd not found (Debian: libzstd-dev; cmake/install_dependencies.sh)")
endif()

add_library(sml_deps INTERFACE)
target_link_libraries(sml_deps INTERFACE CGAL::CGAL Eigen3::Eigen Boost::graph
  opencv_core opencv_imgproc opencv_imgcodecs TBB::tbb nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(sml_deps INTERFACE ${OpenCV_INCLUDE_DIRS})
# CGAL's own TBB switch (parallel tags in CGAL algorithms).
target_compile_definitions(sml_deps INTERFACE CGAL_LINKED_WITH_TBB)
