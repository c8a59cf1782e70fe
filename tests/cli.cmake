# CLI tests: exit codes and messages of every subcommand, and functional checks of triangles,
# rays, bvh --json and depth on builtin:cornell. Also gives the Embree cross-check its oracle.
if(TARGET test_embree_crosscheck)
  target_sources(test_embree_crosscheck PRIVATE ${CMAKE_SOURCE_DIR}/apps/embree_oracle.c
                                               ${CMAKE_SOURCE_DIR}/apps/cli_common.c)
  target_include_directories(test_embree_crosscheck PRIVATE ${CMAKE_SOURCE_DIR}/apps)
  set_tests_properties(test_embree_crosscheck PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

if(TARGET ropetrace)
  set(RT_EXPECT sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh)
  set(RT_EXE $<TARGET_FILE:ropetrace>)

  add_test(NAME cli_help COMMAND ${RT_EXPECT} 0 ${RT_EXE} --help)
  add_test(NAME cli_help_no_command COMMAND ${RT_EXPECT} 2 ${RT_EXE})
  add_test(NAME cli_unknown_command COMMAND ${RT_EXPECT} 2 ${RT_EXE} frobnicate)
  foreach(cmd bvh rays triangles depth)
    add_test(NAME cli_${cmd}_help COMMAND ${RT_EXPECT} 0 ${RT_EXE} ${cmd} --help)
    add_test(NAME cli_help_${cmd} COMMAND ${RT_EXPECT} 0 ${RT_EXE} help ${cmd})
    add_test(NAME cli_${cmd}_no_scene COMMAND ${RT_EXPECT} 2 ${RT_EXE} ${cmd})
    add_test(NAME cli_${cmd}_bad_option COMMAND ${RT_EXPECT} 2 ${RT_EXE} ${cmd} builtin:cornell --no-such-option)
  endforeach()
  add_test(NAME cli_bvh_bad_builder COMMAND ${RT_EXPECT} 2 ${RT_EXE} bvh builtin:cornell --builder quick)
  add_test(NAME cli_bvh_bad_repeat COMMAND ${RT_EXPECT} 2 ${RT_EXE} bvh builtin:cornell --repeat 0)
  add_test(NAME cli_bvh_bad_threads COMMAND ${RT_EXPECT} 2 ${RT_EXE} bvh builtin:cornell --threads x)
  add_test(NAME cli_bvh_missing_file COMMAND ${RT_EXPECT} 2 ${RT_EXE} bvh ${CMAKE_BINARY_DIR}/no-such-scene.glb)
  add_test(NAME cli_bvh_unknown_builtin COMMAND ${RT_EXPECT} 2 ${RT_EXE} bvh builtin:no-such-scene)
  add_test(NAME cli_bvh_cornell COMMAND ${RT_EXPECT} 0 ${RT_EXE} bvh builtin:cornell --repeat 3 --per-mesh)
  add_test(NAME cli_bvh_cornell_flat COMMAND ${RT_EXPECT} 0 ${RT_EXE} bvh builtin:cornell --flatten --builder naive)
  add_test(NAME cli_rays_missing_hits COMMAND ${RT_EXPECT} 2 ${RT_EXE} rays builtin:cornell --rays x.bin)
  add_test(NAME cli_rays_bad_backend COMMAND ${RT_EXPECT} 2 ${RT_EXE} rays builtin:cornell --rays x --hits y --backend gpu)
  add_test(NAME cli_depth_bad_size COMMAND ${RT_EXPECT} 2 ${RT_EXE} depth builtin:cornell --size 64 -o x.png)
  add_test(NAME cli_triangles_no_output COMMAND ${RT_EXPECT} 2 ${RT_EXE} triangles builtin:cornell)

  # options without effect on the chosen backend or command are refused, before any work
  set(RT_CORNELL_OUT ${CMAKE_BINARY_DIR}/cli_noeffect.exr)
  add_test(NAME cli_render_repeat_on_cpu COMMAND ${RT_EXPECT} 2 ${RT_EXE} render builtin:cornell --repeat 3 -o ${RT_CORNELL_OUT})
  add_test(NAME cli_pixel_threads COMMAND ${RT_EXPECT} 2 ${RT_EXE} pixel builtin:cornell --pixel 1,1 --threads 2)
  add_test(NAME cli_bvh_threads COMMAND ${RT_EXPECT} 2 ${RT_EXE} bvh builtin:cornell --threads 2)
  add_test(NAME cli_triangles_threads COMMAND ${RT_EXPECT} 2 ${RT_EXE} triangles builtin:cornell --threads 2 -o x.bin)
  add_test(NAME cli_render_upsample_at_scale1 COMMAND ${RT_EXPECT} 2 ${RT_EXE} render builtin:cornell --indirect-scale 1 --upsample nearest -o ${RT_CORNELL_OUT})
  add_test(NAME cli_rays_robust_on_cpu COMMAND ${RT_EXPECT} 2 ${RT_EXE} rays builtin:cornell --rays x --hits y --robust)
  if(TARGET rt_backend_gl)
    add_test(NAME cli_render_gl_platform_on_cpu COMMAND ${RT_EXPECT} 2 ${RT_EXE} render builtin:cornell --gl-platform egl -o ${RT_CORNELL_OUT})
    add_test(NAME cli_render_threads_on_gl COMMAND ${RT_EXPECT} 2 ${RT_EXE} render builtin:cornell --backend gl --threads 2 -o ${RT_CORNELL_OUT})
    add_test(NAME cli_rays_gl_platform_on_cpu COMMAND ${RT_EXPECT} 2 ${RT_EXE} rays builtin:cornell --rays x --hits y --gl-platform egl)
    add_test(NAME cli_rays_threads_on_gl COMMAND ${RT_EXPECT} 2 ${RT_EXE} rays builtin:cornell --rays x --hits y --backend gl --threads 2)
  endif()
  # camera options: bad values and combinations are usage errors before loading
  foreach(bad "--eye;1,2,3" "--target;1,2,3" "--up;0,0,1" "--eye;1,2,3;--target;1,2,3"
              "--eye;0,0,0;--target;0,5,0" "--eye;0,0,0;--target;1,0,0;--up;2,0,0" "--fov;0" "--fov;180"
              "--fov;nan" "--eye;1,2;--target;0,0,0" "--eye;1,2,inf;--target;0,0,0" "--camera;0;--eye;1,1,1;--target;0,0,0"
              "--camera;0")
    string(REPLACE ";" "_" name "${bad}")
    string(REGEX REPLACE "[^A-Za-z0-9_]" "" name "${name}")
    add_test(NAME cli_camera_bad_${name} COMMAND ${RT_EXPECT} 2 ${RT_EXE} depth builtin:cornell ${bad} -o ${CMAKE_BINARY_DIR}/cli_camera.png)
  endforeach()
  add_test(NAME cli_camera_orthographic COMMAND ${RT_EXPECT} 2 ${RT_EXE} depth /usr/share/assimp/models/glTF2/cameras/Cameras.gltf
                                                --camera 1 -o ${CMAKE_BINARY_DIR}/cli_camera.png)

  find_program(RT_PYTHON3 NAMES python3 PATHS /usr/bin REQUIRED)
  set(RT_CLI_CHECKS rays badrays bvhjson builders animrays skinrays)
  if(RT_WITH_OIIO)
    list(APPEND RT_CLI_CHECKS depth diff) # image output; diff reads PNG
  endif()
  if(RT_WITH_OIIO AND RT_WITH_EXR AND TARGET rt_backend_cpu)
    list(APPEND RT_CLI_CHECKS envdefault camera outputs lazyimage) # render to EXR, depth to PNG
  endif()
  foreach(check ${RT_CLI_CHECKS})
    add_test(NAME cli_check_${check}
             COMMAND ${RT_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli_check.py ${RT_EXE}
                     ${CMAKE_BINARY_DIR}/cli_check/${check} ${check} ${RT_SHARED_DIR})
  endforeach()
endif()
# a missing EXR input is bad input (exit 2), as a missing scene or PNG is; exit 1 stays diff's
# "the images differ"
if(TARGET ropetrace AND RT_WITH_EXR)
  set(RT_MISSING_EXR ${CMAKE_BINARY_DIR}/no_such_image.exr)
  add_test(NAME cli_diff_missing_exr COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2 $<TARGET_FILE:ropetrace>
           diff ${RT_MISSING_EXR} ${RT_MISSING_EXR})
  add_test(NAME cli_render_reference_missing_exr COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2
           $<TARGET_FILE:ropetrace> render builtin:cornell --size 8x8 --spp 1 --reference ${RT_MISSING_EXR}
           -o ${CMAKE_BINARY_DIR}/cli_reference_missing.png)
endif()
