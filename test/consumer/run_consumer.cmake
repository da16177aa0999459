# CTest driver: install sml (libraries and headers) into a fresh prefix, then
# configure, build and run test/consumer against it.
#   cmake -DSML_BINARY_DIR=... -DSML_SOURCE_DIR=... -DWORK_DIR=... -DSCENE=...
#         [-DCONSUMER_CXX_COMPILER=... -DCONSUMER_CXX_FLAGS=... -DCONSUMER_LINKER_FLAGS=...] -P run_consumer.cmake
# SPDX-License-Identifier: GPL-3.0-or-later
file(REMOVE_RECURSE ${WORK_DIR})
set(_prefix ${WORK_DIR}/prefix)
foreach(_step
    "${CMAKE_COMMAND};--install;${SML_BINARY_DIR};--prefix;${_prefix};--component;sml_dev"
    "${CMAKE_COMMAND};-S;${SML_SOURCE_DIR}/test/consumer;-B;${WORK_DIR}/build;-DCMAKE_BUILD_TYPE=Release;-DCMAKE_PREFIX_PATH=${_prefix};-DCMAKE_CXX_COMPILER=${CONSUMER_CXX_COMPILER};-DCMAKE_CXX_FLAGS=${CONSUMER_CXX_FLAGS};-DCMAKE_EXE_LINKER_FLAGS=${CONSUMER_LINKER_FLAGS}"
    "${CMAKE_COMMAND};--build;${WORK_DIR}/build;-j1"
    "${WORK_DIR}/build/sml_consumer;${SCENE}")
  execute_process(COMMAND ${_step} RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "consumer test: step failed (${_rc}): ${_step}")
  endif()
endforeach()
