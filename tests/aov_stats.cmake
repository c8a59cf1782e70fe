# render --aov-stats (core/kernels/stats_aov.h): test_aov_stats compares the CPU's and GL's
# statistics records word for word and each statistics frame's images with the normal ones', bit
# for bit (builtin:cornell with --nee and at scale 1, DamagedHelmet; 2 bounces, 2 spp; one
# dispatch per path; the re-trace pass's records too); aov_stats_cli checks the EXR channels, their block mapping, the --stats
# totals and the gl-bench line through the CLI (tests/aov_stats_check.py). About 50 s together.
set(RT_AOV_ENV "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true")
if(TEST test_aov_stats)
  set_tests_properties(test_aov_stats PROPERTIES ENVIRONMENT "${RT_AOV_ENV};RT_GL_SPP_PER_DISPATCH=1" TIMEOUT 180)
endif()
if(TARGET ropetrace AND TARGET rt_backend_gl AND RT_WITH_EXR)
  find_program(RT_PYTHON3_AOV NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(RT_OIIOTOOL NAMES oiiotool)
  if(RT_PYTHON3_AOV AND RT_OIIOTOOL)
    add_test(NAME aov_stats_cli
             COMMAND ${RT_PYTHON3_AOV} ${CMAKE_CURRENT_SOURCE_DIR}/aov_stats_check.py $<TARGET_FILE:ropetrace>
                     ${RT_OIIOTOOL} ${CMAKE_BINARY_DIR}/aov_stats_cli)
    # posed frames (issue 12 item 7: node counts equal on every pixel): a skinned mesh, its tree
    # refit, and a rigid animation, its scene tree refit (joint-bilateral: no re-trace records)
    add_test(NAME aov_stats_cli_cesiumman_t05
             COMMAND ${RT_PYTHON3_AOV} ${CMAKE_CURRENT_SOURCE_DIR}/aov_stats_check.py $<TARGET_FILE:ropetrace>
                     ${RT_OIIOTOOL} ${CMAKE_BINARY_DIR}/aov_stats_cman ${RT_SHARED_DIR}/scenes/cesium_man/CesiumMan.glb
                     --time 0.5)
    add_test(NAME aov_stats_cli_truck_t06
             COMMAND ${RT_PYTHON3_AOV} ${CMAKE_CURRENT_SOURCE_DIR}/aov_stats_check.py $<TARGET_FILE:ropetrace>
                     ${RT_OIIOTOOL} ${CMAKE_BINARY_DIR}/aov_stats_truck
                     ${RT_SHARED_DIR}/scenes/cesium_milk_truck/CesiumMilkTruck.glb --time 0.6
                     --upsample joint-bilateral)
    set_tests_properties(aov_stats_cli aov_stats_cli_cesiumman_t05 aov_stats_cli_truck_t06 PROPERTIES
                         ENVIRONMENT "${RT_AOV_ENV}" TIMEOUT 180)
  endif()
endif()
if(TARGET ropetrace)
  set(RT_AOV_EXPECT sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2 $<TARGET_FILE:ropetrace> render builtin:cornell
      --size 8x6 --spp 1 --aov-stats)
  add_test(NAME aov_stats_cli_png_only COMMAND ${RT_AOV_EXPECT} -o ${CMAKE_BINARY_DIR}/aov_png_only.png)
  add_test(NAME aov_stats_cli_frames_png_only COMMAND ${RT_AOV_EXPECT} --frames 2 -o ${CMAKE_BINARY_DIR}/aov_seq_%d.png)
  add_test(NAME aov_stats_cli_value COMMAND ${RT_AOV_EXPECT}=1 -o ${CMAKE_BINARY_DIR}/aov_value.exr)
  # 3 x 17 x 16384^2 words: beyond the kernels' uint index, refused before the frame is rendered
  add_test(NAME aov_stats_cli_too_many_words
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_expect.sh 2 $<TARGET_FILE:ropetrace> render builtin:cornell
                   --size 16384x16384 --spp 1 --bounces 16 --indirect-scale 1 --aov-stats
                   --stats ${CMAKE_BINARY_DIR}/aov_too_many.json)
  set_tests_properties(aov_stats_cli_too_many_words PROPERTIES PASS_REGULAR_EXPRESSION "ok: exit 2: .*2\\^32")
endif()
