// cubemap.cpp: cube-map storage, bordered mip levels, file I/O.
#include "textures/cubemap.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include "textures/image_io.h"

namespace textures {

glm::vec3 cube_face_direction(int face, float s, float t) {
  const float sc = 2.f * s - 1.f, tc = 2.f * t - 1.f;
  switch (face) {
    case kPX:
      return {1.f, -tc, -sc};
    case kNX:
      return {-1.f, -tc, sc};
    case kPY:
      return {sc, 1.f, tc};
    case kNY:
      return {sc, -1.f, -tc};
    case kPZ:
      return {sc, -tc, 1.f};
    default:
      return {-sc, -tc, -1.f};
  }
}

glm::vec2 cube_face_st(int face, glm::vec3 d) {
  float sc, tc, ma;
  switch (face) {
    case kPX:
      sc = -d.z, tc = -d.y, ma = d.x;
      break;
    case kNX:
      sc = d.z, tc = -d.y, ma = -d.x;
      break;
    case kPY:
      sc = d.x, tc = d.z, ma = d.y;
      break;
    case kNY:
      sc = d.x, tc = -d.z, ma = -d.y;
      break;
    case kPZ:
      sc = d.x, tc = -d.y, ma = d.z;
      break;
    default:
      sc = -d.x, tc = -d.y, ma = -d.z;
      break;
  }
  const float inv = 0.5f / std::abs(ma);
  return {sc * inv + 0.5f, tc * inv + 0.5f};
}

namespace {

/// Face and texel (nearest) of a direction, in double precision.
void locate(double x, double y, double z, int n, int& face, int& i, int& j) {
  const lanes::Vec3<double> d{x, y, z};
  const CubeCoord<double> c = cube_face_coord(d);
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
  levels_ = mipmaps ? mip_level_count(size, size) : 1;
  // lay out: level-major, then face; counted in 64 bits: the samplers address texels
  // with 32-bit offsets, which the largest sizes (16382..16384 with mips) exceed
  int64_t off = 0;
  int n = size;
  for (int l = 0; l < levels_; ++l) {
    size_[l] = n;
    for (int f = 0; f < 6; ++f) {
      offset_[f * kMaxLevels + l] = int32_t(std::min<int64_t>(off, INT32_MAX));
      off += int64_t(n + 2) * (n + 2);
    }
    n = std::max(1, n / 2);
  }
  if (off + 24 > INT32_MAX)
    throw std::invalid_argument("cube map face size " + std::to_string(size) + " needs " + std::to_string(off) +
                                " texels, more than the 2^31 - 1 the samplers address");
  for (int l = levels_; l < kMaxLevels; ++l) {
    size_[l] = size_[levels_ - 1];
    for (int f = 0; f < 6; ++f) offset_[f * kMaxLevels + l] = offset_[f * kMaxLevels + levels_ - 1];
  }
  // + 24: lanes::window_pairs loads 8 texels from a footprint's first column and
  // prefetches 16 texels further on (the prefetch address stays inside the buffer)
  data_.assign(size_t(off) + 24, pack_rgba8(0, 0, 0, 255));

  // border tables: each border texel's centre, on the face plane extended by one texel,
  // projected back onto the cube lands on the nearest texel of the neighbouring face
  edge_copies_.resize(levels_);
  corner_averages_.resize(levels_);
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
          case kPX:
            d[0] = 1;
            d[1] = -tc;
            d[2] = -sc;
            break;
          case kNX:
            d[0] = -1;
            d[1] = -tc;
            d[2] = sc;
            break;
          case kPY:
            d[0] = sc;
            d[1] = 1;
            d[2] = tc;
            break;
          case kNY:
            d[0] = sc;
            d[1] = -1;
            d[2] = -tc;
            break;
          case kPZ:
            d[0] = sc;
            d[1] = -tc;
            d[2] = 1;
            break;
          default:
            d[0] = -sc;
            d[1] = -tc;
            d[2] = -1;
            break;
        }
        int g, i, j;
        locate(d[0], d[1], d[2], m, g, i, j);
        return index(g, i, j);
      };
      for (int k = 0; k < m; ++k) {
        edge_copies_[l].push_back({index(f, -1, k), source(-1, k)});
        edge_copies_[l].push_back({index(f, m, k), source(m, k)});
        edge_copies_[l].push_back({index(f, k, -1), source(k, -1)});
        edge_copies_[l].push_back({index(f, k, m), source(k, m)});
      }
      for (int ci = 0; ci < 2; ++ci)
        for (int cj = 0; cj < 2; ++cj) {
          const int bi = ci ? m : -1, bj = cj ? m : -1;        // border corner
          const int ii = ci ? m - 1 : 0, jj = cj ? m - 1 : 0;  // interior corner
          corner_averages_[l].push_back({index(f, bi, bj), index(f, ii, jj), source(bi, jj), source(ii, bj)});
        }
    }
  }
}

void CubeMap::set_face(int face, const uint32_t* texels, size_t stride, bool flip_rows) {
  if (face < 0 || face > 5) throw std::invalid_argument("CubeMap::set_face: face " + std::to_string(face));
  const int n = size_[0];
  uint32_t* dst = face_texels(face, 0);
  const size_t ds = size_t(row_stride(0));
  const auto row = [&](int j) {
    const uint32_t* s = texels + size_t(flip_rows ? n - 1 - j : j) * stride;
    std::copy_n(s, n, dst + size_t(j) * ds);
  };
  if (n >= 128)
    tbb::parallel_for(0, n, row);
  else
    for (int j = 0; j < n; ++j) row(j);
}

void CubeMap::fill_borders(int level) {
  uint32_t* d = data_.data();
  for (const auto& e : edge_copies_[level]) d[e[0]] = d[e[1]];
  for (const auto& c : corner_averages_[level]) d[c[0]] = average3(d[c[1]], d[c[2]], d[c[3]]);
}

void CubeMap::build_mips(int first_level, int last_level) {
  if (empty()) return;
  if (last_level < 0 || last_level >= levels_) last_level = levels_ - 1;
  first_level = std::max(first_level, 1);
  fill_borders(first_level - 1);
  for (int l = first_level; l <= last_level; ++l) {
    // each face: 2x2 box of the interior of the level above (rows in parallel inside)
    tbb::parallel_for(0, 6, [&](int f) {
      downsample_rgba8(face_texels(f, l - 1), size_[l - 1], size_[l - 1], size_t(row_stride(l - 1)), face_texels(f, l),
                       size_[l], size_[l], size_t(row_stride(l)));
    });
    fill_borders(l);
  }
}

CubeMap CubeMap::from_faces(const std::array<const uint32_t*, 6>& faces, int size, bool flip_rows, bool mipmaps) {
  CubeMap c(size, mipmaps);
  for (int f = 0; f < 6; ++f) c.set_face(f, faces[f], size_t(size), flip_rows);
  c.build_mips();
  return c;
}

CubeMap load_cube_map(const std::string& directory, bool mipmaps) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(directory, ec);
  if (!fs::exists(st)) throw std::runtime_error("cube map '" + directory + "': directory does not exist");
  if (!fs::is_directory(st)) throw std::runtime_error("cube map '" + directory + "': not a directory");
  std::array<std::string, 6> paths;
  for (const auto& entry : fs::directory_iterator(directory, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string stem = entry.path().stem().string();
    for (int f = 0; f < 6; ++f) {
      if (stem != kCubeFaceNames[f]) continue;
      if (!paths[f].empty()) {  // two candidates (px.png and px.tif): no silent choice
        std::string a = paths[f], b = entry.path().string();
        if (b < a) std::swap(a, b);
        throw std::runtime_error("cube map '" + directory + "': two files for face " + kCubeFaceNames[f] + ", '" + a +
                                 "' and '" + b + "' (keep one)");
      }
      paths[f] = entry.path().string();
    }
  }
  if (ec) throw std::runtime_error("cube map '" + directory + "': " + ec.message());
  std::array<ImageRgba8, 6> img;
  for (int f = 0; f < 6; ++f) {
    if (paths[f].empty())
      throw std::runtime_error("cube map '" + directory + "': no image file for face " + kCubeFaceNames[f]);
    img[f] = read_image_rgba8(paths[f]);
    if (img[f].width != img[f].height)
      throw std::runtime_error("cube map face '" + paths[f] + "': not square (" + std::to_string(img[f].width) + "x" +
                               std::to_string(img[f].height) + ")");
    if (img[f].width != img[0].width)
      throw std::runtime_error("cube map face '" + paths[f] + "': size " + std::to_string(img[f].width) +
                               " differs from face px (" + std::to_string(img[0].width) + ")");
  }
  std::array<const uint32_t*, 6> faces;
  for (int f = 0; f < 6; ++f) faces[f] = img[f].texels.data();
  return CubeMap::from_faces(faces, img[0].width, false, mipmaps);
}

void save_cube_map(const CubeMap& cube, int level, const std::string& directory) {
  if (cube.empty() || level < 0 || level >= cube.levels())
    throw std::runtime_error("cube map '" + directory + "': no level " + std::to_string(level) + " to save");
  std::filesystem::create_directories(directory);
  const int n = cube.size(level);
  std::vector<uint32_t> px(size_t(n) * n);
  for (int f = 0; f < 6; ++f) {
    for (int j = 0; j < n; ++j)
      std::copy_n(cube.face_texels(f, level) + size_t(j) * cube.row_stride(level), n, &px[size_t(j) * n]);
    write_image_rgba8(directory + "/" + kCubeFaceNames[f] + ".png", n, n, px.data(), 4);
  }
}

void resample_cube_face(const CubeMap& c, const Sampler& smp, int face, float s0, float ds, float t0, float dt,
                        uint32_t* out, int width, int height, size_t stride, bool opaque) {
  using F = lanes::vfloat;
  using I = lanes::vint;
  constexpr int W = lanes::kLanes;
  if (smp.filter == Filter::kNearest) throw std::invalid_argument("resample_cube_face: Nearest is not resampled");
  if (!std::isfinite(s0) || !std::isfinite(ds) || !std::isfinite(t0) || !std::isfinite(dt))
    throw std::invalid_argument("resample_cube_face: a coordinate or step is not finite");
  if (c.empty() || width <= 0 || height <= 0) return;
  face = std::clamp(face, 0, 5);
  // sample_cube_face's level pair and blend for derivatives (ds, 0), (0, dt), computed
  // on a batch as there
  int level[2] = {0, 0};
  float blend = 0.f;
  if (smp.filter == Filter::kTrilinear) {
    const float n2 = float(c.size(0)) * float(c.size(0));
    const F lod = detail::lod_of_rho2(F(n2) * lanes::max(F(ds) * F(ds), F(dt) * F(dt)), smp.fast_log2);
    const float max_l = std::min(float(c.levels() - 1), std::max(smp.max_lod, 0.f));
    const F lam = lanes::clamp(lod, F(0.f), F(max_l));
    const F l0 = lanes::floor(lam);
    blend = (lam - l0).get(0);
    level[0] = int(l0.get(0));
    level[1] = std::min(level[0] + 1, int(max_l));
  }
  const int nlevels = blend > 0.f ? 2 : 1;
  const int wp = (width + W - 1) / W * W;
  // per level: the columns' texel pairs and weights, two filtered rows (planar RGBA)
  struct Level {
    const int32_t* base;  // texel (-1, -1): index 0 of the bordered layout
    int32_t row_stride;
    float size;
    std::vector<int32_t> x0;
    std::vector<float> fx;
    // per packet of W columns: the first texel of a window of W + 1 holding every
    // pair it reads (the pair of a column at x0 - window, x0 - window + 1), or -1:
    // wider than that, or running past the level's last texel (gathers then)
    std::vector<int32_t> window;
    std::vector<float> rows[2];  // 4 planes of wp
    int row_of[2] = {-1, -1};
  };
  Level lv[2];
  for (int k = 0; k < nlevels; ++k) {
    Level& L = lv[k];
    L.base = c.texels() + c.offset_table()[face * kMaxLevels + level[k]];
    L.row_stride = c.row_stride(level[k]);
    L.size = float(c.size(level[k]));
    L.x0.assign(size_t(wp), 0);
    L.fx.assign(size_t(wp), 0.f);
    for (int i = 0; i < width; ++i) {
      // +0.5 = -0.5 to texel centres, +1 for the border (as cube_bilinear_at)
      const float x = std::fma(std::fma(float(i), ds, s0), L.size, 0.5f);
      const float xf = std::min(std::max(std::floor(x), 0.f), L.size);
      L.x0[size_t(i)] = int32_t(xf);
      L.fx[size_t(i)] = std::clamp(x - xf, 0.f, 1.f);
    }
    L.window.assign(size_t(wp / W), -1);
    for (int i = 0; i < wp; i += W) {
      const int last = std::min(i + W, width) - 1;  // x0 is monotonic in i
      const int32_t lo = std::min(L.x0[size_t(i)], L.x0[size_t(last)]),
                    hi = std::max(L.x0[size_t(i)], L.x0[size_t(last)]);
      const size_t texels = size_t(L.row_stride) * size_t(L.row_stride);  // of the bordered face level
      if (hi - lo < W && size_t(L.row_stride - 1) * size_t(L.row_stride) + size_t(lo) + W + 1 <= texels)
        L.window[size_t(i / W)] = lo;
    }
    for (auto& r : L.rows) r.assign(size_t(4 * wp), 0.f);
  }
  // row r of a level filtered along s into one of its two slots (not `keep`)
  const auto filtered = [&](Level& L, int r, int keep) -> const float* {
    for (int k = 0; k < 2; ++k)
      if (L.row_of[k] == r) return L.rows[k].data();
    const int k = keep == 0 ? 1 : 0;
    float* h = L.rows[k].data();
    const int32_t* row = L.base + ptrdiff_t(r) * L.row_stride;
    for (int i = 0; i < wp; i += W) {
      const I x0 = I::load_unaligned(L.x0.data() + i);
      const F fx = F::load_unaligned(L.fx.data() + i);
      I a, b;
      const int32_t w0 = L.window[size_t(i / W)];
#if RASTER_LANES == 8 && defined(__AVX2__)
      if constexpr (W == 8) {  // (a non-template function: the preprocessor drops it at 16 lanes)
        if (w0 >= 0) {         // two row loads and permutes instead of two gathers
          const __m256i rel = _mm256_sub_epi32(x0, _mm256_set1_epi32(w0));
          a = _mm256_permutevar8x32_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + w0)), rel);
          b = _mm256_permutevar8x32_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + w0 + 1)), rel);
        } else {
          a = lanes::gather(row, x0), b = lanes::gather(row, x0 + I(1));
        }
      } else
#endif
      {
        (void)w0;
        a = lanes::gather(row, x0), b = lanes::gather(row, x0 + I(1));
      }
      lanes::fma(lanes::byte_of<F, 0>(b) - lanes::byte_of<F, 0>(a), fx, lanes::byte_of<F, 0>(a)).store_unaligned(h + i);
      lanes::fma(lanes::byte_of<F, 1>(b) - lanes::byte_of<F, 1>(a), fx, lanes::byte_of<F, 1>(a))
          .store_unaligned(h + wp + i);
      lanes::fma(lanes::byte_of<F, 2>(b) - lanes::byte_of<F, 2>(a), fx, lanes::byte_of<F, 2>(a))
          .store_unaligned(h + 2 * wp + i);
      if (!opaque)
        lanes::fma(lanes::byte_of<F, 3>(b) - lanes::byte_of<F, 3>(a), fx, lanes::byte_of<F, 3>(a))
            .store_unaligned(h + 3 * wp + i);
    }
    L.row_of[k] = r;
    return h;
  };
  const F k255(255.f);
  const int nch = opaque ? 3 : 4;
  for (int j = 0; j < height; ++j) {
    const float* top[2] = {};
    const float* bottom[2] = {};
    float fy[2] = {0.f, 0.f};
    for (int k = 0; k < nlevels; ++k) {
      Level& L = lv[k];
      const float y = std::fma(std::fma(float(j), dt, t0), L.size, 0.5f);
      const float yf = std::min(std::max(std::floor(y), 0.f), L.size);
      fy[k] = std::clamp(y - yf, 0.f, 1.f);
      const int r = int(yf);
      top[k] = filtered(L, r, -1);
      const int keep = L.row_of[0] == r ? 0 : 1;
      bottom[k] = filtered(L, r + 1, keep);
    }
    uint32_t* dst = out + size_t(j) * stride;
    for (int i = 0; i < wp; i += W) {
      F v[4];
      for (int ch = 0; ch < nch; ++ch) {
        const size_t o = size_t(ch) * size_t(wp) + size_t(i);
        const F a = F::load_unaligned(top[0] + o);
        v[ch] = lanes::fma(F::load_unaligned(bottom[0] + o) - a, F(fy[0]), a);
        if (nlevels == 2) {
          const F b0 = F::load_unaligned(top[1] + o);
          const F b = lanes::fma(F::load_unaligned(bottom[1] + o) - b0, F(fy[1]), b0);
          v[ch] = lanes::fma(b - v[ch], F(blend), v[ch]);
        }
      }
      // The per-lane lookup's to_rgba (/ 255), then a colour target's rounding:
      // trunc(fma(clamp(v / 255, 0, 1), 255, 0.5)). That is floor(v + 0.5) clamped to
      // [0, 255] unless v + 0.5 lies within 1e-4 of an integer (v / 255 * 255 moves v
      // by at most 255 * 2^-24 and the fma's rounding adds as much: 3e-5): those
      // packets, rare, take the division.
      const auto exact = [&](const F& x) {
        const F c = lanes::min(lanes::max(x / k255, F(0.f)), F(1.f));
        return xsimd::batch_cast<int32_t>(lanes::fma(c, k255, F(0.5f)));
      };
      I u[4];
      F k[4];
      auto near = lanes::vmask(false);
      for (int ch = 0; ch < nch; ++ch) {
        const F x = v[ch] + F(0.5f);
        k[ch] = lanes::floor(x);
        const F d = x - k[ch];
        near = near | (d < F(1e-4f)) | (d > F(1.f - 1e-4f));
      }
      const bool any_near = xsimd::any(near);
      for (int ch = 0; ch < nch; ++ch)
        u[ch] = any_near ? exact(v[ch]) : xsimd::batch_cast<int32_t>(lanes::min(lanes::max(k[ch], F(0.f)), k255));
      const I alpha = opaque ? I(255) : u[3];
      const I packed = u[0] | (u[1] << 8) | (u[2] << 16) | (alpha << 24);
      if (i + W <= width) {
        packed.store_unaligned(reinterpret_cast<int32_t*>(dst + i));
      } else {
        alignas(64) int32_t tmp[W];
        packed.store_aligned(tmp);
        std::memcpy(dst + i, tmp, sizeof(int32_t) * size_t(width - i));
      }
    }
  }
}

}  // namespace textures
