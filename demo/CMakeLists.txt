# The sml program (one file per subcommand) and the short examples.
# SPDX-License-Identifier: GPL-3.0-or-later
find_package(CLI11 REQUIRED)

file(GLOB _sml_commands CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sml/*.cpp)
add_executable(sml_program ${_sml_commands})
set_target_properties(sml_program PROPERTIES OUTPUT_NAME sml)
target_link_libraries(sml_program PRIVATE sml::sml CLI11::CLI11)
target_compile_definitions(sml_program PRIVATE SML_VERSION="${PROJECT_VERSION}")
sml_precompiled_headers(sml_program program)
install(TARGETS sml_program RUNTIME DESTINATION bin)

file(GLOB _examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/examples/*.cpp)
foreach(_src ${_examples})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE sml::sml)
  sml_precompiled_headers(${_name} program)
endforeach()
