# --upsample retrace and --indirect-scale 4 on the CPU (tests/upsample_check.sh: thread/tile
# independence, a change over joint-bilateral), and their bad combinations. The GL = CPU bit
# identity of the re-trace pass is gl_render_retrace (glrender.cmake).
if(TARGET ropetrace AND TARGET rt_backend_cpu AND RT_WITH_EXR)
  set(RT_UP_EXE $<TARGET_FILE:ropetrace>)
  # glossy pixels: cornell (mirror, gold) and DamagedHelmet; none in the dragon
  foreach(case builtin:cornell=1 ${RT_SHARED_DIR}/scenes/damaged_helmet/DamagedHelmet.glb=1
               ${RT_SHARED_DIR}/scenes/stanford_dragon/dragon_res4.glb=0)
    string(REGEX REPLACE "=.*" "" scene ${case})
    string(REGEX REPLACE ".*=" "" glossy ${case})
    get_filename_component(name ${scene} NAME_WE)
    string(REPLACE ":" "_" name ${name})
    add_test(NAME upsample_retrace_${name}
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/upsample_check.sh ${RT_UP_EXE} ${scene}
                     ${CMAKE_BINARY_DIR}/upsample_retrace_${name})
    set_tests_properties(upsample_retrace_${name} PROPERTIES TIMEOUT 120 ENVIRONMENT "GLOSSY=${glossy}")
  endforeach()
  add_test(NAME upsample_cli_scale3
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2 ${RT_UP_EXE} render builtin:cornell
                   --indirect-scale 3 -o x.exr)
  add_test(NAME upsample_cli_retrace_scale1
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2 ${RT_UP_EXE} render builtin:cornell
                   --indirect-scale 1 --upsample retrace -o x.exr)
endif()
