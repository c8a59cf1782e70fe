# Fuzzing (issue 5): one ctest builds tests/fuzz/ with clang (-fsanitize=fuzzer,address,undefined)
# into its own folder and runs fuzz_gltf, fuzz_rays and fuzz_bvh for RT_FUZZ_SECONDS each on the
# seed corpus tests/fuzz/corpus/. Skipped (77) where clang is missing.
set(RT_FUZZ_SECONDS 20 CACHE STRING "seconds per fuzz target in the fuzz ctest")
option(RT_FUZZ_TESTS "ctest 'fuzz': build and run the libFuzzer targets" ON)
if(RT_FUZZ_TESTS AND RT_WITH_GLTF AND NOT CMAKE_C_FLAGS MATCHES "sanitize")
  add_test(NAME fuzz COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run.sh ${CMAKE_SOURCE_DIR}
           ${CMAKE_BINARY_DIR}/fuzz ${RT_FUZZ_SECONDS})
  set_tests_properties(fuzz PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 LABELS fuzz RUN_SERIAL ON)
endif()
