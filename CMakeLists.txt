cmake_minimum_required(VERSION 3.20)
project(shaderlab_raster LANGUAGES CXX VERSION 0.1)

# Top level or inside another project (add_subdirectory)? PROJECT_IS_TOP_LEVEL needs
# CMake 3.21. As a subproject nothing here reaches the parent's targets: no build
# type is forced, tests and benchmarks are off by default, and every flag is set on
# our targets (raster_build_flags, ShaderlabRaster::simd), not per directory.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(RASTER_IS_TOP_LEVEL ON)
else()
  set(RASTER_IS_TOP_LEVEL OFF)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(RASTER_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()
set(RASTER_SANITIZE "" CACHE STRING "Sanitizers to build with: '', 'address,undefined' or 'thread'")
# (Directory-scoped variables: they apply to our targets only, never the parent's.)
if(RASTER_SANITIZE)
  # Sanitizer builds: -O1 keeps them fast to compile and still fast enough to run.
  set(CMAKE_CXX_FLAGS_RELEASE "-O1 -g -DNDEBUG")
elseif(RASTER_IS_TOP_LEVEL)
  set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
endif()

option(RASTER_NATIVE "Compile for the host's vector ISA (-march=native)" ON)
option(RASTER_BUILD_TESTS "Build the GoogleTest suites (default: on when top level)" ${RASTER_IS_TOP_LEVEL})
option(RASTER_BUILD_BENCH "Build the Google Benchmark executables (default: on when top level)" ${RASTER_IS_TOP_LEVEL})
option(RASTER_INSTALL "Install rules: raster-render, the libraries, headers, CMake package, pkg-config file (default: on when top level)" ${RASTER_IS_TOP_LEVEL})

# The packet width: RASTER_LANES lanes (lanes/lanes.h), 8 = AVX2 + FMA (4x2-pixel
# packets, two 2x2 quads) or 16 = AVX-512 (4x4 pixels, four quads; needs a compiler
# targeting AVX-512, i.e. RASTER_NATIVE with RASTER_AVX512 on such a host). The images
# are the same bytes at either width (tests/same_bytes.sh; the lanes_same_bytes test).
# An AVX-512 host at 8 lanes still gets its instruction set (RASTER_AVX512): the same
# 8-lane code compiled for x86-64-v4 uses 32 vector registers instead of 16 (fewer
# spills in the texture lookups) and the AVX-512VL forms of the 256-bit operations.
# The images are the same bytes either way (checked for every scene and mode); the
# env frame measured 8-25 % faster, toon and bump within noise.
# 16 lanes measured 14-27 % faster per frame than 8 on Zen 5 (docs/performance.md),
# the same bytes; 8 stays the default because xsimd 8.1's AVX-512 kernels need GNU
# C++ (a consumer compiling with CMAKE_CXX_EXTENSIONS OFF cannot include them).
set(RASTER_LANES 8 CACHE STRING "Lanes per packet: 8 (AVX2) or 16 (AVX-512)")
set_property(CACHE RASTER_LANES PROPERTY STRINGS 8 16)
if(NOT RASTER_LANES STREQUAL "8" AND NOT RASTER_LANES STREQUAL "16")
  message(FATAL_ERROR "RASTER_LANES must be 8 or 16, not '${RASTER_LANES}'")
endif()
option(RASTER_AVX512 "With RASTER_NATIVE: compile for x86-64-v4 where the host has AVX-512 (valgrind 3.19 cannot decode it)" ON)
if(RASTER_NATIVE)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-march=native")
  check_cxx_source_compiles("#if !defined(__AVX2__) || !defined(__FMA__)\n#error no avx2\n#endif\nint main(){}" RASTER_HAVE_AVX2)
  check_cxx_source_compiles("#if !defined(__AVX512F__) || !defined(__AVX512VL__) || !defined(__AVX512BW__) || !defined(__AVX512DQ__) || !defined(__AVX512CD__)\n#error no avx512\n#endif\nint main(){}" RASTER_HAVE_AVX512)
  unset(CMAKE_REQUIRED_FLAGS)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=x86-64-v4 RASTER_COMPILER_HAS_V4)  # GCC 11+, Clang 12+
  if(RASTER_HAVE_AVX2 AND RASTER_HAVE_AVX512 AND RASTER_AVX512 AND RASTER_COMPILER_HAS_V4)
    set(RASTER_ISA_FLAGS -march=x86-64-v4 -mtune=native)
    message(STATUS "Instruction set: x86-64-v4 (AVX-512)")
  elseif(RASTER_HAVE_AVX2)
    # AVX2 + FMA (x86-64-v3), tuned for the host: what the packets use, and what
    # valgrind (callgrind instruction counts) can run; -march=native would add
    # AVX-512 to scalar code, which valgrind 3.19 cannot decode.
    set(RASTER_ISA_FLAGS -march=x86-64-v3 -mtune=native)
    message(STATUS "Instruction set: x86-64-v3 (AVX2)")
  else()
    set(RASTER_ISA_FLAGS -march=native)
  endif()
endif()
# 16 lanes need AVX-512 code: the x86-64-v4 flags above. RASTER_LANES16: a second
# raster-render at 16 lanes is built and tested against this one (tests/CMakeLists.txt).
set(RASTER_LANES16 OFF)
if(RASTER_ISA_FLAGS MATCHES "x86-64-v4")
  set(RASTER_LANES16 ON)
elseif(RASTER_LANES STREQUAL "16")
  message(FATAL_ERROR "RASTER_LANES=16 needs AVX-512 code (RASTER_NATIVE and RASTER_AVX512 on an AVX-512 host)")
endif()

message(STATUS "Packets: ${RASTER_LANES} lanes")

include(cmake/ShaderlabTargets.cmake)

# raster_build_flags: what our own targets are compiled with and consumers are not
# (warnings, sanitizers); linked PRIVATE by every target of ours, never exported.
add_library(raster_build_flags INTERFACE)
target_compile_options(raster_build_flags INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(RASTER_LANES STREQUAL "16" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12's AVX-512 intrinsics warn of their own `__Y = __Y` (GCC bug 105593); the
  # 8-lane build keeps these warnings for our code
  target_compile_options(raster_build_flags INTERFACE -Wno-uninitialized -Wno-maybe-uninitialized)
endif()
if(RASTER_SANITIZE)
  # the invariant checks (raster/check.h) too: these builds keep NDEBUG for speed
  target_compile_definitions(raster_build_flags INTERFACE RASTER_DEBUG_CHECKS=1)
  target_compile_options(raster_build_flags INTERFACE -fsanitize=${RASTER_SANITIZE} -fno-omit-frame-pointer -g)
  target_link_options(raster_build_flags INTERFACE -fsanitize=${RASTER_SANITIZE})
endif()

# xsimd is header-only; Debian's xsimd config asks to link a non-existent 'xtl'
# library, so use only its include directory. Exported as ShaderlabRaster::xsimd_headers;
# the package config finds the directory again on the consumer's machine.
find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
add_library(raster_xsimd_headers INTERFACE)
target_include_directories(raster_xsimd_headers SYSTEM INTERFACE $<BUILD_INTERFACE:${XSIMD_INCLUDE_DIR}>)
shaderlab_export(raster_xsimd_headers EXPORT_NAME xsimd_headers)

# ShaderlabRaster::simd: the instruction set and the packet width, usage
# requirements of the lowest library (lanes) and so of everything that includes its
# headers: a consumer compiles the same packets as the libraries.
add_library(raster_simd INTERFACE)
target_compile_options(raster_simd INTERFACE ${RASTER_ISA_FLAGS})
target_compile_definitions(raster_simd INTERFACE "RASTER_LANES=${RASTER_LANES}")
target_link_libraries(raster_simd INTERFACE raster_xsimd_headers)
shaderlab_export(raster_simd EXPORT_NAME simd)

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian 12's OpenImageIO config names /usr/include/opencv4 even without OpenCV
# installed; drop include directories that do not exist.
get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_inc_ok "")
foreach(_d IN LISTS _oiio_inc)
  if(EXISTS "${_d}")
    list(APPEND _oiio_inc_ok "${_d}")
  endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_inc_ok}")
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)  # the JSON lines of raster-render --stats and bench_llvmpipe
# mesh files (scenes/mesh_io.h): OBJ, glTF (tinygltf's header only), Draco-compressed glTF
find_package(tinyobjloader REQUIRED)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_package(draco REQUIRED)

add_subdirectory(lanes)
add_subdirectory(raster)
add_subdirectory(textures)
add_subdirectory(metrics)
add_subdirectory(shading)
add_subdirectory(scenes)
shaderlab_install_package()
# The other width's copy (raster-render-8 beside a 16-lane build, raster-render-16
# beside an 8-lane one), tested against the build's own width: the same bytes
# (tests/CMakeLists.txt, lanes_same_bytes). It compiles raster, textures, shading and
# scenes a second time, so only for the plain test build (not the sanitizer ones).
set(_lanes16_default OFF)
if(RASTER_LANES16 AND RASTER_BUILD_TESTS AND NOT RASTER_SANITIZE)
  set(_lanes16_default ON)
endif()
option(RASTER_BUILD_LANES16 "Build raster-render at the other width (8 or 16 lanes) and test it against this build"
       ${_lanes16_default})
if(RASTER_BUILD_LANES16 AND NOT RASTER_LANES16)
  message(FATAL_ERROR "RASTER_BUILD_LANES16 needs AVX-512 code (RASTER_NATIVE and RASTER_AVX512 on an AVX-512 host)")
endif()
set(RASTER_OTHER_LANES 16)
if(RASTER_LANES STREQUAL "16")
  set(RASTER_OTHER_LANES 8)
endif()
if(RASTER_BUILD_LANES16)
  shaderlab_lanes_copy(${RASTER_OTHER_LANES} TARGETS raster textures shading scenes EXECUTABLES raster-render)
endif()

if(RASTER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(RASTER_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
