# The GLSL side of the kernels: tests/test_glsl_kernels.c wraps every core/kernels/*.h in a
# compute shader and runs glslangValidator on the expanded text. The validator comes from Debian's
# glslang-tools (tools/setup.sh); without it the test fails and says so, it is never skipped.
find_program(RT_GLSLANG_VALIDATOR glslangValidator)
if(NOT RT_GLSLANG_VALIDATOR)
  set(RT_GLSLANG_VALIDATOR "")
endif()
if(TARGET test_glsl_kernels)
  target_compile_definitions(test_glsl_kernels PRIVATE RT_GLSLANG="${RT_GLSLANG_VALIDATOR}")
endif()
# The GL bit-for-bit check of the kernels runs on llvmpipe like the GL backend's own test.
if(TEST test_kernels_gl)
  set_tests_properties(test_kernels_gl PROPERTIES ENVIRONMENT "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true")
endif()
