# libFuzzer target for the rasterizer: a small stand-alone project (configure it
# with clang, e.g. cmake -S tests/fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14).
# It compiles the raster sources directly with -fsanitize=fuzzer,address,undefined.
cmake_minimum_required(VERSION 3.20)
project(raster_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "raster_fuzz needs clang (libFuzzer); got ${CMAKE_CXX_COMPILER_ID}")
endif()

get_filename_component(_root "${CMAKE_CURRENT_SOURCE_DIR}/../.." ABSOLUTE)
set(RASTER_DIR "${_root}/raster" CACHE PATH "raster library directory (include/, src/)")
set(RASTER_LANES 8 CACHE STRING "lanes per packet (8: AVX2, 16: AVX-512)")

find_path(XSIMD_INCLUDE_DIR xsimd/xsimd.hpp REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)

file(GLOB RASTER_SOURCES CONFIGURE_DEPENDS ${RASTER_DIR}/src/*.cpp)
add_executable(raster_fuzz raster_fuzz.cpp ${RASTER_SOURCES})
target_include_directories(raster_fuzz PRIVATE ${RASTER_DIR}/include ${_root}/lanes/include)
target_include_directories(raster_fuzz SYSTEM PRIVATE ${XSIMD_INCLUDE_DIR})
target_compile_definitions(raster_fuzz PRIVATE "RASTER_LANES=${RASTER_LANES}")
target_compile_options(raster_fuzz PRIVATE -O1 -g -march=native -fno-omit-frame-pointer
                                           -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined)
target_link_options(raster_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(raster_fuzz PRIVATE TBB::tbb glm::glm)
