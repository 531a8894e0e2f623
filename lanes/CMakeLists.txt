# lanes: the lane vocabulary (lanes/lanes.h, lanes/gather.h): the batch types of a
# width N, masks, the scalar and vector overloads, gathers and quad derivatives that
# every other library is written over. Header-only; depends on nothing of ours.
add_library(lanes INTERFACE)
shaderlab_library(lanes)
target_link_libraries(lanes INTERFACE raster_simd)
