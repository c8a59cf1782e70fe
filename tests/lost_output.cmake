# No lost output (issue 5): a long `ropetrace depth` writing over an existing image is killed
# with SIGKILL part-way; the earlier image must be intact and the next run must work. Switch the
# command to `render` in tests/lost_output.py once the renderer is in main.
if(TARGET ropetrace AND RT_WITH_OIIO)
  find_program(RT_PYTHON3_LOST NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(RT_PYTHON3_LOST)
    add_test(NAME lost_output_depth_sigkill COMMAND ${RT_PYTHON3_LOST} ${CMAKE_CURRENT_SOURCE_DIR}/lost_output.py
             $<TARGET_FILE:ropetrace> ${CMAKE_BINARY_DIR}/lost_output)
    set_tests_properties(lost_output_depth_sigkill PROPERTIES TIMEOUT 120)
  endif()
endif()
