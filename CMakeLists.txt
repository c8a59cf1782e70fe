cmake_minimum_required(VERSION 3.20)
project(ropetrace VERSION 0.1.0 LANGUAGES C CXX)

option(RT_WITH_EMBREE "Embree oracle (rays --backend embree, cross-check tests)" ON)
option(RT_WITH_OIIO "OpenImageIO for PNG output" ON)
option(RT_WITH_GLTF "tinygltf scene loading" ON)
option(RT_WITH_EXR "OpenEXR output" ON)
option(RT_WERROR "Treat warnings as errors" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Float behaviour is pinned: no contraction into fma, so C rounds exactly as the kernels'
# precise GLSL does.
add_compile_options(-ffp-contract=off -fno-fast-math -Wall -Wextra)
# GCC 12's SLP vectorizer, given AVX-512 (-march=x86-64-v4 or native on such a CPU), folds
# (float)(d - (double)(float)d) to 0: core/accel.c's instance transform remainders (inv_linear_lo)
# all became 0, and grazing hits' t moved by an ulp. The traversal's own AVX-512 copy (prelude.h's
# RT_FN_DISPATCH) turns SLP off for itself; a whole build for a chosen -march does so here.
if(CMAKE_C_COMPILER_ID STREQUAL "GNU" AND "${CMAKE_C_FLAGS} ${CMAKE_CXX_FLAGS}" MATCHES "-march=")
  add_compile_options(-fno-tree-slp-vectorize)
endif()
if(RT_WERROR)
  add_compile_options(-Werror)
endif()
add_compile_definitions(_POSIX_C_SOURCE=200809L)

find_package(Threads REQUIRED)
if(RT_WITH_EMBREE)
  find_package(embree 3 REQUIRED CONFIG)
endif()
find_package(PkgConfig REQUIRED)

execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE RT_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT RT_GIT_COMMIT)
  set(RT_GIT_COMMIT unknown)
endif()
# A commit re-runs this configure, so the binary's stamp (in --version and every --stats and
# EXR header) names the commit it was built from, not the one the build folder was made at.
execute_process(COMMAND git rev-parse --absolute-git-dir WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE RT_GIT_DIR OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git symbolic-ref -q HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE RT_GIT_REF OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(RT_GIT_DIR)
  foreach(f HEAD packed-refs ${RT_GIT_REF})
    if(EXISTS ${RT_GIT_DIR}/${f})
      set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${RT_GIT_DIR}/${f})
    endif()
  endforeach()
endif()

# ---------------------------------------------------------------- core: libc and libm only
file(GLOB RT_CORE_SOURCES CONFIGURE_DEPENDS core/*.c)
add_library(rt_core STATIC ${RT_CORE_SOURCES})
target_include_directories(rt_core PUBLIC core ${CMAKE_SOURCE_DIR})
target_link_libraries(rt_core PUBLIC m Threads::Threads)

# ---------------------------------------------------------------- io: the only C++ (adapters)
# Each adapter is compiled only when its option is on: gltf_tinygltf.cpp (TinyGLTF),
# image_oiio.cpp (OpenImageIO), image_exr.c (OpenEXR's C API).
file(GLOB RT_IO_SOURCES CONFIGURE_DEPENDS io/*.c io/*.cpp)
set(RT_IO_LIBS)
set(RT_IO_DEFS)
if(RT_WITH_GLTF)
  find_package(TinyGLTF REQUIRED CONFIG)
  list(APPEND RT_IO_LIBS TinyGLTF::TinyGLTF)
  list(APPEND RT_IO_DEFS RT_HAVE_GLTF=1)
else()
  list(FILTER RT_IO_SOURCES EXCLUDE REGEX "gltf_tinygltf\\.cpp$")
endif()
if(RT_WITH_EXR)
  find_package(OpenEXR 3 REQUIRED CONFIG)
  list(APPEND RT_IO_LIBS OpenEXR::OpenEXRCore)
  list(APPEND RT_IO_DEFS RT_HAVE_EXR=1)
else()
  list(FILTER RT_IO_SOURCES EXCLUDE REGEX "image_exr\\.c$")
endif()
if(RT_WITH_OIIO)
  find_package(OpenImageIO 2.4 REQUIRED CONFIG)
  # Debian's target names /usr/include/opencv4, absent without libopencv-core-dev.
  foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
    get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
    if(dirs)
      list(FILTER dirs EXCLUDE REGEX "opencv4")
      set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
    endif()
  endforeach()
  # The adapter is a module dlopen'ed on the first image read or write (io/rt_image_oiio.h):
  # its ~250 libraries are then not loaded at every start. It lives next to the executable and
  # takes rt_fail from it (ropetrace's ENABLE_EXPORTS).
  add_library(rt_image_oiio MODULE io/image_oiio.cpp io/read_image_oiio.cpp)
  target_include_directories(rt_image_oiio PRIVATE io ${CMAKE_SOURCE_DIR})
  target_link_libraries(rt_image_oiio PRIVATE OpenImageIO::OpenImageIO)
  set_target_properties(rt_image_oiio PROPERTIES PREFIX "lib" OUTPUT_NAME rt_image_oiio
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  list(APPEND RT_IO_LIBS ${CMAKE_DL_LIBS} Threads::Threads)
  list(APPEND RT_IO_DEFS RT_HAVE_OIIO=1)
endif()
list(FILTER RT_IO_SOURCES EXCLUDE REGEX "image_oiio\\.cpp$")
if(RT_IO_SOURCES)
  add_library(rt_io STATIC ${RT_IO_SOURCES})
  target_include_directories(rt_io PUBLIC io)
  target_link_libraries(rt_io PUBLIC rt_core PRIVATE ${RT_IO_LIBS})
  target_compile_definitions(rt_io PUBLIC ${RT_IO_DEFS})
  set_target_properties(rt_io PROPERTIES LINKER_LANGUAGE CXX)
else()
  add_library(rt_io INTERFACE)
  target_link_libraries(rt_io INTERFACE rt_core)
endif()

# ---------------------------------------------------------------- backends
file(GLOB RT_CPU_SOURCES CONFIGURE_DEPENDS backend_cpu/*.c)
if(RT_CPU_SOURCES)
  add_library(rt_backend_cpu STATIC ${RT_CPU_SOURCES})
  target_include_directories(rt_backend_cpu PUBLIC backend_cpu)
  target_link_libraries(rt_backend_cpu PUBLIC rt_core)
endif()
file(GLOB RT_GL_SOURCES CONFIGURE_DEPENDS backend_gl/*.c)
if(RT_GL_SOURCES)
  add_library(rt_backend_gl STATIC ${RT_GL_SOURCES})
  target_include_directories(rt_backend_gl PUBLIC backend_gl)
  target_link_libraries(rt_backend_gl PUBLIC rt_core ${CMAKE_DL_LIBS})
  # The shaders and kernel headers go into the binary (rt_glsl_embedded), so GL compiles the
  # sources this build's C side was compiled from; RT_SHADER_DIR / --shader-dir read a tree.
  file(GLOB RT_GLSL_FILES CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}
       ${CMAKE_SOURCE_DIR}/shaders/*.comp ${CMAKE_SOURCE_DIR}/core/kernels/*.h)
  set(RT_GLSL_DEPENDS ${RT_GLSL_FILES})
  list(TRANSFORM RT_GLSL_DEPENDS PREPEND ${CMAKE_SOURCE_DIR}/)
  set(RT_GLSL_EMBEDDED ${CMAKE_BINARY_DIR}/generated/rt_glsl_embedded.c)
  add_custom_command(OUTPUT ${RT_GLSL_EMBEDDED}
                     COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR} -DOUT=${RT_GLSL_EMBEDDED}
                             "-DFILES=${RT_GLSL_FILES}" -P ${CMAKE_SOURCE_DIR}/tools/embed_sources.cmake
                     DEPENDS ${RT_GLSL_DEPENDS} ${CMAKE_SOURCE_DIR}/tools/embed_sources.cmake
                     COMMENT "Embedding the GLSL sources" VERBATIM)
  target_sources(rt_backend_gl PRIVATE ${RT_GLSL_EMBEDDED})
endif()

# ---------------------------------------------------------------- the CLI
file(GLOB RT_APP_SOURCES CONFIGURE_DEPENDS apps/*.c)
if(RT_APP_SOURCES)
add_executable(ropetrace ${RT_APP_SOURCES})
target_link_libraries(ropetrace PRIVATE rt_io rt_core)
if(TARGET rt_backend_cpu)
  target_link_libraries(ropetrace PRIVATE rt_backend_cpu)
  target_compile_definitions(ropetrace PRIVATE RT_HAVE_CPU=1)
endif()
if(TARGET rt_backend_gl)
  target_link_libraries(ropetrace PRIVATE rt_backend_gl)
  target_compile_definitions(ropetrace PRIVATE RT_HAVE_GL=1)
endif()
if(RT_WITH_EMBREE)
  target_link_libraries(ropetrace PRIVATE embree)
  target_compile_definitions(ropetrace PRIVATE RT_HAVE_EMBREE=1)
endif()
target_compile_definitions(ropetrace PRIVATE RT_VERSION="${PROJECT_VERSION}" RT_GIT_COMMIT="${RT_GIT_COMMIT}")
set_target_properties(ropetrace PROPERTIES LINKER_LANGUAGE CXX)
if(TARGET rt_image_oiio)
  set_target_properties(ropetrace PROPERTIES ENABLE_EXPORTS ON)
  add_dependencies(ropetrace rt_image_oiio)
endif()
endif()

# ---------------------------------------------------------------- tests
include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
