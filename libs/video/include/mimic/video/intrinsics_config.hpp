#pragma once
// A pinhole camera's intrinsics as a config section, shared by rgbd_gateway (the depth camera) and
// virtual_rgbd (the simulated camera): image size, focal lengths, principal point.
#include "mimic/core/config.hpp"

namespace mimic::video {

struct IntrinsicsConfig {
  int width = 640;
  int height = 480;
  double fx = 0;   // 0: unknown (rgbd_gateway with OpenNI2: from the device's field of view)
  double fy = 0;   // 0: = fx
  double cx = -1;  // -1: (width - 1) / 2
  double cy = -1;  // -1: (height - 1) / 2

  double focal_y() const { return fy > 0 ? fy : fx; }
  double center_x() const { return cx < 0 ? (width - 1) / 2.0 : cx; }
  double center_y() const { return cy < 0 ? (height - 1) / 2.0 : cy; }

  template <class V>
  void visit(V& v) {
    using config::Range;
    v("width", width, "image width the intrinsics are for (px)", Range{1, 16384});
    v("height", height, "image height the intrinsics are for (px)", Range{1, 16384});
    v("fx", fx, "focal length x (px); 0: unknown, from the device where it can tell (OpenNI2)",
      Range{0, 1e5});
    v("fy", fy, "focal length y (px); 0: = fx", Range{0, 1e5});
    v("cx", cx, "principal point x (px); -1: (width-1)/2", Range{-1, 1e5});
    v("cy", cy, "principal point y (px); -1: (height-1)/2", Range{-1, 1e5});
  }
};

}  // namespace mimic::video
