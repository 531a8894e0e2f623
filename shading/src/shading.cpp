// Non-template parts of shading.
#include "lanes/lanes.h"
