// binning.h: the geometry stage after the vertex shader: triangles to per-tile lists.
//
// A draw's triangles are cut into fixed chunks of kChunkSize (the split does not
// depend on the threads). Each chunk, in parallel with the others, takes its
// triangles in order through: the index check and the non-finite drop, clipping
// against the guard band (clip.h), setup and culling (setup.h), and binning: each
// set-up triangle is listed in every tile its box touches. Tiles replay chunks in
// order, so every tile sees the triangles in submission order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "raster/clip.h"
#include "raster/framebuffer.h"
#include "raster/setup.h"

namespace raster {

/// Work unit size of the geometry stages; fixed so results do not depend on threads.
inline constexpr int kChunkSize = 512;

namespace detail {

/// Per-chunk bins: entries of tile t are items[offsets[t] .. offsets[t+1]).
struct Bins {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> items;
  void build(int num_tiles, std::span<const int32_t> boxes /* 4 per prim: tile x0,y0,x1,y1 */, int tiles_x) {
    offsets.assign(num_tiles + 1, 0);
    const size_t n = boxes.size() / 4;
    for (size_t i = 0; i < n; ++i)
      for (int ty = boxes[4 * i + 1]; ty <= boxes[4 * i + 3]; ++ty)
        for (int tx = boxes[4 * i]; tx <= boxes[4 * i + 2]; ++tx) ++offsets[ty * tiles_x + tx + 1];
    for (int t = 0; t < num_tiles; ++t) offsets[t + 1] += offsets[t];
    items.resize(offsets[num_tiles]);
    std::vector<uint32_t>& cursor = scratch_;
    cursor.assign(offsets.begin(), offsets.end() - 1);
    for (size_t i = 0; i < n; ++i)
      for (int ty = boxes[4 * i + 1]; ty <= boxes[4 * i + 3]; ++ty)
        for (int tx = boxes[4 * i]; tx <= boxes[4 * i + 2]; ++tx) items[cursor[ty * tiles_x + tx]++] = uint32_t(i);
  }

 private:
  std::vector<uint32_t> scratch_;
};

template <class Prim>
struct Chunk {
  std::vector<Prim> prims;
  std::vector<int32_t> boxes;
  Bins bins;
};

/// Appends the tile box of a primitive's pixel box (inclusive) to boxes.
inline void push_tile_box(std::vector<int32_t>& boxes, int minx, int miny, int maxx, int maxy) {
  boxes.push_back(minx / kTileSize);
  boxes.push_back(miny / kTileSize);
  boxes.push_back(maxx / kTileSize);
  boxes.push_back(maxy / kTileSize);
}

/// What bin_triangles dropped or clipped.
struct ChunkCounts {
  int64_t non_finite = 0;  ///< an index past the vertices, or a vertex with NaN or Inf
  int64_t clipped = 0;     ///< triangles that needed clipping
};

/// Where a chunk's triangles go: the target's size, the culling, the tile grid.
struct BinTarget {
  int width, height;
  CullMode cull;
  bool conservative;  ///< boxes for sample offsets (FrameOptions::sample_offsets)
  int tiles, tiles_x;
  int row_offset;  ///< Frame::row_offset: tile rows start this many rows above the image
};

/// Sets up one triangle (window-space vertices of S = 4 + N floats) into ch.
template <int N>
inline void emit_triangle(const float* const v[3], const BinTarget& bt, Chunk<TriSetup<N>>& ch) {
  TriSetup<N> t;
  if (!setup_triangle<N>(v, bt.width, bt.height, bt.cull, t, bt.conservative)) return;
  ch.prims.push_back(t);
  push_tile_box(ch.boxes, t.edge.minx, t.edge.miny + bt.row_offset, t.edge.maxx, t.edge.maxy + bt.row_offset);
}

/// Triangles t0..t1 of indices (three each) over verts (clip-space positions and
/// varyings, 4 + N floats per vertex) into ch, set up and binned.
template <int N>
ChunkCounts bin_triangles(std::span<const uint32_t> indices, size_t t0, size_t t1, std::span<const float> verts,
                          const BinTarget& bt, Chunk<TriSetup<N>>& ch) {
  constexpr int S = 4 + N;
  ch.prims.clear();
  ch.boxes.clear();
  ChunkCounts n;
  const GuardBand gb(bt.width, bt.height);
  const size_t nverts = verts.size() / S;
  float poly[kMaxClipVertices * S];
  for (size_t t = t0; t < t1; ++t) {
    const uint32_t i0 = indices[3 * t], i1 = indices[3 * t + 1], i2 = indices[3 * t + 2];
    if (i0 >= nverts || i1 >= nverts || i2 >= nverts) {
      ++n.non_finite;
      continue;
    }
    const float* v[3] = {&verts[size_t(i0) * S], &verts[size_t(i1) * S], &verts[size_t(i2) * S]};
    if (!finite_position(v[0]) || !finite_position(v[1]) || !finite_position(v[2])) {
      ++n.non_finite;
      continue;
    }
    const uint32_t o0 = gb.outcode(v[0]), o1 = gb.outcode(v[1]), o2 = gb.outcode(v[2]);
    if (o0 & o1 & o2) continue;  // entirely outside one plane
    if ((o0 | o1 | o2) == 0) {
      emit_triangle<N>(v, bt, ch);
      continue;
    }
    ++n.clipped;
    const int nv = clip_polygon(v[0], v[1], v[2], S, o0 | o1 | o2, gb, poly);
    for (int k = 1; k + 1 < nv; ++k) {
      const float* f[3] = {poly, poly + k * S, poly + (k + 1) * S};
      emit_triangle<N>(f, bt, ch);
    }
  }
  ch.bins.build(bt.tiles, ch.boxes, bt.tiles_x);
  return n;
}

}  // namespace detail

}  // namespace raster
