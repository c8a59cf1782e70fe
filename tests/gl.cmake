# The GL backend's tests run on llvmpipe: two threads (the CI machine has two cores) and no disk
# shader cache, so every run compiles from source and compile errors are always exercised.
if(TEST test_gl_backend)
  set_tests_properties(test_gl_backend PROPERTIES ENVIRONMENT "LP_NUM_THREADS=2;MESA_SHADER_CACHE_DISABLE=true")
endif()
