# The GL renderer against the CPU reference under OSMesa (llvmpipe, two threads, no shader cache):
# test_gl_render (builtin:cornell at scales 2 and 1, and one test per glTF scene below, 160x90,
# 4 spp; every pass image bit-identical), `kernel-check` on two scenes, and `rays --backend gl` byte-identical to the CPU
# traversal (tests/gl_rays_check.py).
set(RT_GL_TEST_ENV "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true")
if(TEST test_gl_render)
  set_tests_properties(test_gl_render PROPERTIES ENVIRONMENT "${RT_GL_TEST_ENV}" TIMEOUT 180)
  foreach(scene damaged_helmet/DamagedHelmet.glb two_cylinder_engine/2CylinderEngine.glb
                kenney_town/kenney_town.glb emissive_strength_test/EmissiveStrengthTest.glb
                metal_rough_spheres/MetalRoughSpheresNoTextures.glb)
    get_filename_component(name ${scene} NAME_WE)
    add_test(NAME gl_render_${name} COMMAND test_gl_render ${scene} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
    set_tests_properties(gl_render_${name} PROPERTIES ENVIRONMENT "${RT_GL_TEST_ENV}" TIMEOUT 180)
  endforeach()
  # next-event estimation (core/kernels/light.h): the emitter table, shadow rays and MIS weights
  # bit-identical too, at both scales
  add_test(NAME gl_render_nee COMMAND test_gl_render --nee builtin:cornell
           emissive_strength_test/EmissiveStrengthTest.glb 96x54 8 1 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  add_test(NAME gl_render_nee_s2 COMMAND test_gl_render --nee builtin:cornell 160x90 4 2
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(gl_render_nee gl_render_nee_s2 PROPERTIES ENVIRONMENT "${RT_GL_TEST_ENV}" TIMEOUT 180)
  # --upsample retrace (core/kernels/retrace.h): the re-trace pass's image too, its paths split
  # into one-path dispatches like the indirect pass's (a glossy scene with edges)
  add_test(NAME gl_render_retrace COMMAND test_gl_render --tile 32 --upsample retrace
           damaged_helmet/DamagedHelmet.glb 64x36 8 2 WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(gl_render_retrace PROPERTIES
                       ENVIRONMENT "${RT_GL_TEST_ENV};RT_GL_SPP_PER_DISPATCH=1" TIMEOUT 180)
  # Where users work: 32 and 64 spp, both scales, the large instanced scenes, every pass several
  # dispatches (small tiles), paths split over dispatches at an odd size; and the loop guard seen
  # to trip with all 64 paths in one dispatch (llvmpipe's budget, core/kernels/loop_guard.h).
  set(RT_GL_LARGE kenney_town/kenney_town.glb two_cylinder_engine/2CylinderEngine.glb)
  add_test(NAME gl_render_large_32spp_s2 COMMAND test_gl_render --tile 64 ${RT_GL_LARGE} 160x90 32 2
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  add_test(NAME gl_render_large_64spp_s2_split3 COMMAND test_gl_render --tile 32 ${RT_GL_LARGE} 96x54 64 2
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  add_test(NAME gl_render_large_64spp_s1 COMMAND test_gl_render --tile 32 ${RT_GL_LARGE} 64x36 64 1
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  add_test(NAME gl_render_loop_guard COMMAND test_gl_render two_cylinder_engine/2CylinderEngine.glb 96x54 64 2
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(gl_render_large_32spp_s2 gl_render_large_64spp_s1 PROPERTIES
                       ENVIRONMENT "${RT_GL_TEST_ENV}" TIMEOUT 120)
  set_tests_properties(gl_render_large_64spp_s2_split3 PROPERTIES
                       ENVIRONMENT "${RT_GL_TEST_ENV};RT_GL_SPP_PER_DISPATCH=3" TIMEOUT 120)
  set_tests_properties(gl_render_loop_guard PROPERTIES
                       ENVIRONMENT "${RT_GL_TEST_ENV};RT_GL_SPP_PER_DISPATCH=64;RT_TEST_EXPECT_CUT=1" TIMEOUT 180)
endif()
if(TARGET ropetrace AND TARGET rt_backend_gl)
  add_test(NAME gl_kernel_check
           COMMAND $<TARGET_FILE:ropetrace> kernel-check --scene builtin:cornell
                   --scene ${RT_SHARED_DIR}/scenes/damaged_helmet/DamagedHelmet.glb
                   --scene ${RT_SHARED_DIR}/scenes/kenney_town/kenney_town.glb --quiet)
  set_tests_properties(gl_kernel_check PROPERTIES ENVIRONMENT "${RT_GL_TEST_ENV}" TIMEOUT 240)
  add_test(NAME gl_kernel_check_unknown
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2 $<TARGET_FILE:ropetrace> kernel-check no-such-kernel)
  find_program(RT_PYTHON3_GL NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(RT_PYTHON3_GL)
    foreach(scene builtin:cornell ${RT_SHARED_DIR}/scenes/two_cylinder_engine/2CylinderEngine.glb)
      get_filename_component(name ${scene} NAME_WE)
      string(REPLACE ":" "_" name ${name})
      add_test(NAME gl_rays_${name}
               COMMAND ${RT_PYTHON3_GL} ${CMAKE_CURRENT_SOURCE_DIR}/gl_rays_check.py $<TARGET_FILE:ropetrace>
                       ${scene} ${CMAKE_BINARY_DIR}/gl_rays_${name})
      set_tests_properties(gl_rays_${name} PROPERTIES ENVIRONMENT "${RT_GL_TEST_ENV}" TIMEOUT 180)
    endforeach()
    # multi-triangle leaves: ploc with the largest leaf size, two-level (instanced)
    add_test(NAME gl_rays_2CylinderEngine_ploc_leaves
             COMMAND ${RT_PYTHON3_GL} ${CMAKE_CURRENT_SOURCE_DIR}/gl_rays_check.py $<TARGET_FILE:ropetrace>
                     ${RT_SHARED_DIR}/scenes/two_cylinder_engine/2CylinderEngine.glb
                     ${CMAKE_BINARY_DIR}/gl_rays_2CylinderEngine_ploc_leaves --builder ploc --max-leaf 15)
    set_tests_properties(gl_rays_2CylinderEngine_ploc_leaves
                         PROPERTIES ENVIRONMENT "${RT_GL_TEST_ENV}" TIMEOUT 60)
  endif()
endif()
