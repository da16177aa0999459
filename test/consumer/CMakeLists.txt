# A project that uses the installed sml package, as a user's would.
# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.16)
project(sml_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(sml 0.1 CONFIG REQUIRED)
add_executable(sml_consumer main.cpp)
target_link_libraries(sml_consumer PRIVATE sml::sml)
