// Internal to the scenes library: tinygltf (Debian's libtinygltf-dev header) compiled
// into this library under its own namespace, shaderlab_tinygltf. Debian's libdraco.so
// exports a bundled tinygltf of another version and layout under the plain
// tinygltf:: names, and whichever shared library comes first in the link wins, so
// linking libtinygltf.so next to libdraco.so calls draco's copy with our objects.
// Renaming the namespace (the macro below, before the header) keeps ours apart
// whatever the link order; tinygltf_impl.cpp holds the implementation. Images are
// never decoded (no stb_image) and external images are never read.
#pragma once

#define tinygltf shaderlab_tinygltf
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>
