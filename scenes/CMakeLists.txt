# scenes: geometry generators, cameras, the three scenes and the command-line renderer.
file(GLOB SCENES_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER SCENES_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
add_library(scenes ${SCENES_SOURCES})
shaderlab_library(scenes)
# mesh_io.cpp: OBJ (tinyobjloader), glTF (tinygltf's header compiled in, on
# nlohmann_json: src/tinygltf_local.h says why not libtinygltf.so) and Draco decoding
# (draco). Private, but a static scenes needs tinyobjloader and draco at the
# consumer's link (the package config finds them again); tinygltf's header is
# build-time only; nlohmann_json is public (scene documents, scenes/params.h).
target_include_directories(scenes SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(scenes PUBLIC raster shading textures glm::glm TBB::tbb nlohmann_json::nlohmann_json
                      PRIVATE OpenImageIO::OpenImageIO tinyobjloader::tinyobjloader draco::draco)

add_executable(raster-render src/main.cpp)
shaderlab_executable(raster-render INSTALL)
target_link_libraries(raster-render PRIVATE scenes metrics CLI11::CLI11 OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
# --version and --stats: the project version and the git commit at configure time
# ("unknown" outside a git checkout or without git)
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE RASTER_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _git_rc ERROR_QUIET)
if(NOT _git_rc EQUAL 0 OR RASTER_GIT_COMMIT STREQUAL "")
  set(RASTER_GIT_COMMIT "unknown")
endif()
target_compile_definitions(raster-render PRIVATE "RASTER_VERSION=\"${shaderlab_raster_VERSION}\""
                                                 "RASTER_GIT_COMMIT=\"${RASTER_GIT_COMMIT}\"")
