#pragma once
// Depth at a keypoint: a view on a depth image (16UC1 or 32FC1) and the neighbourhood estimate
// that repairs invalid (zero) pixels.
//
// Seed 003 averaged the neighbours of a NaN pixel. Mean is biased at a depth edge: a window that
// straddles an arm and the wall behind it averages to a depth in mid-air, which is neither. The
// median of the valid pixels picks the side that holds most of the window (the limb the keypoint
// is on, as long as the keypoint is inside the limb's silhouette). A plain median still fails on
// thin parts (fingers, a wrist in front of the chest) where the keypoint's own surface is the
// minority of the window, so the default is `cluster_median`: the median of the window pixels in
// the keypoint's depth cluster, i.e. within `band_m` of the centre pixel when it is valid, and,
// when the centre is a hole, the nearest cluster (gaps > band_m split clusters) that holds at
// least `min_cluster_fraction` of the valid pixels (the detected part is the surface in front;
// occluded parts are excluded earlier by their confidence). `median` (plain), `mean` (seed 003)
// and `pixel` (the naive single-pixel lookup, invalid = absent) are kept for comparison.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "mimic/core/expected.hpp"

namespace mimic::msg {
class DepthImage;
}

namespace mimic::pose_estimator {

// A non-owning view of one depth image. Pixels equal to 0 (16UC1) or not finite / <= 0 (32FC1)
// are invalid.
struct DepthView {
  const uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  size_t step = 0;        // bytes per row
  float unit_m = 0.001f;  // metres per unit (16UC1); 32FC1 is metres
  bool is_float = false;

  // Depth in metres of pixel (x, y), 0 when invalid. No bounds check.
  double at_m(int x, int y) const {
    const uint8_t* row = data + static_cast<size_t>(y) * step;
    if (is_float) {
      float f;
      std::memcpy(&f, row + static_cast<size_t>(x) * 4, 4);
      return (f > 0.0f && f < 1e6f) ? static_cast<double>(f) : 0.0;
    }
    uint16_t d;
    std::memcpy(&d, row + static_cast<size_t>(x) * 2, 2);  // little endian (x86, ARM)
    return static_cast<double>(d) * static_cast<double>(unit_m);
  }
};

// Checks a DepthImage message (encoding, sizes, unit) and views it; an error says what is wrong.
Expected<DepthView> view_of(const msg::DepthImage& img);

enum class SamplerMode { pixel, mean, median, cluster_median };
Expected<SamplerMode> parse_sampler_mode(const std::string& s);
const char* to_string(SamplerMode m);

struct SamplerConfig {
  SamplerMode mode = SamplerMode::cluster_median;
  int radius_px = 3;  // window (2r+1)^2 around the keypoint; r <= kMaxRadius
  bool window_always =
      true;  // true: the window also denoises valid pixels; false: only repairs holes
  int min_valid_pixels = 3;            // a window estimate needs at least this many valid pixels
  double band_m = 0.05;                // cluster_median: depth band of one surface
  double min_cluster_fraction = 0.25;  // cluster_median at a hole: support of the chosen cluster
  double min_depth_m = 0.2;            // valid depth range; outside counts as invalid
  double max_depth_m = 10.0;
  static constexpr int kMaxRadius = 10;
};

struct DepthSample {
  double z_m = 0;
  bool repaired = false;  // the centre pixel was invalid and the window gave the value
};

// Depth (optical-axis z, metres) at pixel (u, v) of the view; nullopt when it cannot be measured
// (outside the image, or too few valid pixels). u, v are in the depth image's pixels.
std::optional<DepthSample> sample_depth(const DepthView& d, double u, double v,
                                        const SamplerConfig& cfg);

}  // namespace mimic::pose_estimator
