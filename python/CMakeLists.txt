# The Python module `sml` (pybind11): python/sml is the package, its compiled
# part sml._sml is built from python/src. In the build tree the package is
# BUILD/python/sml (PYTHONPATH=BUILD/python); `cmake --install` puts it in
# the interpreter's site directory under the prefix (SML_PYTHON_INSTALL_DIR).
# SPDX-License-Identifier: GPL-3.0-or-later

pybind11_add_module(sml_python MODULE NO_EXTRAS
  src/module.cpp
  src/convert.cpp
  # report.json's layout, shared with the sml program (no copy of it here).
  ${PROJECT_SOURCE_DIR}/demo/sml/report_json.cpp
  # --max-memory's estimate, the program's.
  ${PROJECT_SOURCE_DIR}/demo/sml/memory_estimate.cpp
  # --overlays' pictures, the program's.
  ${PROJECT_SOURCE_DIR}/demo/sml/view_overlays.cpp
  ${PROJECT_SOURCE_DIR}/demo/sml/progress.cpp)
set_target_properties(sml_python PROPERTIES
  OUTPUT_NAME _sml
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/sml)
target_link_libraries(sml_python PRIVATE sml::sml)
# src/ for io/mesh_soup.h (the mesh read_scene builds from a soup), demo/sml for
# the program's words of the options and report.json.
target_include_directories(sml_python PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/demo/sml)
target_compile_options(sml_python PRIVATE -Wall -Wextra)

# The pure-Python part, copied beside the extension so the build tree is a package.
set(_sml_py_files __init__.py __init__.pyi py.typed)
foreach(_f ${_sml_py_files})
  add_custom_command(TARGET sml_python POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/sml/${_f}
            ${CMAKE_CURRENT_BINARY_DIR}/sml/${_f}
    VERBATIM)
endforeach()

# Where `cmake --install` puts the package, relative to CMAKE_INSTALL_PREFIX: the
# interpreter's platlib under a prefix (Debian: lib/python3.11/dist-packages,
# on its sys.path for the default prefix /usr/local).
if(NOT SML_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python3_EXECUTABLE} -c
      "import sysconfig; p = sysconfig.get_path('platlib', vars={'platbase': '@P@', 'base': '@P@'}); print(p.replace('@P@/local/', '', 1) if p.startswith('@P@/local/') else p.replace('@P@/', '', 1))"
    OUTPUT_VARIABLE _sml_site OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _sml_site_rc)
  if(NOT _sml_site_rc EQUAL 0 OR _sml_site STREQUAL "" OR IS_ABSOLUTE "${_sml_site}")
    set(_sml_site lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
  endif()
  set(SML_PYTHON_INSTALL_DIR ${_sml_site} CACHE STRING
      "Where cmake --install puts the Python package sml, relative to CMAKE_INSTALL_PREFIX (or absolute)")
endif()
message(STATUS "sml Python module: ${Python3_EXECUTABLE}, installed into <prefix>/${SML_PYTHON_INSTALL_DIR}")
install(TARGETS sml_python LIBRARY DESTINATION ${SML_PYTHON_INSTALL_DIR}/sml COMPONENT python)
install(FILES sml/__init__.py sml/__init__.pyi sml/py.typed DESTINATION ${SML_PYTHON_INSTALL_DIR}/sml COMPONENT python)
