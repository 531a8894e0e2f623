# textures: images, mip chains, samplers, cube maps, procedural textures, image I/O.
# Depends on lanes only.
file(GLOB TEXTURES_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(textures ${TEXTURES_SOURCES})
shaderlab_library(textures)
target_link_libraries(textures PUBLIC lanes glm::glm TBB::tbb PRIVATE OpenImageIO::OpenImageIO)
