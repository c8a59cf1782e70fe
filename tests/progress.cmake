# The progress bar (issue 13 item 6): drawn on a terminal (a pseudo-terminal from util-linux
# script(1)), never through a pipe or with --quiet, on both backends; the image does not depend
# on it. Exit 77 (skipped) where script(1) is missing.
if(TARGET ropetrace)
  find_program(RT_PYTHON3_PROGRESS NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(RT_PYTHON3_PROGRESS)
    add_test(NAME progress_cpu COMMAND ${RT_PYTHON3_PROGRESS} ${CMAKE_CURRENT_SOURCE_DIR}/progress_check.py
             $<TARGET_FILE:ropetrace> cpu)
    set_tests_properties(progress_cpu PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
    if(TARGET rt_backend_gl)
      add_test(NAME progress_gl COMMAND ${RT_PYTHON3_PROGRESS} ${CMAKE_CURRENT_SOURCE_DIR}/progress_check.py
               $<TARGET_FILE:ropetrace> gl)
      set_tests_properties(progress_gl PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300
                           ENVIRONMENT "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true")
    endif()
  endif()
endif()
