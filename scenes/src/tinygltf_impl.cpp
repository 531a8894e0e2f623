// The tinygltf implementation, in the namespace tinygltf_local.h gives it.
#define TINYGLTF_IMPLEMENTATION
#include "tinygltf_local.h"
