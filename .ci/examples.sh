#!/usr/bin/env bash
# examples.sh: the project used as a library, the three ways README describes.
#
#   .ci/examples.sh [BUILD_DIR]     # default: build/ (configured and built if needed)
#
# 1. installs BUILD_DIR to a temporary prefix and checks the layout (raster-render,
#    the libraries, headers under include/shaderlab, the CMake package, the .pc file);
# 2. configures and builds examples/render_frame and examples/custom_shader against
#    that prefix (find_package(ShaderlabRaster), CMAKE_PREFIX_PATH) and runs them:
#    render_frame's PNG must equal the installed raster-render's byte for byte for
#    each case below; custom_shader must write a PNG;
# 3. compiles custom_shader a second time with nothing but pkg-config's flags
#    (shaderlab-raster.pc) and checks it writes the same bytes;
# 4. a throwaway project add_subdirectory()s the source tree (no build type, no
#    options): no test or benchmark targets, no build type forced on the parent, none
#    of our flags on a parent target that does not link us; it builds and runs a
#    small program on ShaderlabRaster::raster from the tree (SUBPROJECT=full: also
#    custom_shader on ShaderlabRaster::scenes).
# Exits non-zero on the first failure. Environment: JOBS (default 2), KEEP=1 keeps
# the temporary directory, SUBPROJECT=0 skips step 4, SUBPROJECT=full builds all of it.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$(realpath -m "${1:-$ROOT/build}")"
JOBS="${JOBS:-2}"
SUBPROJECT="${SUBPROJECT:-1}"
TMP="$(mktemp -d /tmp/shaderlab-examples.XXXXXX)"
PREFIX="$TMP/prefix"
if [ "${KEEP:-0}" = 1 ]; then echo "keeping $TMP"; else trap 'rm -rf "$TMP"' EXIT; fi
t_start=$SECONDS

fail() { echo "examples.sh: FAILED: $*" >&2; exit 1; }
step() { echo "=== $* ($((SECONDS - t_start)) s)"; }
run_logged() {  # run_logged LOG COMMAND...: quiet unless it fails
  local log="$1"; shift
  "$@" > "$log" 2>&1 || { cat "$log"; fail "$*"; }
}

# --- the project, built and installed -------------------------------------------
if [ ! -f "$BUILD/CMakeCache.txt" ]; then
  step "configure $BUILD"
  run_logged "$TMP/configure.log" cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DRASTER_BUILD_TESTS=OFF -DRASTER_BUILD_BENCH=OFF
fi
step "build $BUILD"
run_logged "$TMP/build.log" cmake --build "$BUILD" -j"$JOBS"
step "install to $PREFIX"
run_logged "$TMP/install.log" cmake --install "$BUILD" --prefix "$PREFIX"
for f in bin/raster-render include/shaderlab/raster/pipeline.h include/shaderlab/lanes/lanes.h \
         include/shaderlab/shading/toon.h include/shaderlab/scenes/scene.h \
         lib/cmake/ShaderlabRaster/ShaderlabRasterConfig.cmake \
         lib/cmake/ShaderlabRaster/ShaderlabRasterConfigVersion.cmake \
         lib/cmake/ShaderlabRaster/ShaderlabRasterTargets.cmake lib/pkgconfig/shaderlab-raster.pc; do
  [ -e "$PREFIX/$f" ] || fail "not installed: $f"
done
for lib in raster metrics textures shading scenes; do
  ls "$PREFIX"/lib/libshaderlab-$lib.* > /dev/null 2>&1 || fail "not installed: lib/libshaderlab-$lib"
done

# --- the examples against the installed package ---------------------------------
for ex in render_frame custom_shader; do
  step "example $ex: configure and build against the prefix"
  run_logged "$TMP/$ex.configure.log" cmake -S "$ROOT/examples/$ex" -B "$TMP/$ex" -G Ninja \
    -DCMAKE_PREFIX_PATH="$PREFIX"
  run_logged "$TMP/$ex.build.log" cmake --build "$TMP/$ex" -j"$JOBS"
done

step "render_frame against raster-render"
# scene time width height
for c in "toon 1.0 320 180" "env 2.5 256 144" "bump 0 200 120"; do
  read -r scene t w h <<< "$c"
  cli="$TMP/cli-$scene.png" lib="$TMP/lib-$scene.png"
  "$PREFIX/bin/raster-render" --scene "$scene" --time "$t" --width "$w" --height "$h" --out "$cli" > /dev/null
  "$TMP/render_frame/render_frame" "$scene" "$t" "$w" "$h" "$lib"
  cmp "$cli" "$lib" || fail "render_frame $c differs from raster-render"
  echo "  $scene t=$t ${w}x$h: same bytes"
done

is_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; }
step "custom_shader"
"$TMP/custom_shader/custom_shader" "$TMP/custom.png" 320 240
is_png "$TMP/custom.png" || fail "custom_shader wrote no PNG"

# --- pkg-config -------------------------------------------------------------------
step "custom_shader through pkg-config"
export PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig${PKG_CONFIG_PATH:+:$PKG_CONFIG_PATH}"
pc_flags="$(pkg-config --cflags --libs shaderlab-raster)" || fail "pkg-config shaderlab-raster"
echo "  $pc_flags"
# shellcheck disable=SC2086  # the flags are meant to be split
c++ -O3 -DNDEBUG "$ROOT/examples/custom_shader/main.cpp" -o "$TMP/custom_shader_pc" $pc_flags \
  || fail "compile with pkg-config's flags"
"$TMP/custom_shader_pc" "$TMP/custom_pc.png" 320 240 > /dev/null
cmp "$TMP/custom.png" "$TMP/custom_pc.png" || fail "the pkg-config build draws another image"

# --- as a subproject ------------------------------------------------------------
# The parent builds a small program on ShaderlabRaster::raster (seconds, unoptimized);
# SUBPROJECT=full also builds custom_shader on ShaderlabRaster::scenes (every
# library, about a minute and a half more on 2 cores).
if [ "$SUBPROJECT" != 0 ]; then
  step "subproject: add_subdirectory() of the source tree"
  mkdir -p "$TMP/parent"
  echo 'int main() { return 0; }' > "$TMP/parent/plain.cpp"
  cat > "$TMP/parent/triangle.cpp" <<'EOF'
// Half of a 64x64 image covered by one triangle, through ShaderlabRaster::raster.
#include <cstdio>
#include <span>
#include <vector>

#include "raster/pipeline.h"

struct Red {
  struct Vertex {
    float x, y, z, w;
  };
  static constexpr int kVaryings = 0;
  static constexpr int kDerivatives = 0;
  void vertex(const Vertex& in, float clip[4], float*) const {
    clip[0] = in.x, clip[1] = in.y, clip[2] = in.z, clip[3] = in.w;
  }
  template <class F>
  struct Out {
    F r, g, b, a;
  };
  template <class F>
  Out<F> fragment(const F*, const F*, const F*) const {
    return {F(1.f), F(0.f), F(0.f), F(1.f)};
  }
};

int main() {
  std::vector<uint32_t> rgba(64 * 64);
  std::vector<float> depth(64 * 64);
  raster::RenderTarget target;
  target.width = target.height = 64;
  target.rgba8 = rgba.data();
  target.depth = depth.data();
  raster::Renderer renderer(1);
  raster::Frame frame;
  frame.begin(target, raster::ClearValues{});
  const std::vector<Red::Vertex> v = {{-1.f, -1.f, 0.f, 1.f}, {1.f, -1.f, 0.f, 1.f}, {-1.f, 1.f, 0.f, 1.f}};
  const std::vector<uint32_t> idx = {0, 1, 2};
  raster::DrawState st;
  st.cull = raster::CullMode::kNone;
  frame.draw(renderer, Red{}, std::span(v), std::span(idx), st);
  frame.render(renderer);
  int red = 0;
  for (uint32_t p : rgba) red += (p & 0xffu) == 0xffu;
  std::printf("  subproject triangle: %d red pixels\n", red);
  return red >= 64 * 63 / 2 && red <= 64 * 65 / 2 ? 0 : 1;  // below the diagonal, and its ties
}
EOF
  cat > "$TMP/parent/CMakeLists.txt" <<EOF
cmake_minimum_required(VERSION 3.20)
project(parent LANGUAGES CXX)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_EXTENSIONS OFF)  # ISO C++, as README advises consumers
add_subdirectory("$ROOT" shaderlab)
foreach(t test_raster test_scenes bench_scenes)
  if(TARGET \${t})
    message(FATAL_ERROR "subproject defines \${t} by default")
  endif()
endforeach()
if(NOT "\$CACHE{CMAKE_BUILD_TYPE}" STREQUAL "")
  message(FATAL_ERROR "subproject forced CMAKE_BUILD_TYPE=\$CACHE{CMAKE_BUILD_TYPE}")
endif()
add_executable(plain plain.cpp)  # links nothing of ours
add_executable(triangle triangle.cpp)
target_link_libraries(triangle PRIVATE ShaderlabRaster::raster)
add_executable(custom_shader "$ROOT/examples/custom_shader/main.cpp")
target_link_libraries(custom_shader PRIVATE ShaderlabRaster::scenes)
EOF
  run_logged "$TMP/parent.configure.log" cmake -S "$TMP/parent" -B "$TMP/parent/build" -G Ninja
  # plain.cpp's command: none of our warnings, ISA or sanitizer flags
  plain_cmd="$(grep '"command": .*/plain.cpp' "$TMP/parent/build/compile_commands.json")" \
    || fail "no compile command for plain.cpp"
  if grep -Eq -- '-march|-Wall|-fsanitize|RASTER_LANES' <<< "$plain_cmd"; then
    fail "our flags reach a parent target: $plain_cmd"
  fi
  targets=(plain triangle)
  if [ "$SUBPROJECT" = full ]; then targets+=(custom_shader); fi
  run_logged "$TMP/parent.build.log" cmake --build "$TMP/parent/build" -j"$JOBS" --target "${targets[@]}"
  "$TMP/parent/build/triangle" || fail "subproject triangle"
  if [ "$SUBPROJECT" = full ]; then
    "$TMP/parent/build/custom_shader" "$TMP/custom_sub.png" 320 240 > /dev/null
    is_png "$TMP/custom_sub.png" || fail "subproject custom_shader wrote no PNG"
    if cmp -s "$TMP/custom.png" "$TMP/custom_sub.png"; then
      echo "  subproject custom_shader (unoptimized): the same bytes as the installed build's"
    else
      echo "  subproject custom_shader (unoptimized): another image than the installed build's (not checked)"
    fi
  fi
fi

step "all example checks passed"
