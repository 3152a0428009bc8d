#include "mimic/video_splitter/stereo.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace mimic::video {
namespace {

int even_at_least_16(double v) { return std::max(16, 2 * static_cast<int>(std::lround(v / 2.0))); }

}  // namespace

Expected<void> validate(const StereoOptions& o) {
  if (o.eye_width < 16 || o.eye_width > 4096)
    return fail("eye_width: " + std::to_string(o.eye_width) + " is outside 16..4096");
  if (o.eye_height < 16 || o.eye_height > 4096)
    return fail("eye_height: " + std::to_string(o.eye_height) + " is outside 16..4096");
  if (!(o.eye_fraction >= 0.5 && o.eye_fraction <= 1.0))
    return fail("eye_fraction: must be in 0.5..1");
  if (!std::isfinite(o.k1) || !std::isfinite(o.k2))
    return fail("predistortion.k1/k2: must be finite");
  return {};
}

cv::Size StereoComposer::eye_size(double scale) const {
  return {even_at_least_16(o_.eye_width * scale), even_at_least_16(o_.eye_height * scale)};
}

cv::Size StereoComposer::output_size(double scale) const {
  const cv::Size e = eye_size(scale);
  return o_.side_by_side ? cv::Size(2 * e.width, e.height) : e;
}

cv::Rect StereoComposer::eye_source_rect(cv::Size frame, bool right_eye) const {
  if (!o_.side_by_side) return {0, 0, frame.width, frame.height};
  const int w =
      std::clamp(static_cast<int>(std::lround(o_.eye_fraction * frame.width)), 1, frame.width);
  return {right_eye ? frame.width - w : 0, 0, w, frame.height};
}

void StereoComposer::eye(const cv::Mat& crop, cv::Mat dst) {
  if (!o_.predistort) {
    cv::resize(crop, dst, dst.size(), 0, 0, o_.interpolation);
    return;
  }
  const cv::Size cs = crop.size(), es = dst.size();
  if (cs != map_crop_ || es != map_eye_) {
    // Output pixel -> source pixel, one table for both eyes (they have the same sizes).
    cv::Mat mx(es, CV_32FC1), my(es, CV_32FC1);
    const double hw = es.width / 2.0, hh = es.height / 2.0;
    const double sx = static_cast<double>(cs.width) / es.width,
                 sy = static_cast<double>(cs.height) / es.height;
    for (int y = 0; y < es.height; ++y) {
      auto* px = mx.ptr<float>(y);
      auto* py = my.ptr<float>(y);
      for (int x = 0; x < es.width; ++x) {
        const double u = (x + 0.5 - hw) / hw, v = (y + 0.5 - hh) / hw;
        const double r2 = u * u + v * v;
        const double f = 1.0 + o_.k1 * r2 + o_.k2 * r2 * r2;
        const double ex = hw + u * f * hw,
                     ey = hh + v * f * hw;  // in eye pixels (edges, not centres)
        px[x] = static_cast<float>(ex * sx - 0.5);
        py[x] = static_cast<float>(ey * sy - 0.5);
      }
    }
    cv::convertMaps(mx, my, map1_, map2_, CV_16SC2);
    map_crop_ = cs;
    map_eye_ = es;
  }
  cv::remap(crop, dst, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
}

void StereoComposer::compose(const cv::Mat& src, double scale, cv::Mat& out) {
  const cv::Size e = eye_size(scale);
  out.create(output_size(scale), src.type());
  if (!o_.side_by_side) {
    eye(src, out);
    return;
  }
  eye(src(eye_source_rect(src.size(), false)), out(cv::Rect(0, 0, e.width, e.height)));
  eye(src(eye_source_rect(src.size(), true)), out(cv::Rect(e.width, 0, e.width, e.height)));
}

}  // namespace mimic::video
