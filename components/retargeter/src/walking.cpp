#include "mimic/retargeter/walking.hpp"
#include "mimic/core/clock.hpp"

#include <algorithm>
#include <cmath>

#include "mimic/retargeter/rotations.hpp"

namespace mimic::retargeter {
namespace {
constexpr double kPaperPeriodS = 0.010;  // seed 001: suit data every 10 ms
double threshold(double v, double min) {
  return std::abs(v) < min ? 0.0 : std::clamp(v, -1.0, 1.0);
}
double heading(const Eigen::Quaterniond& q) {
  const double q0 = q.w(), q1 = q.x(), q2 = q.y(), q3 = q.z();
  return std::atan2(2.0 * (q0 * q3 + q1 * q2), 1.0 - 2.0 * (q2 * q2 + q3 * q3));  // seed 001 eq. 7
}
}  // namespace

void WalkFromBody::reset() {
  count_ = 0;
  head_ = 0;
  odom_.setZero();
}

Walk WalkFromBody::update(int64_t stamp_ns, const Eigen::Vector3d& pelvis,
                          const Eigen::Quaterniond& chest) {
  if (!pelvis.allFinite() || !chest.coeffs().allFinite()) return {};
  if (count_ > 0) {
    const Sample& last = ring_[(head_ + ring_.size() - 1) % ring_.size()];
    if (stamp_ns <= last.t_ns) return {};  // out of order or duplicate: no velocity from it
  }
  ring_[head_] = {stamp_ns, pelvis, chest};
  head_ = (head_ + 1) % ring_.size();
  count_ = std::min(count_ + 1, ring_.size());
  // oldest sample at least window_s old (or the oldest kept)
  const int64_t window_ns = seconds_to_ns(p_.window_s);
  const Sample* start = nullptr;
  for (size_t k = 1; k < count_; ++k) {
    const Sample& s = ring_[(head_ + ring_.size() - 1 - k) % ring_.size()];
    start = &s;
    if (stamp_ns - s.t_ns >= window_ns) break;
  }
  if (start == nullptr) return {};
  const double t = ns_to_seconds(stamp_ns - start->t_ns);
  if (t < 0.5 * p_.window_s) return {};  // not enough history yet
  // eqs. 3-4: displacement in the coordinates rotated by the body heading alpha
  const double alpha = heading(chest);
  const Eigen::Vector3d d = pelvis - start->p;
  const double fwd = d.x() * std::cos(alpha) + d.y() * std::sin(alpha);
  const double strafe = -d.x() * std::sin(alpha) + d.y() * std::cos(alpha);
  // eqs. 5-6 and the x40 scale; eq. 7 and the x20 scale per 10 ms of heading change
  const double n_fwd = threshold(p_.velocity_scale * fwd / t, p_.min_normalised);
  const double n_side = threshold(p_.velocity_scale * strafe / t, p_.min_normalised);
  const double dheading = heading_change(start->q, chest);
  const double n_turn =
      threshold(p_.turn_scale * dheading * (kPaperPeriodS / t), p_.min_normalised);
  return {n_fwd * p_.max_forward_mps, n_side * p_.max_side_mps, n_turn * p_.max_turn_radps};
}

Walk WalkFromBody::limit_to_area(const Walk& w, double dt_s) {
  Walk out = w;
  const double c = std::cos(odom_.z()), s = std::sin(odom_.z());
  // velocity in the start frame
  Eigen::Vector2d v(c * w.forward_mps - s * w.side_mps, s * w.forward_mps + c * w.side_mps);
  const Eigen::Vector2d pos(odom_.x(), odom_.y());
  const Eigen::Vector2d next = pos + v * dt_s;
  if (next.norm() > p_.area_radius_m && next.norm() > pos.norm()) {
    // drop the outward component
    const Eigen::Vector2d radial =
        pos.norm() > 1e-9 ? Eigen::Vector2d(pos.normalized()) : Eigen::Vector2d(v.normalized());
    const double outward = v.dot(radial);
    if (outward > 0) v -= outward * radial;
    out.forward_mps = c * v.x() + s * v.y();
    out.side_mps = -s * v.x() + c * v.y();
  }
  odom_.x() += v.x() * dt_s;
  odom_.y() += v.y() * dt_s;
  odom_.z() += out.turn_radps * dt_s;
  return out;
}

Walk walk_from_sticks(const WalkParams& p, float left_x, float left_y, float right_x) {
  auto dz = [&](float v) {
    if (!std::isfinite(v)) return 0.0;
    const double a = std::clamp(static_cast<double>(v), -1.0, 1.0);
    if (std::abs(a) < p.stick_deadzone) return 0.0;
    return std::copysign((std::abs(a) - p.stick_deadzone) / (1.0 - p.stick_deadzone), a);
  };
  return {-dz(left_y) * p.max_forward_mps, -dz(left_x) * p.max_side_mps,
          -dz(right_x) * p.max_turn_radps};
}

}  // namespace mimic::retargeter
