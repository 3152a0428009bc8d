#pragma once
// Rotations and the frame conversions of the headset gateway (docs/devices.md, "Frames").
//
// mimic's operator frame: x forward, y left, z up (right-handed), the frame of every operator/*
// topic. Headset SDKs use others:
//
//   frame     axes                                      handedness  used by
//   operator  x forward, y left,  z up                  right       mimic, ROS REP 103
//   openxr    x right,   y up,    z backward (-z fwd)   right       OpenHMD, OpenXR, OpenGL
//   unity     x right,   y up,    z forward             left        Unity (most Quest apps)
//
// A vector is re-expressed with the basis change M (v_op = M v). A rotation follows the same
// change: its axis is M a and, when M flips handedness (det M = -1), its angle changes sign, so
//   q_op = (w,  M v)   for a proper M   (openxr)
//   q_op = (w, -M v)   for an improper M (unity)
// where (w, v) is the scalar-first quaternion. Both the device's body axes and the world axes
// are re-expressed, so q_op still maps head axes to world axes, now both in the operator frame.
//
//   openxr -> operator:  p = (-z, -x,  y)     q = (w, -qz, -qx,  qy)
//   unity  -> operator:  p = ( z, -x,  y)     q = (w, -qz,  qx, -qy)
#include <cmath>
#include <cstdint>

namespace mimic::headset_gateway {

struct Vec3 {
  double x = 0;
  double y = 0;
  double z = 0;
};

// Unit quaternion, scalar first (w, x, y, z): mimic's order (msg::Quaternion).
struct Quat {
  double w = 1;
  double x = 0;
  double y = 0;
  double z = 0;
};

enum class SourceFrame : uint8_t { operator_ = 0, openxr = 1, unity = 2 };

inline const char* to_string(SourceFrame f) {
  switch (f) {
    case SourceFrame::operator_: return "operator";
    case SourceFrame::openxr: return "openxr";
    case SourceFrame::unity: return "unity";
  }
  return "?";
}

inline double norm(const Quat& q) {
  return std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
}

inline Quat multiply(const Quat& a, const Quat& b) {
  return {
      a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
      a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}

inline Quat conjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }

// Rotates v by the unit quaternion q (q v q*).
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  const Quat r = multiply(multiply(q, Quat{0, v.x, v.y, v.z}), conjugate(q));
  return {r.x, r.y, r.z};
}

// Rotation by angle_rad about the unit axis (ax, ay, az), right-hand rule.
inline Quat axis_angle(double ax, double ay, double az, double angle_rad) {
  const double s = std::sin(angle_rad / 2);
  return {std::cos(angle_rad / 2), ax * s, ay * s, az * s};
}

inline Vec3 to_operator(const Vec3& p, SourceFrame from) {
  switch (from) {
    case SourceFrame::operator_: return p;
    case SourceFrame::openxr: return {-p.z, -p.x, p.y};
    case SourceFrame::unity: return {p.z, -p.x, p.y};
  }
  return p;
}

inline Quat to_operator(const Quat& q, SourceFrame from) {
  switch (from) {
    case SourceFrame::operator_: return q;
    case SourceFrame::openxr: return {q.w, -q.z, -q.x, q.y};
    case SourceFrame::unity: return {q.w, -q.z, q.x, -q.y};
  }
  return q;
}

// Inverses of to_operator (used by the UDP sender tool and tests).
inline Vec3 from_operator(const Vec3& p, SourceFrame to) {
  switch (to) {
    case SourceFrame::operator_: return p;
    case SourceFrame::openxr: return {-p.y, p.z, -p.x};
    case SourceFrame::unity: return {-p.y, p.z, p.x};
  }
  return p;
}

inline Quat from_operator(const Quat& q, SourceFrame to) {
  switch (to) {
    case SourceFrame::operator_: return q;
    case SourceFrame::openxr: return {q.w, -q.y, q.z, -q.x};
    case SourceFrame::unity: return {q.w, q.y, -q.z, -q.x};
  }
  return q;
}

// OpenHMD's OHMD_ROTATION_QUAT is float[4] in (x, y, z, w) order, in the openxr frame.
inline Quat openhmd_rotation_to_operator(const float xyzw[4]) {
  return to_operator(Quat{xyzw[3], xyzw[0], xyzw[1], xyzw[2]}, SourceFrame::openxr);
}

// OpenHMD's OHMD_POSITION_VECTOR is float[3] (x, y, z) metres in the openxr frame.
inline Vec3 openhmd_position_to_operator(const float xyz[3]) {
  return to_operator(Vec3{xyz[0], xyz[1], xyz[2]}, SourceFrame::openxr);
}

}  // namespace mimic::headset_gateway
