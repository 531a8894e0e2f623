# metrics: image differences (mean, RMS, PSNR, the 1/255 and 4/255 counts) and
# LDR-FLIP. Used by the command-line renderer's --compare, the benchmarks and the
# accuracy tests; knows nothing of scenes or of the rasterizer's pipeline (it takes
# the lane types from lanes/lanes.h and reads files through textures/image_io.h).
add_library(metrics src/compare.cpp)
shaderlab_library(metrics)
target_link_libraries(metrics PRIVATE lanes textures OpenImageIO::OpenImageIO TBB::tbb)
