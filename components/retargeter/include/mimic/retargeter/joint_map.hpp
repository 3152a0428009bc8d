#pragma once
// One robot joint from one operator quantity: value -> scale, offset -> deadband -> clip.
#include <algorithm>
#include <cmath>
#include <optional>

namespace mimic::retargeter {

struct ScaleClip {
  double scale = 1.0;
  double offset_rad = 0.0;
  double deadband_rad = 0.0;  // minimum movement: changes smaller than this keep the last output
  double lower_rad = -M_PI;
  double upper_rad = M_PI;
};

// Stateful because of the deadband: it remembers the last output.
class JointMap {
 public:
  explicit JointMap(ScaleClip p = {}) : p_(p) {}
  // Returns the joint target; a non-finite input keeps the last output (nullopt before any).
  std::optional<double> apply(double value) {
    if (!std::isfinite(value)) return last_;
    const double target = std::clamp(p_.scale * value + p_.offset_rad, p_.lower_rad, p_.upper_rad);
    if (last_ && std::abs(target - *last_) < p_.deadband_rad) return last_;
    last_ = target;
    return last_;
  }
  void reset() { last_.reset(); }
  const ScaleClip& params() const { return p_; }

 private:
  ScaleClip p_;
  std::optional<double> last_;
};

}  // namespace mimic::retargeter
