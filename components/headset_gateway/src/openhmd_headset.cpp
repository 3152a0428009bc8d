#include "mimic/headset_gateway/openhmd_headset.hpp"

#include <openhmd.h>

#include <algorithm>
#include <cctype>
#include <cstring>

namespace mimic::headset_gateway {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string str_or_empty(const char* s) { return s != nullptr ? s : ""; }

std::string device_list(const std::vector<OhmdDeviceInfo>& devices) {
  if (devices.empty()) return "OpenHMD found no devices";
  std::string s = "OpenHMD devices:";
  for (const auto& d : devices) s += " " + d.describe() + ";";
  s.pop_back();
  return s;
}

}  // namespace

std::string OhmdDeviceInfo::describe() const {
  std::string kind = device_class == 0 ? "hmd" : device_class == 1 ? "controller" : "tracker";
  if (is_null()) kind += ", null";
  if (is_external()) kind += ", external";
  if (tracks_position()) kind += ", position";
  return "[" + std::to_string(index) + "] " + vendor + " " + product + " (" + kind + ")";
}

Expected<size_t> select_device(const std::vector<OhmdDeviceInfo>& devices, int index,
                               const std::string& product) {
  if (index >= 0) {
    for (size_t i = 0; i < devices.size(); ++i) {
      if (devices[i].index == index) return i;
    }
    return fail("openhmd.device_index " + std::to_string(index) + " does not exist; " +
                device_list(devices));
  }
  if (!product.empty()) {
    const std::string want = lower(product);
    for (size_t i = 0; i < devices.size(); ++i) {
      if (lower(devices[i].product).find(want) != std::string::npos) return i;
    }
    return fail("no OpenHMD device matches openhmd.device '" + product + "'; " +
                device_list(devices));
  }
  for (size_t i = 0; i < devices.size(); ++i) {
    const auto& d = devices[i];
    if (d.is_hmd() && !d.is_null() && !d.is_external()) return i;
  }
  return fail(
      "no OpenHMD headset found (simulated devices are used only when named, e.g. "
      "openhmd.device=\"HMD Null Device\"); " +
      device_list(devices));
}

struct OpenHmdHeadset::Handles {
  ohmd_context* ctx = nullptr;
  ohmd_device* dev = nullptr;
  ~Handles() {
    if (ctx != nullptr) ohmd_ctx_destroy(ctx);  // closes the device too
  }
};

OpenHmdHeadset::OpenHmdHeadset(std::unique_ptr<Handles> h) : h_(std::move(h)) {}
OpenHmdHeadset::~OpenHmdHeadset() = default;

Expected<std::unique_ptr<OpenHmdHeadset>> OpenHmdHeadset::open(int index,
                                                               const std::string& product) {
  auto h = std::make_unique<Handles>();
  h->ctx = ohmd_ctx_create();
  if (h->ctx == nullptr) return fail("ohmd_ctx_create failed");
  const int n = ohmd_ctx_probe(h->ctx);
  if (n < 0)
    return fail(std::string("ohmd_ctx_probe: ") + str_or_empty(ohmd_ctx_get_error(h->ctx)));
  std::vector<OhmdDeviceInfo> devices;
  for (int i = 0; i < n; ++i) {
    OhmdDeviceInfo d;
    d.index = i;
    d.vendor = str_or_empty(ohmd_list_gets(h->ctx, i, OHMD_VENDOR));
    d.product = str_or_empty(ohmd_list_gets(h->ctx, i, OHMD_PRODUCT));
    d.path = str_or_empty(ohmd_list_gets(h->ctx, i, OHMD_PATH));
    ohmd_list_geti(h->ctx, i, OHMD_DEVICE_CLASS, &d.device_class);
    ohmd_list_geti(h->ctx, i, OHMD_DEVICE_FLAGS, &d.flags);
    devices.push_back(std::move(d));
  }
  const auto sel = select_device(devices, index, product);
  if (!sel) return tl::unexpected(sel.error());
  const OhmdDeviceInfo info = devices[*sel];
  h->dev = ohmd_list_open_device(h->ctx, info.index);
  if (h->dev == nullptr) {
    return fail("cannot open " + info.describe() + ": " + str_or_empty(ohmd_ctx_get_error(h->ctx)));
  }
  std::unique_ptr<OpenHmdHeadset> out(new OpenHmdHeadset(std::move(h)));
  out->info_ = info;
  out->devices_ = std::move(devices);
  return out;
}

Expected<HeadReading> OpenHmdHeadset::read() {
  ohmd_ctx_update(h_->ctx);
  HeadReading r;
  if (ohmd_device_getf(h_->dev, OHMD_ROTATION_QUAT, r.raw_xyzw.data()) < 0) {
    return fail("OHMD_ROTATION_QUAT: " + str_or_empty(ohmd_ctx_get_error(h_->ctx)));
  }
  r.orientation = openhmd_rotation_to_operator(r.raw_xyzw.data());
  if (info_.tracks_position()) {
    std::array<float, 3> p{};
    if (ohmd_device_getf(h_->dev, OHMD_POSITION_VECTOR, p.data()) < 0) {
      return fail("OHMD_POSITION_VECTOR: " + str_or_empty(ohmd_ctx_get_error(h_->ctx)));
    }
    r.position = openhmd_position_to_operator(p.data());
    r.position_valid = true;
  }
  return r;
}

bool OpenHmdHeadset::feed_external_imu(float dt_s, const std::array<float, 3>& gyro_radps,
                                       const std::array<float, 3>& accel_mps2) {
  // dt, gyro xyz, accel xyz, magnetometer xyz (unused: zero)
  const float in[10] = {dt_s,
                        gyro_radps[0],
                        gyro_radps[1],
                        gyro_radps[2],
                        accel_mps2[0],
                        accel_mps2[1],
                        accel_mps2[2],
                        0,
                        0,
                        0};
  return ohmd_device_setf(h_->dev, OHMD_EXTERNAL_SENSOR_FUSION, in) == 0;
}

bool FrozenDetector::observe(const std::array<float, 4>& value, int64_t now_mono_ns) {
  if (!have_last_ || std::memcmp(value.data(), last_.data(), sizeof(float) * 4) != 0) {
    last_ = value;
    have_last_ = true;
    changed_at_ns_ = now_mono_ns;
    return false;
  }
  return timeout_ns_ > 0 && now_mono_ns - changed_at_ns_ > timeout_ns_;
}

}  // namespace mimic::headset_gateway
