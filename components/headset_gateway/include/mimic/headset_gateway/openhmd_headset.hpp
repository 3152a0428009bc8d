#pragma once
// A headset read through OpenHMD (libopenhmd 0.3): device listing, selection by index or product
// name, and the pose converted to the operator frame (frames.hpp). No OpenHMD header leaks out.
//
// OpenHMD always lists software devices next to real hardware:
//   "HMD Null Device", "Left/Right Controller Null Device"  (flag NULL_DEVICE): constant identity
//     pose, a device simulator for tests;
//   "External Device": a headset whose IMU the host feeds (feed_external_imu) and OpenHMD fuses.
// Automatic selection skips all of them; they are used only when named.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mimic/core/expected.hpp"
#include "mimic/headset_gateway/frames.hpp"

namespace mimic::headset_gateway {

struct OhmdDeviceInfo {
  int index = -1;
  std::string vendor;
  std::string product;
  std::string path;
  int device_class = -1;  // 0 HMD, 1 controller, 2 generic tracker
  int flags = 0;          // OHMD_DEVICE_FLAGS_*
  bool is_hmd() const { return device_class == 0; }
  bool is_null() const { return (flags & 1) != 0; }
  bool tracks_position() const { return (flags & 2) != 0; }
  bool is_external() const { return vendor == "OpenHMD" && product == "External Device"; }
  std::string describe() const;  // "[1] OpenHMD HMD Null Device (hmd, null)"
};

// Picks a device: index >= 0 selects that index; otherwise a non-empty product selects the first
// device whose product contains it (case-insensitive); otherwise the first HMD that is neither a
// null nor the external device. Returns the list index, or an error that lists the devices.
Expected<size_t> select_device(const std::vector<OhmdDeviceInfo>& devices, int index,
                               const std::string& product);

struct HeadReading {
  Quat orientation;  // operator frame
  Vec3 position;     // operator frame, metres (meaningful when position_valid)
  bool position_valid = false;
  std::array<float, 4> raw_xyzw{};  // OpenHMD's quaternion as read (x, y, z, w)
};

class OpenHmdHeadset {
 public:
  // Creates an OpenHMD context, probes and opens the selected device (see select_device).
  static Expected<std::unique_ptr<OpenHmdHeadset>> open(int index, const std::string& product);
  ~OpenHmdHeadset();
  OpenHmdHeadset(const OpenHmdHeadset&) = delete;
  OpenHmdHeadset& operator=(const OpenHmdHeadset&) = delete;

  const OhmdDeviceInfo& info() const { return info_; }
  const std::vector<OhmdDeviceInfo>& devices() const { return devices_; }

  // Updates the context and reads the pose.
  Expected<HeadReading> read();

  // For the "External Device" only: one IMU sample fused by OpenHMD (dt seconds, gyro rad/s and
  // accel m/s^2 in the openxr frame). False when the device does not take external samples.
  bool feed_external_imu(float dt_s, const std::array<float, 3>& gyro_radps,
                         const std::array<float, 3>& accel_mps2);

 private:
  struct Handles;
  explicit OpenHmdHeadset(std::unique_ptr<Handles> h);
  std::unique_ptr<Handles> h_;
  OhmdDeviceInfo info_;
  std::vector<OhmdDeviceInfo> devices_;
};

// Detects a device that stopped updating: OpenHMD keeps returning the last pose of a headset
// that was unplugged or whose tracking stopped. A live IMU fusion output is never bit-identical
// for long; the null devices are, by design, and are never checked.
class FrozenDetector {
 public:
  explicit FrozenDetector(int64_t timeout_ns) : timeout_ns_(timeout_ns) {}
  // Returns true while the value has been bit-identical for longer than the timeout
  // (timeout 0 = never frozen).
  bool observe(const std::array<float, 4>& value, int64_t now_mono_ns);

 private:
  int64_t timeout_ns_;
  std::array<float, 4> last_{};
  bool have_last_ = false;
  int64_t changed_at_ns_ = 0;
};

}  // namespace mimic::headset_gateway
