#pragma once
// Depth frames from an OpenNI2 device (Kinect v1, Xtion, ...), when mimic is built with
// libopenni2-dev (CMake option MIMIC_OPENNI2, found automatically). Without it, open() fails with
// a message saying so. Depth is registered to the colour camera when the device supports it
// (OpenPose runs on that colour image), in millimetres.
#include <memory>
#include <string>

#include "mimic/core/expected.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::rgbd_gateway {

struct OpenNi2Options {
  std::string uri;  // "" = any device; a .oni recording path also works
  int width = 640;
  int height = 480;
  int fps = 30;
  bool register_to_color = true;
};

class OpenNi2Depth {
 public:
  static bool available();  // compiled with OpenNI2
  // Opens the device and starts the depth stream; an error names the device and the reason.
  static Expected<std::unique_ptr<OpenNi2Depth>> open(const OpenNi2Options& opt);
  virtual ~OpenNi2Depth() = default;
  // Waits up to timeout_ms for a frame; false on timeout. Fills data, size, step, encoding, unit
  // and intrinsics (from the field of view when `fx` is 0 in `intrinsics`).
  virtual Expected<bool> read(msg::DepthImage& out, int timeout_ms) = 0;
  virtual std::string description() const = 0;
};

}  // namespace mimic::rgbd_gateway
