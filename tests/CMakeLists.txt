# One GoogleTest executable per library, sources tests/<library>_*.cpp.
include(GoogleTest)
foreach(lib raster metrics textures shading scenes)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}_*.cpp)
  if(srcs)
    add_executable(test_${lib} ${srcs})
    shaderlab_executable(test_${lib})
    target_link_libraries(test_${lib} PRIVATE ${lib} GTest::gtest GTest::gtest_main glm::glm)
    target_compile_definitions(test_${lib} PRIVATE "TEST_DATA_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/data\""
                                                   "RASTER_RENDER_EXE=\"$<TARGET_FILE:raster-render>\"")
    gtest_discover_tests(test_${lib} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${lib})
  endif()
endforeach()
if(TARGET test_textures)
  target_link_libraries(test_textures PRIVATE OpenImageIO::OpenImageIO)
endif()
# shading_ and textures_lanes_test.cpp instantiate 16 lanes: GCC 12's AVX-512
# intrinsics warn of their own `__Y = __Y` there (GCC bug 105593)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(shading_lanes_test.cpp textures_lanes_test.cpp
                              PROPERTIES COMPILE_OPTIONS "-Wno-uninitialized;-Wno-maybe-uninitialized")
endif()
if(TARGET test_scenes)
  target_link_libraries(test_scenes PRIVATE OpenImageIO::OpenImageIO)
  target_link_libraries(test_scenes PRIVATE metrics nlohmann_json::nlohmann_json)
  # scenes_mesh_io_test.cpp makes a Draco-compressed .glb with Draco's encoder
  target_link_libraries(test_scenes PRIVATE draco::draco)
  target_compile_definitions(test_scenes PRIVATE "RASTER_TEST_VERSION=\"${shaderlab_raster_VERSION}\"")
  add_dependencies(test_scenes raster-render)
endif()

# A frame range sharded over processes by GNU parallel (docs/farm.md) is the same
# bytes as one sequential run; skipped (77) without GNU parallel.
add_test(NAME farm_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/farm_test.sh $<TARGET_FILE:raster-render>)
set_tests_properties(farm_test PROPERTIES LABELS scenes SKIP_RETURN_CODE 77 TIMEOUT 120)
# The llvmpipe comparison's scripts (bench/llvmpipe): argument checks and table.py,
# without the network (nothing is fetched) and without a GL.
add_test(NAME llvmpipe_scripts_test COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/llvmpipe_scripts_test.sh)
set_tests_properties(llvmpipe_scripts_test PROPERTIES LABELS bench SKIP_RETURN_CODE 77 TIMEOUT 60)

# The raster-render of the other width (top CMakeLists.txt: RASTER_BUILD_LANES16, 16
# lanes beside an 8-lane build, 8 beside a 16-lane one) renders the same bytes as this
# build's: a short case list of every scene (tests/same_bytes.sh, SAME_BYTES_QUICK) at
# 160x90, on 1 and 2 threads.
if(TARGET raster-render-${RASTER_OTHER_LANES})
  # raster's unit tests at the other width too (the packet layout, RefineTile,
  # coverage, deferred shading, lines), as one test
  shaderlab_lanes_copy(${RASTER_OTHER_LANES} EXECUTABLES test_raster)
  add_test(NAME raster_tests_other_lanes COMMAND test_raster-${RASTER_OTHER_LANES})
  set_tests_properties(raster_tests_other_lanes PROPERTIES LABELS raster)
  add_test(NAME lanes_same_bytes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/same_bytes.sh pair $<TARGET_FILE:raster-render>
                                         $<TARGET_FILE:raster-render-${RASTER_OTHER_LANES}>)
  set_tests_properties(lanes_same_bytes PROPERTIES LABELS scenes TIMEOUT 300
                       ENVIRONMENT "SAME_BYTES_QUICK=1;SIZE=160x90")
endif()
