# CLI tests of `ropetrace pixel`: help and exit codes, and the pixel's values against the EXR
# `ropetrace render` writes (bit for bit, at indirect scale 1 and 2, builtin:cornell and a glTF
# scene with a non-identity instance transform), the step log against the statistics, --sample.
if(TARGET ropetrace AND TARGET rt_backend_cpu)
  set(RT_PIXEL_EXE $<TARGET_FILE:ropetrace>)
  set(RT_PIXEL_EXPECT sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh)
  add_test(NAME pixel_cli_help COMMAND ${RT_PIXEL_EXE} pixel --help)
  add_test(NAME pixel_cli_outside COMMAND ${RT_PIXEL_EXPECT} 2 ${RT_PIXEL_EXE} pixel builtin:cornell --size 32x24 --pixel 32,0)
  add_test(NAME pixel_cli_outside_y COMMAND ${RT_PIXEL_EXPECT} 2 ${RT_PIXEL_EXE} pixel builtin:cornell --size 32x24 --pixel 0,24)
  add_test(NAME pixel_cli_no_pixel COMMAND ${RT_PIXEL_EXPECT} 2 ${RT_PIXEL_EXE} pixel builtin:cornell)
  add_test(NAME pixel_cli_bad_pixel COMMAND ${RT_PIXEL_EXPECT} 2 ${RT_PIXEL_EXE} pixel builtin:cornell --pixel 3)
  add_test(NAME pixel_cli_bad_sample COMMAND ${RT_PIXEL_EXPECT} 2 ${RT_PIXEL_EXE} pixel builtin:cornell --spp 4 --pixel 1,1 --sample 4)
  find_program(RT_PYTHON3_PIXEL NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(RT_PYTHON3_PIXEL AND RT_WITH_EXR)
    foreach(check exact steps)
      add_test(NAME pixel_cli_${check}
               COMMAND ${RT_PYTHON3_PIXEL} ${CMAKE_CURRENT_SOURCE_DIR}/pixel_check.py ${check}
                       ${RT_PIXEL_EXE} ${CMAKE_BINARY_DIR}/pixel_cli_${check} ${RT_SHARED_DIR})
      set_tests_properties(pixel_cli_${check} PROPERTIES TIMEOUT 60)
    endforeach()
  endif()
endif()
# --from F.exr: the render options from the EXR header (tests/pixel_from.sh)
if(TARGET ropetrace AND RT_WITH_EXR)
  add_test(NAME pixel_cli_from COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/pixel_from.sh $<TARGET_FILE:ropetrace>
           ${RT_SHARED_DIR} ${CMAKE_BINARY_DIR}/pixel_cli_from)
  set_tests_properties(pixel_cli_from PROPERTIES TIMEOUT 60)
  add_test(NAME pixel_cli_from_missing COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2 $<TARGET_FILE:ropetrace>
           pixel --from ${CMAKE_BINARY_DIR}/no_such_file.exr --pixel 1,1)
endif()
