#include "mimic/pose_estimator/depth_sampler.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "mimic/msg/all.hpp"

namespace mimic::pose_estimator {

Expected<DepthView> view_of(const msg::DepthImage& img) {
  DepthView v;
  const std::string& enc = img.encoding();
  size_t bpp = 0;
  if (enc == "16UC1" || enc == "mono16") {
    bpp = 2;
  } else if (enc == "32FC1") {
    bpp = 4;
    v.is_float = true;
  } else {
    return fail("depth encoding '" + enc + "' is not 16UC1 or 32FC1");
  }
  if (img.width() == 0 || img.height() == 0 || img.width() > 16384 || img.height() > 16384) {
    return fail("depth size " + std::to_string(img.width()) + "x" + std::to_string(img.height()) +
                " is invalid");
  }
  if (img.step() < img.width() * bpp)
    return fail("depth step " + std::to_string(img.step()) + " is shorter than a row");
  if (img.data().size() < static_cast<size_t>(img.step()) * img.height()) {
    return fail("depth data has " + std::to_string(img.data().size()) + " bytes, needs " +
                std::to_string(static_cast<size_t>(img.step()) * img.height()));
  }
  if (!v.is_float && !(img.depth_unit_m() > 0.0f && std::isfinite(img.depth_unit_m()))) {
    return fail("depth_unit_m must be a positive number for 16UC1");
  }
  v.data = img.data().data();
  v.width = static_cast<int>(img.width());
  v.height = static_cast<int>(img.height());
  v.step = img.step();
  v.unit_m = img.depth_unit_m();
  return v;
}

Expected<SamplerMode> parse_sampler_mode(const std::string& s) {
  if (s == "pixel") return SamplerMode::pixel;
  if (s == "mean") return SamplerMode::mean;
  if (s == "median") return SamplerMode::median;
  if (s == "cluster_median") return SamplerMode::cluster_median;
  return fail("depth sampler '" + s + "' is not one of cluster_median, median, mean, pixel");
}

const char* to_string(SamplerMode m) {
  switch (m) {
    case SamplerMode::pixel: return "pixel";
    case SamplerMode::mean: return "mean";
    case SamplerMode::median: return "median";
    case SamplerMode::cluster_median: return "cluster_median";
  }
  return "?";
}

std::optional<DepthSample> sample_depth(const DepthView& d, double u, double v,
                                        const SamplerConfig& cfg) {
  if (!std::isfinite(u) || !std::isfinite(v)) return std::nullopt;
  const double ur = std::floor(u + 0.5), vr = std::floor(v + 0.5);
  if (ur < 0 || vr < 0 || ur >= d.width || vr >= d.height) return std::nullopt;
  const int x = static_cast<int>(ur), y = static_cast<int>(vr);
  auto valid = [&](double z) { return z >= cfg.min_depth_m && z <= cfg.max_depth_m; };
  const double centre = d.at_m(x, y);
  const bool centre_ok = valid(centre);
  if (cfg.mode == SamplerMode::pixel) {
    if (!centre_ok) return std::nullopt;
    return DepthSample{centre, false};
  }
  if (centre_ok && !cfg.window_always) return DepthSample{centre, false};

  const int r = std::clamp(cfg.radius_px, 0, SamplerConfig::kMaxRadius);
  constexpr int kMaxN = (2 * SamplerConfig::kMaxRadius + 1) * (2 * SamplerConfig::kMaxRadius + 1);
  std::array<float, kMaxN> vals;
  int n = 0;
  const int x0 = std::max(0, x - r), x1 = std::min(d.width - 1, x + r);
  const int y0 = std::max(0, y - r), y1 = std::min(d.height - 1, y + r);
  for (int yy = y0; yy <= y1; ++yy) {
    for (int xx = x0; xx <= x1; ++xx) {
      const double z = d.at_m(xx, yy);
      if (valid(z)) vals[static_cast<size_t>(n++)] = static_cast<float>(z);
    }
  }
  if (n < std::max(1, cfg.min_valid_pixels)) {
    if (centre_ok) return DepthSample{centre, false};
    return std::nullopt;
  }
  double z = 0;
  if (cfg.mode == SamplerMode::cluster_median) {
    float* w = vals.data();
    if (centre_ok) {
      // the centre's surface: pixels within the band (the centre itself is one of them)
      int m = 0;
      const auto c = static_cast<float>(centre);
      const auto band = static_cast<float>(cfg.band_m);
      for (int i = 0; i < n; ++i) {
        if (std::abs(w[i] - c) <= band) w[m++] = w[i];
      }
      std::nth_element(w, w + m / 2, w + m);
      return DepthSample{w[m / 2], false};
    }
    // a hole: the nearest cluster with enough support
    std::sort(w, w + n);
    const int need = std::max(std::max(1, cfg.min_valid_pixels),
                              static_cast<int>(std::ceil(cfg.min_cluster_fraction * n)));
    int begin = 0;
    for (int i = 1; i <= n; ++i) {
      if (i == n || w[i] - w[i - 1] > cfg.band_m) {
        if (i - begin >= need) return DepthSample{w[begin + (i - begin) / 2], true};
        begin = i;
      }
    }
    return std::nullopt;  // no surface dominates the window
  }
  if (cfg.mode == SamplerMode::mean) {
    double sum = 0;
    for (int i = 0; i < n; ++i) sum += vals[static_cast<size_t>(i)];
    z = sum / n;
  } else {
    auto* mid = vals.data() + n / 2;
    std::nth_element(vals.data(), mid, vals.data() + n);
    z = *mid;
  }
  return DepthSample{z, !centre_ok};
}

}  // namespace mimic::pose_estimator
