# SPDX-License-Identifier: GPL-3.0-or-later
# Standalone project for tools/real_scene/points_to_mesh (not part of sml's build):
#   cmake -S tools/real_scene -B /tmp/sml_real_scene_build -DCMAKE_BUILD_TYPE=Release
#   cmake --build /tmp/sml_real_scene_build   (points_to_mesh and points_to_soup)
cmake_minimum_required(VERSION 3.16)
project(sml_real_scene_tools LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(CGAL 5.5 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
include(CGAL_Eigen3_support)

add_executable(points_to_mesh points_to_mesh.cpp)
target_link_libraries(points_to_mesh PRIVATE CGAL::CGAL CGAL::Eigen3_support)
target_compile_options(points_to_mesh PRIVATE -Wall -Wextra)

# points_to_soup: CGAL's scale-space reconstruction, its soup kept as is (non-manifold test meshes)
add_executable(points_to_soup points_to_soup.cpp)
target_link_libraries(points_to_soup PRIVATE CGAL::CGAL)
target_compile_options(points_to_soup PRIVATE -Wall -Wextra)
