# Every tests/test_*.c is one executable and one ctest of the same name; it links everything the
# CLI links (minus main) and gets RT_SOURCE_DIR / RT_SHARED_DIR / RT_BINARY_DIR as defines.
# Tests that drive the CLI or need special set-up live in tests/*.cmake fragments, one per area.
set(RT_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "the shared/ folder with scenes")

file(GLOB RT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${RT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rt_io rt_core)
  foreach(opt rt_backend_cpu rt_backend_gl)
    if(TARGET ${opt})
      target_link_libraries(${name} PRIVATE ${opt})
    endif()
  endforeach()
  if(RT_WITH_EMBREE)
    target_link_libraries(${name} PRIVATE embree)
    target_compile_definitions(${name} PRIVATE RT_HAVE_EMBREE=1)
  endif()
  target_compile_definitions(${name} PRIVATE RT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RT_SHARED_DIR="${RT_SHARED_DIR}" RT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES LINKER_LANGUAGE CXX)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(${name} PROPERTIES TIMEOUT 300)
endforeach()

file(GLOB RT_TEST_FRAGMENTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(frag ${RT_TEST_FRAGMENTS})
  include(${frag})
endforeach()
