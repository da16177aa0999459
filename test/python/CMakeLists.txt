# The Python module's tests: pytest under CTest (label python), against the
# module of this build tree and the sml program built beside it.
# SPDX-License-Identifier: GPL-3.0-or-later
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest"
                RESULT_VARIABLE _sml_pytest_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT _sml_pytest_rc EQUAL 0)
  message(WARNING "pytest is missing for ${Python3_EXECUTABLE} (Debian: python3-pytest): "
                  "the test python_module will fail until it is installed")
endif()
add_test(NAME python_module
  COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set(_sml_py_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "SML_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/test/data"
    "SML_BINARY_DIR=${PROJECT_BINARY_DIR}" "SML_PYTHON_INSTALL_DIR=${SML_PYTHON_INSTALL_DIR}"
    "SML_CMAKE=${CMAKE_COMMAND}" "PYTHONDONTWRITEBYTECODE=1")
if(TARGET sml_program)
  # The identity tests compare with the program (skipped without it).
  list(APPEND _sml_py_env "SML_PROGRAM=$<TARGET_FILE:sml_program>")
endif()
set_tests_properties(python_module PROPERTIES LABELS python TIMEOUT 300 ENVIRONMENT "${_sml_py_env}")
