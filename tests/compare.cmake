# `ropetrace compare` / `pixel --backend both` (issue 13): on three scenes the GL and CPU step logs
# of the primary ray and every bounce of path 0 are equal event for event at the centre pixel and
# at the pixel with the most nodes visited, and the step-log variant's images equal the normal
# programs'; a run-time GLSL define that moves one node's box (RT_PERTURB_NODE) is reported at that
# node and step. Tiny frames: each test compiles both program variants under llvmpipe (~25 s).
if(TARGET ropetrace AND TARGET rt_backend_gl)
  find_program(RT_PYTHON3_COMPARE NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  set(RT_COMPARE_ENV "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true")
  if(RT_PYTHON3_COMPARE)
    set(RT_COMPARE_CHECK ${RT_PYTHON3_COMPARE} ${CMAKE_CURRENT_SOURCE_DIR}/compare_check.py)
    # --nee: the next-event indirect pass uses all 16 storage blocks llvmpipe allows, the step log included
    add_test(NAME compare_cornell COMMAND ${RT_COMPARE_CHECK} identical $<TARGET_FILE:ropetrace> ${RT_SHARED_DIR}
             builtin:cornell --nee)
    add_test(NAME compare_DamagedHelmet COMMAND ${RT_COMPARE_CHECK} identical $<TARGET_FILE:ropetrace> ${RT_SHARED_DIR}
             damaged_helmet/DamagedHelmet.glb --env 0.6,0.6,0.6)
    # 64x36, 2 spp: the busiest pixel's path 0 ends before its last vertex there, after the centre
    # pixel's reached it (both sides must then say "no ray", not keep the pixel before's)
    add_test(NAME compare_2CylinderEngine COMMAND ${RT_COMPARE_CHECK} identical $<TARGET_FILE:ropetrace> ${RT_SHARED_DIR}
             two_cylinder_engine/2CylinderEngine.glb --env 0.6,0.6,0.6 --size 64x36 --spp 2)
    add_test(NAME compare_perturbed COMMAND ${RT_COMPARE_CHECK} perturbed $<TARGET_FILE:ropetrace> ${RT_SHARED_DIR})
    set_tests_properties(compare_cornell compare_2CylinderEngine compare_DamagedHelmet compare_perturbed
                         PROPERTIES ENVIRONMENT "${RT_COMPARE_ENV}" TIMEOUT 300)
  endif()
  set(RT_COMPARE_EXPECT sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh)
  add_test(NAME compare_cli_help COMMAND $<TARGET_FILE:ropetrace> compare --help)
  add_test(NAME compare_cli_bad_sample COMMAND ${RT_COMPARE_EXPECT} 2 $<TARGET_FILE:ropetrace> compare builtin:cornell
           --spp 2 --sample 2)
  add_test(NAME compare_cli_no_scene COMMAND ${RT_COMPARE_EXPECT} 2 $<TARGET_FILE:ropetrace> compare)
  add_test(NAME compare_cli_bad_platform COMMAND ${RT_COMPARE_EXPECT} 2 $<TARGET_FILE:ropetrace> compare builtin:cornell
           --gl-platform vulkan)
  add_test(NAME pixel_cli_bad_bounce COMMAND ${RT_COMPARE_EXPECT} 2 $<TARGET_FILE:ropetrace> pixel builtin:cornell
           --pixel 1,1 --bounces 2 --bounce 2)
  add_test(NAME pixel_cli_cpu_gl_platform COMMAND ${RT_COMPARE_EXPECT} 2 $<TARGET_FILE:ropetrace> pixel builtin:cornell
           --pixel 1,1 --gl-platform egl)
endif()
# depth --heatmap --backend gl: GL's traversal (shaders/rays.comp) counts the nodes of every pixel
# as the CPU does: with the same (fixed) rope order the two PNGs are the same bytes, heat map and
# depth image alike.
if(TARGET ropetrace AND TARGET rt_backend_gl AND RT_WITH_OIIO)
  set(RT_DEPTH_SCENE ${RT_SHARED_DIR}/scenes/two_cylinder_engine/2CylinderEngine.glb)
  set(RT_DEPTH_OUT ${CMAKE_BINARY_DIR}/depth_heatmap_gl)
  add_test(NAME depth_heatmap_gl
           COMMAND sh -c "mkdir -p '${RT_DEPTH_OUT}' && for m in --heatmap ''; do \
'$<TARGET_FILE:ropetrace>' depth '${RT_DEPTH_SCENE}' --size 64x36 $m --backend gl -o '${RT_DEPTH_OUT}/gl.png' && \
'$<TARGET_FILE:ropetrace>' depth '${RT_DEPTH_SCENE}' --size 64x36 $m --rope-order fixed -o '${RT_DEPTH_OUT}/cpu.png' && \
cmp '${RT_DEPTH_OUT}/gl.png' '${RT_DEPTH_OUT}/cpu.png' || exit 1; done")
  set_tests_properties(depth_heatmap_gl PROPERTIES ENVIRONMENT "${RT_COMPARE_ENV}" TIMEOUT 180)
  add_test(NAME depth_cli_gl_platform_cpu COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2
           $<TARGET_FILE:ropetrace> depth builtin:cornell --gl-platform egl -o ${RT_DEPTH_OUT}/x.png)
endif()
# exit 3: a backend that cannot run (here GL, whose shaders a bad run-time define breaks)
if(TARGET ropetrace AND TARGET rt_backend_gl)
  add_test(NAME compare_cli_backend_fails
           COMMAND ${CMAKE_COMMAND} -E env RT_GL_DEFINES=RT_PERTURB_NODE=nonsense
                   sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 3 $<TARGET_FILE:ropetrace> compare builtin:cornell
                   --size 8x6 --spp 1 --quiet)
  set_tests_properties(compare_cli_backend_fails PROPERTIES ENVIRONMENT "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true")
endif()
# a step log longer than its buffer is an error naming both counts, never a shorter log
if(TARGET ropetrace AND TARGET rt_backend_gl)
  add_test(NAME pixel_gl_log_overflow
           COMMAND ${CMAKE_COMMAND} -E env RT_GL_STEP_LOG_CAP=4
                   sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 1 $<TARGET_FILE:ropetrace> pixel builtin:cornell
                   --size 8x6 --spp 1 --pixel 4,3 --backend gl --steps)
  set_tests_properties(pixel_gl_log_overflow PROPERTIES ENVIRONMENT "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true"
                       PASS_REGULAR_EXPRESSION "overflowed: [0-9]+ events, room for 4" FAIL_REGULAR_EXPRESSION "FAIL:")
endif()
