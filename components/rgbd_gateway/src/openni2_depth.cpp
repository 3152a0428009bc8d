#include "mimic/rgbd_gateway/openni2_depth.hpp"

#include <cmath>
#include <cstring>

#ifdef MIMIC_HAVE_OPENNI2
#include <OpenNI.h>
#endif

namespace mimic::rgbd_gateway {

#ifdef MIMIC_HAVE_OPENNI2
namespace {

std::string extended_error() {
  std::string e = openni::OpenNI::getExtendedError();
  for (char& c : e) {
    if (c == '\n' || c == '\t') c = ' ';
  }
  while (!e.empty() && e.back() == ' ') e.pop_back();
  while (!e.empty() && e.front() == ' ') e.erase(e.begin());
  return e;
}

class Device final : public OpenNi2Depth {
 public:
  ~Device() override {
    stream_.stop();
    stream_.destroy();
    device_.close();
    openni::OpenNI::shutdown();
  }
  Expected<void> start(const OpenNi2Options& opt) {
    if (openni::OpenNI::initialize() != openni::STATUS_OK) {
      return fail(std::string("OpenNI2 initialisation failed: ") + extended_error());
    }
    const char* uri = opt.uri.empty() ? openni::ANY_DEVICE : opt.uri.c_str();
    if (device_.open(uri) != openni::STATUS_OK) {
      return fail("OpenNI2: cannot open device '" +
                  (opt.uri.empty() ? std::string("any") : opt.uri) + "': " + extended_error());
    }
    if (stream_.create(device_, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
      return fail(std::string("OpenNI2: no depth stream: ") + extended_error());
    }
    openni::VideoMode mode = stream_.getVideoMode();
    mode.setResolution(opt.width, opt.height);
    mode.setFps(opt.fps);
    mode.setPixelFormat(openni::PIXEL_FORMAT_DEPTH_1_MM);
    if (stream_.setVideoMode(mode) != openni::STATUS_OK) {
      return fail("OpenNI2: the device has no " + std::to_string(opt.width) + "x" +
                  std::to_string(opt.height) + "@" + std::to_string(opt.fps) + " 1 mm depth mode");
    }
    if (opt.register_to_color &&
        device_.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
      device_.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
    }
    if (stream_.start() != openni::STATUS_OK) {
      return fail(std::string("OpenNI2: depth stream does not start: ") + extended_error());
    }
    desc_ =
        std::string(device_.getDeviceInfo().getVendor()) + " " + device_.getDeviceInfo().getName();
    return {};
  }
  Expected<bool> read(msg::DepthImage& out, int timeout_ms) override {
    openni::VideoStream* s = &stream_;
    int ready = -1;
    if (openni::OpenNI::waitForAnyStream(&s, 1, &ready, timeout_ms) != openni::STATUS_OK)
      return false;
    openni::VideoFrameRef f;
    if (stream_.readFrame(&f) != openni::STATUS_OK || !f.isValid()) {
      return fail(std::string("OpenNI2: readFrame failed: ") + extended_error());
    }
    const int w = f.getWidth(), h = f.getHeight();
    out.width(static_cast<uint32_t>(w));
    out.height(static_cast<uint32_t>(h));
    out.step(static_cast<uint32_t>(2 * w));
    out.encoding("16UC1");
    out.depth_unit_m(0.001f);
    out.data().resize(static_cast<size_t>(2 * w * h));
    for (int y = 0; y < h; ++y) {
      std::memcpy(out.data().data() + static_cast<size_t>(y) * out.step(),
                  static_cast<const uint8_t*>(f.getData()) +
                      static_cast<size_t>(y) * static_cast<size_t>(f.getStrideInBytes()),
                  static_cast<size_t>(2 * w));
    }
    if (!(out.intrinsics().fx() > 0)) {
      msg::CameraIntrinsics k;
      k.width(static_cast<uint32_t>(w));
      k.height(static_cast<uint32_t>(h));
      k.fx(w / 2.0 / std::tan(stream_.getHorizontalFieldOfView() / 2.0));
      k.fy(h / 2.0 / std::tan(stream_.getVerticalFieldOfView() / 2.0));
      k.cx((w - 1) / 2.0);
      k.cy((h - 1) / 2.0);
      out.intrinsics(k);
    }
    return true;
  }
  std::string description() const override { return desc_; }

 private:
  openni::Device device_;
  openni::VideoStream stream_;
  std::string desc_;
};

}  // namespace

bool OpenNi2Depth::available() { return true; }

Expected<std::unique_ptr<OpenNi2Depth>> OpenNi2Depth::open(const OpenNi2Options& opt) {
  auto d = std::make_unique<Device>();
  if (auto r = d->start(opt); !r) return fail(r.error().message);
  return std::unique_ptr<OpenNi2Depth>(std::move(d));
}

#else

bool OpenNi2Depth::available() { return false; }

Expected<std::unique_ptr<OpenNi2Depth>> OpenNi2Depth::open(const OpenNi2Options&) {
  return fail("this rgbd_gateway was built without OpenNI2 (install libopenni2-dev and rebuild)");
}

#endif

}  // namespace mimic::rgbd_gateway
