// Tests of the image comparison metrics and LDR-FLIP (metrics/compare.h).
#include <OpenImageIO/imagebuf.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "metrics/compare.h"

namespace {

namespace fs = std::filesystem;
using metrics::compare_images;
using metrics::flip_ldr;

/// Interleaved RGB float image.
struct Rgb {
  int w, h;
  std::vector<float> v;
  Rgb(int w_, int h_, float fill = 0.0f) : w(w_), h(h_), v(size_t(w_) * h_ * 3, fill) {}
  float& at(int x, int y, int c) { return v[(size_t(y) * w + x) * 3 + c]; }
  float at(int x, int y, int c) const { return v[(size_t(y) * w + x) * 3 + c]; }
};

/// A test picture quantized to 8 bits: colour gradients, a disc and a few hard edges.
Rgb picture(int w, int h) {
  Rgb img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float u = float(x) / w, t = float(y) / h;
      float r = 0.2f + 0.6f * u, g = 0.3f + 0.5f * t, b = 0.5f + 0.3f * std::sin(6.0f * u + 3.0f * t);
      const float dx = u - 0.5f, dy = t - 0.5f;
      if (dx * dx + dy * dy < 0.05f) r = 0.9f, g = 0.8f, b = 0.1f;
      if ((x / 16 + y / 16) % 5 == 0) r *= 0.3f, g *= 0.3f, b *= 0.3f;
      const float c[3] = {r, g, b};
      for (int k = 0; k < 3; ++k) img.at(x, y, k) = std::round(std::clamp(c[k], 0.0f, 1.0f) * 255.0f) / 255.0f;
    }
  return img;
}

Rgb add_noise(const Rgb& src, float amplitude, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
  Rgb out = src;
  for (float& v : out.v) v = std::clamp(v + amplitude * dist(rng), 0.0f, 1.0f);
  return out;
}

double flip(const Rgb& a, const Rgb& b) { return flip_ldr(a.v.data(), b.v.data(), a.w, a.h); }

/// A per-test temporary directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("metrics_compare_" + std::to_string(::getpid()) + "_" + info->name());
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

/// Writes img with OIIO as `type` (UINT8 for PNG, FLOAT for EXR), with an opaque alpha channel.
void write(const std::string& path, const Rgb& img, OIIO::TypeDesc type) {
  OIIO::ImageSpec spec(img.w, img.h, 4, OIIO::TypeDesc::FLOAT);
  std::vector<float> rgba(size_t(img.w) * img.h * 4, 1.0f);
  for (size_t i = 0; i < size_t(img.w) * img.h; ++i)
    for (int c = 0; c < 3; ++c) rgba[4 * i + c] = img.v[3 * i + c];
  OIIO::ImageBuf buf(spec, rgba.data());
  ASSERT_TRUE(buf.write(path, type)) << buf.geterror();
}

// Comparing an image with itself: every difference is zero, PSNR is infinite
// (null in JSON) and FLIP is exactly zero.
TEST(Compare, IdenticalImagesGiveZero) {
  const Rgb a = add_noise(picture(96, 64), 0.1f, 1);
  const metrics::ImageDiff d = compare_images(a.v.data(), a.v.data(), a.w, a.h);
  EXPECT_EQ(d.width, 96);
  EXPECT_EQ(d.height, 64);
  EXPECT_EQ(d.channels, 3);
  EXPECT_EQ(d.mean_abs, 0.0);
  EXPECT_EQ(d.rms, 0.0);
  EXPECT_EQ(d.max_abs, 0.0);
  EXPECT_TRUE(std::isinf(d.psnr) && d.psnr > 0);
  EXPECT_EQ(d.pixels_over_1, 0);
  EXPECT_EQ(d.pixels_over_4, 0);
  EXPECT_EQ(d.frac_within_1, 1.0);
  EXPECT_EQ(d.frac_within_4, 1.0);
  EXPECT_EQ(d.flip_mean, 0.0);

  // a separate copy (not the same pointer) gives the same
  const Rgb b = a;
  std::vector<float> map;
  EXPECT_EQ(flip_ldr(a.v.data(), b.v.data(), a.w, a.h, 67.0, &map), 0.0);
  ASSERT_EQ(map.size(), size_t(a.w) * a.h);
  for (float e : map) ASSERT_EQ(e, 0.0f);
}

// One pixel three 8-bit levels brighter in one channel, through PNG files: it is
// over 1/255 but not over 4/255, and the maximum difference is 3/255.
TEST(Compare, SinglePixelThreeLevelsIsOverOneNotOverFour) {
  TempDir dir;
  const Rgb a = picture(40, 30);
  Rgb b = a;
  b.at(17, 11, 1) += 3.0f / 255.0f;
  write(dir.file("a.png"), a, OIIO::TypeDesc::UINT8);
  write(dir.file("b.png"), b, OIIO::TypeDesc::UINT8);
  const metrics::ImageDiff d = compare_images(dir.file("a.png"), dir.file("b.png"));
  EXPECT_EQ(d.pixels_over_1, 1);
  EXPECT_EQ(d.pixels_over_4, 0);
  EXPECT_NEAR(d.max_abs, 3.0 / 255.0, 1e-6);
  EXPECT_NEAR(d.frac_within_1, 1.0 - 1.0 / (40 * 30), 1e-12);
  EXPECT_EQ(d.frac_within_4, 1.0);
  EXPECT_NEAR(d.mean_abs, 3.0 / 255.0 / (40 * 30 * 3), 1e-9);
  EXPECT_GT(d.flip_mean, 0.0);

  // one level is not over 1/255; five levels are over 4/255
  Rgb c = a, e = a;
  c.at(3, 4, 0) += 1.0f / 255.0f;
  e.at(3, 4, 2) -= 5.0f / 255.0f;
  const metrics::ImageDiff dc = compare_images(a.v.data(), c.v.data(), a.w, a.h);
  const metrics::ImageDiff de = compare_images(a.v.data(), e.v.data(), a.w, a.h);
  EXPECT_EQ(dc.pixels_over_1, 0);
  EXPECT_EQ(de.pixels_over_1, 1);
  EXPECT_EQ(de.pixels_over_4, 1);
}

// A uniform offset d on every channel has RMS d and PSNR 20 log10(1 / d).
TEST(Compare, PsnrOfUniformOffsetMatchesFormula) {
  const float off = 0.02f;
  const Rgb a(32, 32, 0.5f), b(32, 32, 0.5f + off);
  const metrics::ImageDiff d = compare_images(a.v.data(), b.v.data(), a.w, a.h);
  const double exact = double(0.5f + off) - 0.5;
  EXPECT_NEAR(d.mean_abs, exact, 1e-9);
  EXPECT_NEAR(d.rms, exact, 1e-9);
  EXPECT_NEAR(d.max_abs, exact, 1e-9);
  EXPECT_NEAR(d.psnr, 20.0 * std::log10(1.0 / exact), 1e-6);
  EXPECT_NEAR(d.psnr, 33.9794, 1e-3);  // 20 log10(50)
  EXPECT_EQ(d.pixels_over_4, 32 * 32);
}

// FLIP does not depend on which image is the reference.
TEST(Flip, IsSymmetric) {
  const Rgb a = picture(128, 96);
  const Rgb b = add_noise(a, 0.15f, 7);
  const double ab = flip(a, b), ba = flip(b, a);
  std::printf("FLIP(a,b) = %.9f, FLIP(b,a) = %.9f, |diff| = %.3g\n", ab, ba, std::abs(ab - ba));
  RecordProperty("flip_ab", std::to_string(ab));
  RecordProperty("flip_ba", std::to_string(ba));
  EXPECT_GT(ab, 0.0);
  EXPECT_NEAR(ab, ba, 1e-6 * ab);
}

// More noise, more error: FLIP grows strictly with the noise amplitude.
TEST(Flip, IncreasesMonotonicallyWithNoiseAmplitude) {
  const Rgb a = picture(128, 96);
  double prev = 0.0;
  for (float amp : {0.005f, 0.01f, 0.02f, 0.05f, 0.1f, 0.2f, 0.4f}) {
    const double f = flip(a, add_noise(a, amp, 42));
    std::printf("noise %.3f -> FLIP %.5f\n", amp, f);
    EXPECT_GT(f, prev) << "amplitude " << amp;
    EXPECT_LE(f, 1.0);
    prev = f;
  }
}

// Swapping black and white is a gross error; a tiny blur is barely visible.
TEST(Flip, BlackWhiteSwapIsWorseThanTinyBlur) {
  const int w = 128, h = 96;
  Rgb checker(w, h), swapped(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = ((x / 8 + y / 8) % 2) ? 1.0f : 0.0f;
        checker.at(x, y, c) = v;
        swapped.at(x, y, c) = 1.0f - v;
      }
  // tiny blur: 1/16 of each 4-neighbour mixed into the picture
  const Rgb a = picture(w, h);
  Rgb blurred = a;
  for (int y = 1; y < h - 1; ++y)
    for (int x = 1; x < w - 1; ++x)
      for (int c = 0; c < 3; ++c)
        blurred.at(x, y, c) = 0.75f * a.at(x, y, c) +
                              (a.at(x - 1, y, c) + a.at(x + 1, y, c) + a.at(x, y - 1, c) + a.at(x, y + 1, c)) / 16.0f;
  const double fswap = flip(checker, swapped), fblur = flip(a, blurred);
  std::printf("FLIP swap %.5f, tiny blur %.5f\n", fswap, fblur);
  EXPECT_GT(fblur, 0.0);
  EXPECT_GT(fswap, 0.5);
  EXPECT_GT(fswap, 5.0 * fblur);
}

// A small constant colour shift is visible but minor. FLIP's colour term has no
// threshold and HyAB^0.7 is steep near zero: one 8-bit level in one channel, or
// in all three, stays below 0.05, while a chromatic shift of (2,-2,2) levels
// already gives about 0.08 at mid tones (a uniform grey 0.5 by hand: 0.080 for
// (2,-2,1)), so that one is only bounded loosely.
TEST(Flip, ConstantSmallColourOffsetIsSmall) {
  const Rgb a = picture(128, 96);
  auto shifted = [&](float r, float g, float b) {
    Rgb s = a;
    const float off[3] = {r / 255.0f, g / 255.0f, b / 255.0f};
    for (size_t i = 0; i < s.v.size(); ++i) s.v[i] = std::clamp(s.v[i] + off[i % 3], 0.0f, 1.0f);
    return s;
  };
  const double red = flip(a, shifted(1, 0, 0)), grey = flip(a, shifted(1, 1, 1));
  const double chroma = flip(a, shifted(2, -2, 2));
  std::printf("FLIP constant offset (1,0,0)/255: %.5f, (1,1,1)/255: %.5f, (2,-2,2)/255: %.5f\n", red, grey, chroma);
  EXPECT_GT(red, 0.0);
  EXPECT_LT(red, 0.05);
  EXPECT_GT(grey, 0.0);
  EXPECT_LT(grey, 0.05);
  EXPECT_GT(chroma, grey);
  EXPECT_LT(chroma, 0.15);
}

// The error map has one value in [0,1] per pixel and is largest at a changed pixel.
TEST(Flip, ErrorMapPeaksAtTheChange) {
  const Rgb a(64, 48, 0.5f);
  Rgb b = a;
  for (int c = 0; c < 3; ++c) b.at(30, 20, c) = 1.0f;
  std::vector<float> map;
  const double mean = flip_ldr(a.v.data(), b.v.data(), a.w, a.h, 67.0, &map);
  ASSERT_EQ(map.size(), size_t(64 * 48));
  size_t argmax = 0;
  double sum = 0.0;
  for (size_t i = 0; i < map.size(); ++i) {
    EXPECT_GE(map[i], 0.0f);
    EXPECT_LE(map[i], 1.0f);
    if (map[i] > map[argmax]) argmax = i;
    sum += map[i];
  }
  EXPECT_EQ(argmax, size_t(20 * 64 + 30));
  EXPECT_NEAR(sum / map.size(), mean, 1e-9);
  EXPECT_EQ(map[0], 0.0f);  // far from the change (beyond every filter radius)
}

// Rows are processed 8 pixels at a time, a ragged row ending with a packet that
// overlaps the previous one; on images that vary only vertically every column
// must get exactly the same error.
TEST(Flip, ScalarTailMatchesPackets) {
  const int w = 19, h = 40;  // two packets and one overlapping the second by 5 pixels
  Rgb a(w, h), b(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        a.at(x, y, c) = 0.1f + 0.02f * y + 0.1f * c;
        b.at(x, y, c) = a.at(x, y, c) + ((y % 7 == 3) ? 0.3f : 0.01f * c);
      }
  std::vector<float> map;
  flip_ldr(a.v.data(), b.v.data(), w, h, 67.0, &map);
  for (int y = 0; y < h; ++y)
    for (int x = 1; x < w; ++x) ASSERT_EQ(map[y * w + x], map[y * w]) << "x " << x << " y " << y;
  EXPECT_GT(map[3 * w], 0.1f);
}

// On uniform images the CSF filters (sum 1) keep the colour and the feature
// kernels (zero-sum) give 0, so every pixel's FLIP is the colour term alone:
// HyAB^0.7 of the Hunt-adjusted Lab colours remapped with cmax =
// HyAB(green, blue)^0.7 = 203.3017^0.7 = 41.27610 (pc 0.4, pt 0.95). The
// expected values were computed independently in double precision with the
// reference's sRGB -> XYZ matrix and white (0.950429, 1, 1.088900); Lindbloom's
// matrix (0.4124564, ...) gives 0.941723 for the third pair. Width 12 is a packet
// and an overlapping packet, width 5 the scalar path; a feature residue of
// 1e-8 (float kernel sums, or packet against scalar tail) would show as 1e-4.
TEST(Flip, UniformPairsFollowTheColourPipeline) {
  struct Case {
    int a[3], b[3];
    double flip;
  };
  const Case cases[] = {
      {{0, 0, 0}, {255, 255, 255}, 0.967379761},        // HyAB 100: 0.95 + 0.05 (100^0.7 - 0.4 cmax) / (0.6 cmax)
      {{0, 255, 0}, {0, 0, 255}, 1.0},                  // the pair that defines cmax
      {{19, 117, 181}, {220, 38, 38}, 0.941593270},     // above the bend, most sensitive to the matrix
      {{128, 128, 128}, {130, 126, 129}, 0.080566918},  // below the bend: 0.95 HyAB^0.7 / (0.4 cmax)
      {{128, 128, 128}, {64, 64, 64}, 0.570349025},
  };
  for (const Case& c : cases)
    for (int w : {12, 5}) {
      Rgb a(w, 10), b(w, 10);
      for (size_t i = 0; i < a.v.size(); ++i) {
        a.v[i] = c.a[i % 3] / 255.0f;
        b.v[i] = c.b[i % 3] / 255.0f;
      }
      std::vector<float> map;
      const double mean = flip_ldr(a.v.data(), b.v.data(), a.w, a.h, 67.0, &map);
      std::printf("uniform (%d,%d,%d) vs (%d,%d,%d), width %d: FLIP %.9f, expected %.9f\n", c.a[0], c.a[1], c.a[2],
                  c.b[0], c.b[1], c.b[2], w, mean, c.flip);
      double worst = 0.0, sum = 0.0;  // every pixel, not only the mean
      for (float e : map) worst = std::max(worst, std::abs(e - c.flip)), sum += e;
      EXPECT_NEAR(mean, c.flip, 2e-6) << c.a[0] << "," << c.a[1] << "," << c.a[2] << " width " << w;
      EXPECT_LT(worst, 2e-6) << c.a[0] << "," << c.a[1] << "," << c.a[2] << " width " << w;
      EXPECT_NEAR(sum / map.size(), mean, 1e-9);  // the overlapping packet is counted once
    }
}

TEST(Flip, DefaultViewingConditionsAre67PixelsPerDegree) {
  EXPECT_NEAR(metrics::pixels_per_degree(0.7, 0.7, 3840.0), 67.02, 0.01);
  // the default of flip_ldr is exactly those conditions (0.7 m from a 0.7 m wide 3840 px monitor)
  const Rgb a = picture(48, 40);
  const Rgb b = add_noise(a, 0.1f, 5);
  const double ppd = metrics::pixels_per_degree(0.7, 0.7, 3840.0);
  EXPECT_EQ(flip(a, b), flip_ldr(a.v.data(), b.v.data(), a.w, a.h, ppd));
}

TEST(Compare, MissingFileThrows) {
  TempDir dir;
  write(dir.file("a.png"), picture(8, 8), OIIO::TypeDesc::UINT8);
  EXPECT_THROW(compare_images(dir.file("a.png"), dir.file("missing.png")), std::runtime_error);
  EXPECT_THROW(compare_images(dir.file("missing.png"), dir.file("a.png")), std::runtime_error);
  try {
    compare_images(dir.file("a.png"), dir.file("missing.png"));
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
}

TEST(Compare, CorruptFileThrows) {
  TempDir dir;
  write(dir.file("a.png"), picture(8, 8), OIIO::TypeDesc::UINT8);
  std::ofstream(dir.file("bad.png"), std::ios::binary) << "\x89PNG\r\n\x1a\nthis is not a png";
  EXPECT_THROW(compare_images(dir.file("a.png"), dir.file("bad.png")), std::runtime_error);
}

TEST(Compare, SizeMismatchThrows) {
  TempDir dir;
  write(dir.file("a.png"), picture(8, 8), OIIO::TypeDesc::UINT8);
  write(dir.file("b.png"), picture(8, 6), OIIO::TypeDesc::UINT8);
  try {
    compare_images(dir.file("a.png"), dir.file("b.png"));
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("8x8"), std::string::npos) << msg;
    EXPECT_NE(msg.find("8x6"), std::string::npos) << msg;
  }
}

// The same 8-bit content written as PNG and as float EXR compares the same.
TEST(Compare, ExrAndPngGiveSameValues) {
  TempDir dir;
  const Rgb a = picture(64, 48);
  Rgb b = add_noise(a, 0.05f, 3);
  for (float& v : b.v) v = std::round(v * 255.0f) / 255.0f;  // on the 8-bit grid, exact in both files
  write(dir.file("a.png"), a, OIIO::TypeDesc::UINT8);
  write(dir.file("b.png"), b, OIIO::TypeDesc::UINT8);
  write(dir.file("a.exr"), a, OIIO::TypeDesc::FLOAT);
  write(dir.file("b.exr"), b, OIIO::TypeDesc::FLOAT);
  const metrics::ImageDiff p = compare_images(dir.file("a.png"), dir.file("b.png"));
  metrics::CompareOptions ldr;
  ldr.flip_mode = metrics::FlipMode::kLdr;  // two EXRs are HDR-FLIP by default (HdrFlip tests)
  const metrics::ImageDiff e = compare_images(dir.file("a.exr"), dir.file("b.exr"), ldr);
  EXPECT_GT(p.flip_mean, 0.0);
  EXPECT_EQ(p.width, e.width);
  EXPECT_EQ(p.height, e.height);
  EXPECT_NEAR(p.mean_abs, e.mean_abs, 1e-7);
  EXPECT_NEAR(p.rms, e.rms, 1e-7);
  EXPECT_NEAR(p.psnr, e.psnr, 1e-4);
  EXPECT_NEAR(p.max_abs, e.max_abs, 1e-7);
  EXPECT_EQ(p.pixels_over_1, e.pixels_over_1);
  EXPECT_EQ(p.pixels_over_4, e.pixels_over_4);
  EXPECT_NEAR(p.flip_mean, e.flip_mean, 1e-6);
  // and the files agree with the in-memory overload
  const metrics::ImageDiff m = compare_images(a.v.data(), b.v.data(), a.w, a.h);
  EXPECT_NEAR(m.rms, p.rms, 1e-7);
  EXPECT_NEAR(m.flip_mean, p.flip_mean, 1e-6);
}

// EXR values above 1 count as stored for the numeric metrics, clamped for FLIP.
TEST(Compare, ExrAboveOneIsClampedForFlipOnly) {
  const Rgb a(16, 16, 1.0f), b(16, 16, 3.0f);
  const metrics::ImageDiff d = compare_images(a.v.data(), b.v.data(), a.w, a.h);
  EXPECT_NEAR(d.max_abs, 2.0, 1e-9);
  EXPECT_EQ(d.flip_mean, 0.0);
}

TEST(Compare, JsonHasEveryField) {
  const Rgb a(4, 4, 0.5f), b(4, 4, 0.25f);
  const std::string j = metrics::to_json(compare_images(a.v.data(), b.v.data(), 4, 4));
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
  EXPECT_EQ(j.find('\n'), std::string::npos);
  for (const char* f : {"width", "height", "channels", "mean_abs", "rms", "psnr", "max_abs", "pixels_over_1",
                        "pixels_over_4", "frac_within_1", "frac_within_4", "flip_mean"}) {
    std::string key = "\"";
    key.append(f).append("\":");
    EXPECT_NE(j.find(key), std::string::npos) << f << " in " << j;
  }
  EXPECT_NE(j.find("\"pixels_over_4\":16"), std::string::npos) << j;
  // identical images: PSNR is infinite, written as the string "inf" (valid JSON)
  const std::string same = metrics::to_json(compare_images(a.v.data(), a.v.data(), 4, 4));
  EXPECT_NE(same.find("\"psnr\":\"inf\""), std::string::npos) << same;
}

// A NaN statistic is null, distinct from the "inf" of identical images.
TEST(Compare, JsonNanIsNullInfIsString) {
  metrics::ImageDiff d{};
  d.psnr = std::numeric_limits<double>::quiet_NaN();
  d.rms = std::numeric_limits<double>::quiet_NaN();
  const std::string j = metrics::to_json(d);
  EXPECT_NE(j.find("\"psnr\":null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"rms\":null"), std::string::npos) << j;
  d.psnr = std::numeric_limits<double>::infinity();
  EXPECT_NE(metrics::to_json(d).find("\"psnr\":\"inf\""), std::string::npos);
}

TEST(Compare, BadBuffersThrow) {
  const Rgb a(4, 4);
  EXPECT_THROW(compare_images(a.v.data(), nullptr, 4, 4), std::invalid_argument);
  EXPECT_THROW(flip_ldr(a.v.data(), a.v.data(), 0, 4), std::invalid_argument);
  EXPECT_THROW(flip_ldr(a.v.data(), a.v.data(), 4, 4, 0.0), std::invalid_argument);
}

// A NaN value makes the RMS and so the PSNR NaN (null in JSON), never the "inf" of
// identical images (issue 17 item 10).
TEST(Compare, NanValueGivesNanPsnrNotInf) {
  Rgb a(4, 4, 0.5f), b(4, 4, 0.5f);
  b.at(1, 2, 0) = std::numeric_limits<float>::quiet_NaN();
  const metrics::ImageDiff d = compare_images(a.v.data(), b.v.data(), 4, 4);
  EXPECT_TRUE(std::isnan(d.psnr)) << d.psnr;
  EXPECT_TRUE(std::isnan(d.rms));
  EXPECT_TRUE(std::isnan(d.mean_abs));
  EXPECT_EQ(d.pixels_over_1, 1);  // the NaN pixel differs
  EXPECT_EQ(d.pixels_over_4, 1);
  EXPECT_TRUE(std::isfinite(d.flip_mean)) << d.flip_mean;  // FLIP reads NaN as 0 (the reference tool)
  EXPECT_NE(metrics::to_json(d).find("\"psnr\":null"), std::string::npos) << metrics::to_json(d);
}

// ---- HDR-FLIP ---------------------------------------------------------------------

/// FLIP's ACES tone mapper written out from its definition (the test's own copy).
double aces(double x) {
  const double k0 = 0.6 * 0.6 * 2.51, k1 = 0.6 * 0.03, k3 = 0.6 * 0.6 * 2.43, k4 = 0.6 * 0.59, k5 = 0.14;
  return std::clamp((k0 * x * x + k1 * x) / (k3 * x * x + k4 * x + k5), 0.0, 1.0);
}

/// The input that aces maps to 0.85, by bisection (aces is increasing on x >= 0).
double x85() {
  double lo = 0.0, hi = 100.0;
  for (int i = 0; i < 200; ++i) (aces(0.5 * (lo + hi)) < 0.85 ? lo : hi) = 0.5 * (lo + hi);
  return lo;
}

/// A linear HDR picture: the 8-bit test picture scaled to a range of about 2^12, a
/// bright disc of 40.
Rgb hdr_picture(int w, int h) {
  Rgb img = picture(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        float& v = img.at(x, y, c);
        v = 0.01f + v * v * std::exp2(4.0f * float(x) / float(w));
        if ((x - w / 3) * (x - w / 3) + (y - h / 2) * (y - h / 2) < 16) v = 40.0f;
      }
  return img;
}

TEST(HdrFlip, ToneMapperValues) {
  EXPECT_EQ(metrics::aces_tone_map(0.0), 0.0);
  EXPECT_EQ(metrics::aces_tone_map(-1.0), 0.0);
  EXPECT_EQ(metrics::aces_tone_map(std::nan("")), 0.0);
  EXPECT_EQ(metrics::aces_tone_map(INFINITY), 1.0);
  EXPECT_NEAR(metrics::aces_tone_map(1.0), 0.9216 / 1.3688, 1e-12);
  EXPECT_NEAR(metrics::aces_tone_map(x85()), 0.85, 1e-12);
  EXPECT_NEAR(x85(), 2.1189, 1e-4);
  for (double x = 1e-3; x < 1e4; x *= 1.5) EXPECT_NEAR(metrics::aces_tone_map(x), aces(x), 1e-15) << x;
}

// Start and stop exposure: the brightest luminance and the median at 0.85 after
// tone mapping; count max(2, ceil(stop - start)).
TEST(HdrFlip, ExposureRangeOfConstructedImages) {
  const double x = x85();
  const auto range = [](std::vector<float> grey, bool colour = false) {
    std::vector<float> rgb;
    for (float g : grey)
      for (int c = 0; c < 3; ++c) rgb.push_back(colour ? (c == 0 ? g : 0.0f) : g);
    return metrics::hdr_exposure_range(rgb.data(), int(grey.size()), 1);
  };
  // odd count: median 4 of 1, 2, 4, 8, 16 (grey: Y = the value, the weights sum to 1)
  metrics::ExposureRange r = range({16, 1, 4, 2, 8});
  EXPECT_NEAR(r.start, std::log2(x / 16), 1e-12);
  EXPECT_NEAR(r.stop, std::log2(x / 4), 1e-12);
  EXPECT_EQ(r.count, 2);
  EXPECT_NEAR(r.exposure(1), r.stop, 1e-12);
  // even count: the mean of the middle two (numpy's percentile 50), 3 of 1, 2, 4, 8
  r = range({8, 1, 2, 4});
  EXPECT_NEAR(r.stop, std::log2(x / 3), 1e-12);
  // a range of 10.2 stops: 11 exposures, 1.02 apart
  r = range({1.0f, 1.0f, float(std::exp2(10.2))});
  EXPECT_NEAR(r.stop - r.start, 10.2, 1e-6);
  EXPECT_EQ(r.count, 11);
  EXPECT_NEAR(r.exposure(1) - r.exposure(0), 1.02, 1e-6);
  // red only: Y = 0.2126 R
  r = range({2.0f}, true);
  EXPECT_NEAR(r.start, std::log2(x / (0.2126 * 2)), 1e-6);
  EXPECT_EQ(r.count, 1);  // start == stop
  // all black: exposure 0 only; a black median: the smallest positive luminance
  r = range({0, 0, 0});
  EXPECT_EQ(r.start, 0.0);
  EXPECT_EQ(r.stop, 0.0);
  EXPECT_EQ(r.count, 1);
  r = range({0, 0, 0, 5, 10});
  EXPECT_NEAR(r.stop, std::log2(x / 5), 1e-12);
  // NaN and negative values count as 0, values beyond 65536 as 65536
  r = range({std::nanf(""), -3.0f, 1e30f});
  EXPECT_NEAR(r.start, std::log2(x / 65536), 1e-12);
}

TEST(HdrFlip, IdenticalImagesGiveZero) {
  const Rgb a = hdr_picture(40, 30);
  const metrics::ExposureRange r = metrics::hdr_exposure_range(a.v.data(), a.w, a.h);
  EXPECT_GE(r.count, 5);
  std::vector<float> map;
  EXPECT_EQ(metrics::flip_hdr(a.v.data(), a.v.data(), a.w, a.h, r, 67.0, &map), 0.0);
  ASSERT_EQ(map.size(), size_t(a.w) * a.h);
  for (float e : map) ASSERT_EQ(e, 0.0f);
}

// HDR-FLIP of a uniform pair is the largest LDR-FLIP of the pair tone mapped at each
// exposure and sRGB-encoded (the reference tool's pipeline, with the test's own tone
// mapper and encoding); the sRGB round trip costs float rounding only.
TEST(HdrFlip, UniformPairIsTheLargestLdrFlipOverTheExposures) {
  const float ca[3] = {2.0f, 0.9f, 0.3f}, cb[3] = {1.6f, 1.1f, 0.3f};
  Rgb a(10, 8), b(10, 8);
  for (size_t i = 0; i < a.v.size(); ++i) a.v[i] = ca[i % 3], b.v[i] = cb[i % 3];
  const metrics::ExposureRange r{-3.0, 2.0, 6};
  const double hdr = metrics::flip_hdr(a.v.data(), b.v.data(), a.w, a.h, r, 67.0);
  const auto encode = [](double v) { return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055; };
  double worst = 0.0;
  for (int i = 0; i < r.count; ++i) {
    Rgb ta = a, tb = b;
    for (size_t k = 0; k < a.v.size(); ++k) {
      ta.v[k] = float(encode(aces(std::exp2(r.exposure(i)) * a.v[k])));
      tb.v[k] = float(encode(aces(std::exp2(r.exposure(i)) * b.v[k])));
    }
    worst = std::max(worst, flip_ldr(ta.v.data(), tb.v.data(), a.w, a.h, 67.0));
  }
  EXPECT_GT(hdr, 0.05);
  EXPECT_NEAR(hdr, worst, 2e-5);
}

// The HDR-FLIP map is, pixel by pixel, the maximum of the single-exposure maps.
TEST(HdrFlip, MapIsThePerPixelMaximumOverExposures) {
  const Rgb a = hdr_picture(48, 32);
  Rgb b = a;
  for (float& v : b.v) v *= 1.1f;
  for (int y = 10; y < 20; ++y) b.at(5, y, 1) = 0.0f;
  const metrics::ExposureRange r = metrics::hdr_exposure_range(a.v.data(), a.w, a.h);
  std::vector<float> map, one, expected(size_t(a.w) * a.h, 0.0f);
  metrics::flip_hdr(a.v.data(), b.v.data(), a.w, a.h, r, 67.0, &map);
  bool inner_wins = false;  // some pixel's maximum is at neither end of the range
  for (int i = 0; i < r.count; ++i) {
    const double e = r.exposure(i);
    metrics::flip_hdr(a.v.data(), b.v.data(), a.w, a.h, {e, e, 1}, 67.0, &one);
    for (size_t k = 0; k < one.size(); ++k) {
      if (i > 0 && i < r.count - 1 && one[k] > expected[k] && one[k] > 0.01f) inner_wins = true;
      expected[k] = std::max(expected[k], one[k]);
    }
  }
  EXPECT_EQ(map, expected);
  EXPECT_TRUE(inner_wins);
}

// Scaling both images by 2^k moves the automatic exposures by -k stops and leaves
// HDR-FLIP as it is (up to the rounding of 2^e x).
TEST(HdrFlip, ScaleByAPowerOfTwoShiftsTheExposures) {
  const Rgb a = hdr_picture(40, 30);
  Rgb b = add_noise(a, 0.2f, 9), a4 = a, b4 = b;
  for (float& v : a4.v) v *= 4.0f;
  for (float& v : b4.v) v *= 4.0f;
  const metrics::ExposureRange r = metrics::hdr_exposure_range(a.v.data(), a.w, a.h);
  const metrics::ExposureRange r4 = metrics::hdr_exposure_range(a4.v.data(), a.w, a.h);
  EXPECT_NEAR(r4.start, r.start - 2, 1e-12);
  EXPECT_NEAR(r4.stop, r.stop - 2, 1e-12);
  EXPECT_EQ(r4.count, r.count);
  const double f = metrics::flip_hdr(a.v.data(), b.v.data(), a.w, a.h, r);
  EXPECT_GT(f, 0.01);
  EXPECT_NEAR(metrics::flip_hdr(a4.v.data(), b4.v.data(), a.w, a.h, r4), f, 1e-6);
}

// Two EXR files: HDR-FLIP with the exposures of the first, said so in JSON; an EXR
// against a PNG stays LDR-FLIP; kHdr and kLdr force the mode.
TEST(HdrFlip, ExrPairsUseHdrFlip) {
  TempDir dir;
  const Rgb a = hdr_picture(32, 24);
  const Rgb b = add_noise(a, 0.3f, 4);
  write(dir.file("a.exr"), a, OIIO::TypeDesc::FLOAT);
  write(dir.file("b.exr"), b, OIIO::TypeDesc::FLOAT);
  write(dir.file("b.png"), b, OIIO::TypeDesc::UINT8);
  const metrics::ImageDiff d = compare_images(dir.file("a.exr"), dir.file("b.exr"));
  const metrics::ExposureRange r = metrics::hdr_exposure_range(a.v.data(), a.w, a.h);
  EXPECT_TRUE(d.flip_hdr);
  EXPECT_EQ(d.flip_exposures, r.count);
  EXPECT_DOUBLE_EQ(d.flip_start_exposure, r.start);
  EXPECT_DOUBLE_EQ(d.flip_stop_exposure, r.stop);
  EXPECT_NEAR(d.flip_mean, metrics::flip_hdr(a.v.data(), b.v.data(), a.w, a.h, r), 1e-9);
  const std::string j = metrics::to_json(d);
  EXPECT_NE(j.find("\"flip_mode\":\"hdr\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"flip_exposures\":{\"start\":"), std::string::npos) << j;
  EXPECT_NE(j.find(",\"count\":" + std::to_string(r.count) + "}"), std::string::npos) << j;
  EXPECT_NE(j.find("\"flip_ppd\":67.02"), std::string::npos) << j;
  const metrics::ImageDiff mixed = compare_images(dir.file("a.exr"), dir.file("b.png"));
  EXPECT_FALSE(mixed.flip_hdr);
  EXPECT_NE(metrics::to_json(mixed).find("\"flip_mode\":\"ldr\""), std::string::npos);
  EXPECT_EQ(metrics::to_json(mixed).find("flip_exposures"), std::string::npos);
  metrics::CompareOptions o;
  o.flip_mode = metrics::FlipMode::kLdr;
  EXPECT_FALSE(compare_images(dir.file("a.exr"), dir.file("b.exr"), o).flip_hdr);
  o.flip_mode = metrics::FlipMode::kHdr;
  EXPECT_TRUE(compare_images(dir.file("a.exr"), dir.file("b.png"), o).flip_hdr);
}

// The pixels per degree reach FLIP (a larger viewing distance changes it) and are
// checked: finite and > 0.
TEST(HdrFlip, PixelsPerDegreeOptionIsUsedAndChecked) {
  const Rgb a = picture(40, 30);
  const Rgb b = add_noise(a, 0.1f, 2);
  metrics::CompareOptions o;
  EXPECT_EQ(compare_images(a.v.data(), b.v.data(), a.w, a.h, o).flip_mean, flip(a, b));
  o.ppd = 20.0;
  const metrics::ImageDiff d = compare_images(a.v.data(), b.v.data(), a.w, a.h, o);
  EXPECT_EQ(d.flip_ppd, 20.0);
  EXPECT_EQ(d.flip_mean, flip_ldr(a.v.data(), b.v.data(), a.w, a.h, 20.0));
  EXPECT_NE(d.flip_mean, flip(a, b));
  for (double bad : {-1.0, double(NAN), double(INFINITY)}) {
    o.ppd = bad;
    EXPECT_THROW(compare_images(a.v.data(), b.v.data(), a.w, a.h, o), std::invalid_argument) << bad;
    EXPECT_THROW(metrics::flip_hdr(a.v.data(), b.v.data(), a.w, a.h, {}, bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(metrics::flip_hdr(a.v.data(), b.v.data(), a.w, a.h, {0.0, 1.0, 0}), std::invalid_argument);
}

// The error-map picture: level 0 is magma's near-black, level 255 its pale yellow,
// the levels in between brighter and brighter; 256 levels as the reference tool.
TEST(HdrFlip, MagmaErrorMapColours) {
  std::vector<float> e(256);
  for (int i = 0; i < 256; ++i) e[i] = i / 255.0f;
  const std::vector<uint32_t> c = metrics::magma_rgba8(e, 256, 1);
  ASSERT_EQ(c.size(), 256u);
  const auto ch = [&](int i, int k) { return int(c[i] >> (8 * k) & 0xFF); };
  EXPECT_LE(ch(0, 0) + ch(0, 1) + ch(0, 2), 6);  // magma(0) = (0.001, 0.000, 0.014)
  EXPECT_GE(ch(255, 0), 250);                    // magma(1) = (0.987, 0.991, 0.750)
  EXPECT_GE(ch(255, 1), 250);
  EXPECT_NEAR(ch(255, 2), 191, 2);
  EXPECT_NEAR(ch(128, 0), 183, 3);  // magma(0.5) = (0.716, 0.215, 0.475)
  EXPECT_NEAR(ch(128, 1), 55, 3);
  EXPECT_NEAR(ch(128, 2), 121, 3);
  for (int i = 0; i < 256; ++i) EXPECT_EQ(c[i] >> 24, 0xFFu);
  for (int i = 8; i < 256; i += 8) {
    const auto luma = [&](int j) { return 0.2126 * ch(j, 0) + 0.7152 * ch(j, 1) + 0.0722 * ch(j, 2); };
    EXPECT_GT(luma(i), luma(i - 8)) << i;
  }
  // NaN as 0, out-of-range errors clamped; a size that does not match throws
  EXPECT_EQ(metrics::magma_rgba8({std::nanf(""), -1.0f, 2.0f}, 3, 1), (std::vector<uint32_t>{c[0], c[0], c[255]}));
  EXPECT_THROW(metrics::magma_rgba8(e, 10, 10), std::invalid_argument);
}

}  // namespace
