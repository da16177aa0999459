# sml_add_module(NAME DEPENDS ...): one static library per pipeline stage, built
# from src/NAME/*.cpp, with the public headers under include/sml.
# SPDX-License-Identifier: GPL-3.0-or-later
function(sml_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPENDS" ${ARGN})
  file(GLOB _sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(_sources)
    add_library(sml_${name} STATIC ${_sources})
    target_include_directories(sml_${name} PUBLIC
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:include>
      PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(sml_${name} PUBLIC ${ARG_DEPENDS})
    target_compile_options(sml_${name} PRIVATE -Wall -Wextra)
    sml_precompiled_headers(sml_${name} library)
  else()
    add_library(sml_${name} INTERFACE)
    target_include_directories(sml_${name} INTERFACE
      $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:include>)
    target_link_libraries(sml_${name} INTERFACE ${ARG_DEPENDS})
  endif()
endfunction()
