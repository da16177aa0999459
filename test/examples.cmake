# The example programs of demo/examples run as CTest tests (they must exit 0).
# SPDX-License-Identifier: GPL-3.0-or-later
if(TARGET label_mesh_in_memory)
  # A street synthesized in memory, labeled through a face property map.
  add_test(NAME example_label_mesh_in_memory COMMAND label_mesh_in_memory)
  # The same on a scene folder given on the command line (the committed tiny scene).
  add_test(NAME example_label_mesh_in_memory_scene_folder
           COMMAND label_mesh_in_memory ${SML_TEST_DATA_DIR}/tiny_scene)
  set_tests_properties(example_label_mesh_in_memory example_label_mesh_in_memory_scene_folder
                       PROPERTIES LABELS examples TIMEOUT 120)
endif()
if(TARGET solve_custom_mrf)
  add_test(NAME example_solve_custom_mrf COMMAND solve_custom_mrf)
  set_tests_properties(example_solve_custom_mrf PROPERTIES LABELS examples TIMEOUT 60)
endif()
# The CGAL-API examples (Polyhedron_3, Surface_mesh) on the committed tiny scene.
foreach(_example label_polyhedron label_surface_mesh)
  if(TARGET ${_example})
    add_test(NAME example_${_example} COMMAND ${_example} ${SML_TEST_DATA_DIR}/tiny_scene)
    set_tests_properties(example_${_example} PROPERTIES LABELS examples TIMEOUT 120)
  endif()
endforeach()
