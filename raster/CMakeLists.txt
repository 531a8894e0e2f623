# raster: clip-space triangles and lines in, pixels out. Depends on lanes only.
file(GLOB RASTER_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(raster ${RASTER_SOURCES})
shaderlab_library(raster)
target_link_libraries(raster PUBLIC lanes glm::glm TBB::tbb)
