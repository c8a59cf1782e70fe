# Sanitizers (issue 5): one ctest builds the ASan+UBSan and TSan variants in their own folders
# under the build tree and runs the unit tests, the bad-input CLI tests and the threaded CLI
# under them (tools/sanitize.sh). Off by default in a sanitized build itself.
option(RT_SANITIZER_TESTS "ctest 'sanitizers': ASan/UBSan and TSan builds and runs" ON)
if(RT_SANITIZER_TESTS AND NOT CMAKE_C_FLAGS MATCHES "sanitize")
  add_test(NAME sanitizers COMMAND sh ${CMAKE_SOURCE_DIR}/tools/sanitize.sh ${CMAKE_SOURCE_DIR}
           ${CMAKE_BINARY_DIR}/sanitize)
  set_tests_properties(sanitizers PROPERTIES TIMEOUT 900 LABELS sanitize RUN_SERIAL ON)
endif()
