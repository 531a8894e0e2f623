// cubemap.cpp: cube-map storage, bordered mip levels, file I/O.
#include "textures/cubemap.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "textures/image_io.h"

namespace textures {

glm::vec3 cubeFaceDirection(int face, float s, float t) {
  const float sc = 2.f * s - 1.f, tc = 2.f * t - 1.f;
  switch (face) {
    case kPX: return {1.f, -tc, -sc};
    case kNX: return {-1.f, -tc, sc};
    case kPY: return {sc, 1.f, tc};
    case kNY: return {sc, -1.f, -tc};
    case kPZ: return {sc, -tc, 1.f};
    default: return {-sc, -tc, -1.f};
  }
}

glm::vec2 cubeFaceST(int face, glm::vec3 d) {
  float sc, tc, ma;
  switch (face) {
    case kPX: sc = -d.z, tc = -d.y, ma = d.x; break;
    case kNX: sc = d.z, tc = -d.y, ma = -d.x; break;
    case kPY: sc = d.x, tc = d.z, ma = d.y; break;
    case kNY: sc = d.x, tc = -d.z, ma = -d.y; break;
    case kPZ: sc = d.x, tc = -d.y, ma = d.z; break;
    default: sc = -d.x, tc = -d.y, ma = -d.z; break;
  }
  const float inv = 0.5f / std::abs(ma);
  return {sc * inv + 0.5f, tc * inv + 0.5f};
}

namespace {

/// Face and texel (nearest) of a direction, in double precision.
void locate(double x, double y, double z, int n, int& face, int& i, int& j) {
  const lanes::Vec3<double> d{x, y, z};
  const CubeCoord<double> c = cubeFaceCoord(d);
  face = int(c.face);
  i = std::clamp(int(std::floor(c.s * n)), 0, n - 1);
  j = std::clamp(int(std::floor(c.t * n)), 0, n - 1);
}

uint32_t average3(uint32_t a, uint32_t b, uint32_t c) {
  uint32_t out = 0;
  for (int k = 0; k < 4; ++k) {
    const uint32_t s = ((a >> (8 * k)) & 0xFF) + ((b >> (8 * k)) & 0xFF) + ((c >> (8 * k)) & 0xFF);
    out |= ((s + 1) / 3) << (8 * k);  // rounded to nearest
  }
  return out;
}

}  // namespace

CubeMap::CubeMap(int size, bool mipmaps) {
  if (size < 1 || size > kMaxTextureSize)
    throw std::invalid_argument("cube map face size " + std::to_string(size) + " outside [1, " +
                                std::to_string(kMaxTextureSize) + "]");
  levels_ = mipmaps ? mipLevelCount(size, size) : 1;
  // lay out: level-major, then face
  int32_t off = 0;
  int n = size;
  for (int l = 0; l < levels_; ++l) {
    size_[l] = n;
    for (int f = 0; f < 6; ++f) {
      offset_[f * kMaxLevels + l] = off;
      off += (n + 2) * (n + 2);
    }
    n = std::max(1, n / 2);
  }
  for (int l = levels_; l < kMaxLevels; ++l) {
    size_[l] = size_[levels_ - 1];
    for (int f = 0; f < 6; ++f) offset_[f * kMaxLevels + l] = offset_[f * kMaxLevels + levels_ - 1];
  }
  // + 24: lane::windowPairs loads 8 texels from a footprint's first column and
  // prefetches 16 texels further on (the prefetch address stays inside the buffer)
  data_.assign(size_t(off) + 24, packRgba8(0, 0, 0, 255));

  // border tables: each border texel's centre, on the face plane extended by one texel,
  // projected back onto the cube lands on the nearest texel of the neighbouring face
  edgeCopies_.resize(levels_);
  cornerAverages_.resize(levels_);
  for (int l = 0; l < levels_; ++l) {
    const int m = size_[l], stride = m + 2;
    for (int f = 0; f < 6; ++f) {
      const auto index = [&](int face, int i, int j) {
        return offset_[face * kMaxLevels + l] + (j + 1) * stride + (i + 1);
      };
      const auto source = [&](int bi, int bj) {
        const double sc = 2.0 * (bi + 0.5) / m - 1.0, tc = 2.0 * (bj + 0.5) / m - 1.0;
        double d[3];
        switch (f) {
          case kPX: d[0] = 1; d[1] = -tc; d[2] = -sc; break;
          case kNX: d[0] = -1; d[1] = -tc; d[2] = sc; break;
          case kPY: d[0] = sc; d[1] = 1; d[2] = tc; break;
          case kNY: d[0] = sc; d[1] = -1; d[2] = -tc; break;
          case kPZ: d[0] = sc; d[1] = -tc; d[2] = 1; break;
          default: d[0] = -sc; d[1] = -tc; d[2] = -1; break;
        }
        int g, i, j;
        locate(d[0], d[1], d[2], m, g, i, j);
        return index(g, i, j);
      };
      for (int k = 0; k < m; ++k) {
        edgeCopies_[l].push_back({index(f, -1, k), source(-1, k)});
        edgeCopies_[l].push_back({index(f, m, k), source(m, k)});
        edgeCopies_[l].push_back({index(f, k, -1), source(k, -1)});
        edgeCopies_[l].push_back({index(f, k, m), source(k, m)});
      }
      for (int ci = 0; ci < 2; ++ci)
        for (int cj = 0; cj < 2; ++cj) {
          const int bi = ci ? m : -1, bj = cj ? m : -1;   // border corner
          const int ii = ci ? m - 1 : 0, jj = cj ? m - 1 : 0;  // interior corner
          cornerAverages_[l].push_back({index(f, bi, bj), index(f, ii, jj), source(bi, jj), source(ii, bj)});
        }
    }
  }
}

void CubeMap::setFace(int face, const uint32_t* texels, size_t stride, bool flipRows) {
  if (face < 0 || face > 5) throw std::invalid_argument("CubeMap::setFace: face " + std::to_string(face));
  const int n = size_[0];
  uint32_t* dst = faceTexels(face, 0);
  const size_t ds = size_t(rowStride(0));
  const auto row = [&](int j) {
    const uint32_t* s = texels + size_t(flipRows ? n - 1 - j : j) * stride;
    std::copy_n(s, n, dst + size_t(j) * ds);
  };
  if (n >= 128)
    tbb::parallel_for(0, n, row);
  else
    for (int j = 0; j < n; ++j) row(j);
}

void CubeMap::fillBorders(int level) {
  uint32_t* d = data_.data();
  for (const auto& e : edgeCopies_[level]) d[e[0]] = d[e[1]];
  for (const auto& c : cornerAverages_[level]) d[c[0]] = average3(d[c[1]], d[c[2]], d[c[3]]);
}

void CubeMap::buildMips(int firstLevel, int lastLevel) {
  if (empty()) return;
  if (lastLevel < 0 || lastLevel >= levels_) lastLevel = levels_ - 1;
  firstLevel = std::max(firstLevel, 1);
  fillBorders(firstLevel - 1);
  for (int l = firstLevel; l <= lastLevel; ++l) {
    // each face: 2x2 box of the interior of the level above (rows in parallel inside)
    tbb::parallel_for(0, 6, [&](int f) {
      downsampleRgba8(faceTexels(f, l - 1), size_[l - 1], size_[l - 1], size_t(rowStride(l - 1)),
                      faceTexels(f, l), size_[l], size_[l], size_t(rowStride(l)));
    });
    fillBorders(l);
  }
}

CubeMap CubeMap::fromFaces(const std::array<const uint32_t*, 6>& faces, int size, bool flipRows, bool mipmaps) {
  CubeMap c(size, mipmaps);
  for (int f = 0; f < 6; ++f) c.setFace(f, faces[f], size_t(size), flipRows);
  c.buildMips();
  return c;
}

CubeMap loadCubeMap(const std::string& directory, bool mipmaps) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(directory, ec))
    throw std::runtime_error("cube map '" + directory + "': not a directory");
  std::array<std::string, 6> paths;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string stem = entry.path().stem().string();
    for (int f = 0; f < 6; ++f)
      if (stem == kCubeFaceNames[f] && paths[f].empty()) paths[f] = entry.path().string();
  }
  std::array<ImageRgba8, 6> img;
  for (int f = 0; f < 6; ++f) {
    if (paths[f].empty())
      throw std::runtime_error("cube map '" + directory + "': no image file for face " + kCubeFaceNames[f]);
    img[f] = readImageRgba8(paths[f]);
    if (img[f].width != img[f].height)
      throw std::runtime_error("cube map face '" + paths[f] + "': not square (" + std::to_string(img[f].width) +
                               "x" + std::to_string(img[f].height) + ")");
    if (img[f].width != img[0].width)
      throw std::runtime_error("cube map face '" + paths[f] + "': size " + std::to_string(img[f].width) +
                               " differs from face px (" + std::to_string(img[0].width) + ")");
  }
  std::array<const uint32_t*, 6> faces;
  for (int f = 0; f < 6; ++f) faces[f] = img[f].texels.data();
  return CubeMap::fromFaces(faces, img[0].width, false, mipmaps);
}

void saveCubeMap(const CubeMap& cube, int level, const std::string& directory) {
  if (cube.empty() || level < 0 || level >= cube.levels())
    throw std::runtime_error("cube map '" + directory + "': no level " + std::to_string(level) + " to save");
  std::filesystem::create_directories(directory);
  const int n = cube.size(level);
  std::vector<uint32_t> px(size_t(n) * n);
  for (int f = 0; f < 6; ++f) {
    for (int j = 0; j < n; ++j)
      std::copy_n(cube.faceTexels(f, level) + size_t(j) * cube.rowStride(level), n, &px[size_t(j) * n]);
    writeImageRgba8(directory + "/" + kCubeFaceNames[f] + ".png", n, n, px.data(), 4);
  }
}

}  // namespace textures
