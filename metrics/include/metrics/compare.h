// compare.h: numeric and perceptual (LDR-FLIP) differences between two images.
//
// Two images of the same size are compared on their RGB channels (alpha is
// ignored). The numeric metrics (mean absolute error, RMS, PSNR, maximum) come
// from OIIO::ImageBufAlgo::compare on the values as stored; the threshold counts
// use the largest channel difference of each pixel. FLIP is computed on the
// values clamped to [0,1] and read as sRGB-encoded, i.e. as a monitor shows them.
//
// FLIP (Andersson et al. 2020, "FLIP: A Difference Evaluator for Alternating
// Images") in one paragraph: both images go to the opponent space YyCxCz and are
// low-pass filtered per channel with the contrast sensitivity of the eye at the
// given pixels per degree; the filtered colours go to Hunt-adjusted CIELab,
// where their HyAB distance, raised to 0.7 and remapped to [0,1], is the colour
// error d_e. Independently, edges and points are detected on the achromatic
// channel with first and second Gaussian derivatives whose width follows the
// pixels per degree; the larger difference of edge or point strength gives the
// feature error d_f. A pixel's error is d_e^(1 - d_f); features sharpen the error.
//
// HDR-FLIP (Andersson et al. 2021, "Visualizing Errors in Rendered High Dynamic
// Range Images") for linear, unbounded images: both are exposed by 2^e and tone
// mapped with FLIP's ACES fit for exposures e from a start (the reference's brightest
// luminance just reaches tone-mapped 0.85) to a stop (its median luminance does), at
// least one stop apart; LDR-FLIP of each tone-mapped pair, and the per-pixel maximum
// over the exposures is the HDR-FLIP error. `--compare` uses it when both files are
// EXR, as NVIDIA's tool does for .exr inputs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace metrics {

/// Pixels per degree of visual angle for a monitor `monitor_width_m` wide with
/// `monitor_width_px` columns seen from `distance_m`. FLIP's default viewing
/// conditions (0.7 m, 0.7 m, 3840 px) give 67.02.
double pixels_per_degree(double distance_m, double monitor_width_m, double monitor_width_px);

/// Differences between two images, over RGB only. A NaN value makes mean_abs, rms,
/// psnr and max_abs NaN and its pixel count as over both thresholds; FLIP reads it as 0.
struct ImageDiff {
  int width = 0, height = 0;
  int channels = 3;             ///< channels compared (always RGB)
  double mean_abs = 0;          ///< mean |a - b| over pixels and channels
  double rms = 0;               ///< sqrt(mean (a - b)^2)
  double psnr = 0;              ///< 20 log10(1 / rms) in d_b; +infinity for identical images
  double max_abs = 0;           ///< largest |a - b| of any channel
  long long pixels_over_1 = 0;  ///< pixels whose largest channel difference exceeds 1/255
  long long pixels_over_4 = 0;  ///< pixels whose largest channel difference exceeds 4/255
  double frac_within_1 = 1;     ///< 1 - pixels_over_1 / pixels
  double frac_within_4 = 1;     ///< 1 - pixels_over_4 / pixels
  double flip_mean = 0;         ///< mean FLIP error in [0, 1] (LDR- or HDR-FLIP, flip_mode) at flip_ppd
  bool flip_hdr = false;        ///< flip_mean is HDR-FLIP (false: LDR-FLIP)
  double flip_ppd = 0;          ///< the pixels per degree FLIP was computed at
  double flip_start_exposure = 0, flip_stop_exposure = 0;  ///< HDR-FLIP: the exposure range (stops)
  int flip_exposures = 0;                                  ///< HDR-FLIP: the number of exposures
};

/// Which FLIP compare_images computes.
enum class FlipMode {
  kAuto,  ///< files: HDR-FLIP when both are OpenEXR, else LDR-FLIP; buffers: LDR-FLIP
  kLdr,   ///< LDR-FLIP of the values clamped to [0, 1], read as sRGB-encoded
  kHdr,   ///< HDR-FLIP of the values read as linear RGB (negative and NaN as 0)
};

/// How compare_images computes FLIP.
struct CompareOptions {
  FlipMode flip_mode = FlipMode::kAuto;
  double ppd = 0;                           ///< pixels per degree; 0: FLIP's default, 67.02
  std::vector<float>* error_map = nullptr;  ///< when given: the per-pixel FLIP error, width * height
};

/// HDR-FLIP's exposures (in stops): start, stop and count as the reference tool
/// computes them from the reference image.
struct ExposureRange {
  double start = 0, stop = 0;
  int count = 1;
  /// Exposure i of count: start + i (stop - start) / max(count - 1, 1).
  double exposure(int i) const { return start + i * (stop - start) / (count > 1 ? count - 1 : 1); }
};

/// The automatic exposure range of HDR-FLIP for a linear RGB reference (width *
/// height * 3 values; each value clamped to [0, 65536], NaN as 0): with Y = 0.2126 R +
/// 0.7152 G + 0.0722 B and x85 the input the ACES tone mapper maps to 0.85 (2.1189),
/// start = log2(x85 / max Y), stop = log2(x85 / median Y) (the mean of the middle two
/// for an even count), count = max(2, ceil(stop - start)). An all-black reference gives
/// 0, 0 and one exposure; a median of 0 (more than half the pixels black, where the
/// reference tool's stop would be infinite) takes the smallest positive Y instead.
ExposureRange hdr_exposure_range(const float* reference, int width, int height);

/// FLIP's ACES tone mapper (Narkowicz's fit, the 0.6 pre-exposure folded in as the
/// reference tool does): (0.9036 x^2 + 0.018 x) / (0.8748 x^2 + 0.354 x + 0.14), clamped to
/// [0, 1]; negative and NaN inputs give 0, +infinity 1.
double aces_tone_map(double x);

/// HDR-FLIP between linear RGB images a (the reference) and b over the exposures of
/// `range` (hdr_exposure_range(a) for the reference tool's): the mean over pixels of the
/// per-pixel maximum of LDR-FLIP of aces_tone_map(2^e a) against aces_tone_map(2^e b).
/// error_map as flip_ldr. Throws as flip_ldr, and for a range with count < 1 or
/// non-finite ends.
double flip_hdr(const float* a, const float* b, int width, int height, const ExposureRange& range,
                double ppd = pixels_per_degree(0.7, 0.7, 3840.0), std::vector<float>* error_map = nullptr);

/// FLIP's error-map picture: each error in [0, 1] (NaN as 0) quantized to 256 levels
/// and coloured with the magma colour map, as the reference tool shows it (OpenImageIO's
/// "magma", which is linear light, encoded to sRGB); RGBA8 texels packed R | G << 8 |
/// B << 16 | 0xFF << 24, row 0 first. Throws std::invalid_argument when errors does not
/// hold width * height values.
std::vector<uint32_t> magma_rgba8(const std::vector<float>& errors, int width, int height);

/// Loads two image files with OpenImageIO (8-bit, 16-bit or float; 1 channel is
/// read as grey, alpha is ignored) and compares them; a is FLIP's reference (HDR-FLIP
/// takes its exposures from it). Throws std::runtime_error
/// naming the file for a missing or unreadable file, and naming both sizes when
/// they differ.
ImageDiff compare_images(const std::string& a, const std::string& b, const CompareOptions& options = {});

/// Compares two in-memory images: interleaved float RGB, width * height * 3
/// values each, row 0 on top. Throws std::invalid_argument for a null buffer or
/// a non-positive size, and a ppd that is not finite and > 0.
ImageDiff compare_images(const float* a, const float* b, int width, int height, const CompareOptions& options = {});

/// One JSON object on one line (no trailing newline) with every field of d; the
/// infinite PSNR of identical images is the string "inf", any other non-finite value
/// (a NaN statistic) is null. FLIP's mode is "flip_mode" ("ldr" or "hdr") with
/// "flip_ppd"; HDR-FLIP adds "flip_exposures": {"start", "stop", "count"}.
std::string to_json(const ImageDiff& d);

/// Mean LDR-FLIP error in [0, 1] between interleaved float RGB images a and b
/// (width * height * 3 values, sRGB-encoded, clamped to [0,1] on input) seen at
/// `ppd` pixels per degree (by default FLIP's viewing conditions, 67.02).
/// Identical inputs give exactly 0; the result does not depend on which image
/// is the reference. When error_map is given it is resized to width * height
/// and receives the per-pixel error. Rows are processed in parallel with TBB.
/// Throws std::invalid_argument for a null buffer, a non-positive size or a
/// non-positive ppd.
double flip_ldr(const float* a, const float* b, int width, int height, double ppd = pixels_per_degree(0.7, 0.7, 3840.0),
                std::vector<float>* error_map = nullptr);

}  // namespace metrics
