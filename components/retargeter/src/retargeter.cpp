#include "mimic/retargeter/retargeter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "mimic/retargeter/rotations.hpp"

namespace mimic::retargeter {

size_t Targets::count() const { return static_cast<size_t>(std::count(set.begin(), set.end(), 1)); }

float GamepadInput::axis(const std::string& name) const {
  if (name == "left_x") return left_x;
  if (name == "left_y") return left_y;
  if (name == "right_x") return right_x;
  if (name == "right_y") return right_y;
  if (name == "left_trigger") return left_trigger;
  if (name == "right_trigger") return right_trigger;
  return 0.0f;
}

LegJoints leg_joints(const robot_model::RobotProfile& p, Side side) {
  const std::string s = side == Side::left ? "L" : "R";
  return {p.index(s + "HipPitch"), p.index(s + "KneePitch"), p.index(s + "HipRoll")};
}

Retargeter::Retargeter(const robot_model::RobotProfile& profile, Mapping mapping,
                       std::unique_ptr<LearnedJoints> learned)
    : profile_(profile), mapping_(std::move(mapping)), learned_(std::move(learned)) {
  body_ = compile(mapping_.body_pose);
  skeleton_ = compile(mapping_.skeleton);
  headset_ = compile(mapping_.headset);
  gamepad_ = compile(mapping_.gamepad);
  derived_ = compile(mapping_.derived);
  current_.assign(profile_.joints().size(), 0.0);
  if (auto neutral = profile_.posture(); neutral) current_ = *neutral;
  if (learned_) {
    for (const auto& name : learned_->joints()) {
      const auto idx = profile_.index(name);
      if (!idx)
        throw std::invalid_argument("learned model predicts '" + name + "', which robot " +
                                    profile_.id() + " lacks");
      learned_index_.push_back(*idx);
    }
    learned_out_.assign(learned_index_.size(), 0.0);
  }
  for (const auto& c : body_) {
    if (c.src.kind == SourceKind::learned &&
        std::find(learned_index_.begin(), learned_index_.end(), c.index) == learned_index_.end())
      throw std::invalid_argument("joint " + profile_.joints()[c.index].name +
                                  " uses source 'learned' but the model has no network for it");
  }
  if (mapping_.hands.enabled) {
    hands_[0].ik = std::make_unique<ChainIk>(profile_, mapping_.hands.left_chain);
    hands_[1].ik = std::make_unique<ChainIk>(profile_, mapping_.hands.right_chain);
  }
}

Retargeter::~Retargeter() = default;

std::vector<Retargeter::Compiled> Retargeter::compile(
    const std::map<std::string, JointSource>& group) {
  std::vector<Compiled> out;
  for (const auto& [joint, src] : group) {
    Compiled c{*profile_.index(joint), src, JointMap(src.map), std::nullopt, std::nullopt};
    if (src.kind == SourceKind::ankle_parallel) {
      const LegJoints l = leg_joints(profile_, src.side);
      c.a = src.ankle_pitch ? l.hip_pitch : l.hip_roll;
      c.b = src.ankle_pitch ? l.knee_pitch : std::nullopt;
      if (!c.a || (src.ankle_pitch && !c.b))
        throw std::invalid_argument(
            "joint " + joint +
            ": ankle_parallel needs the leg's HipPitch/KneePitch/HipRoll joints");
    } else if (src.kind == SourceKind::copy) {
      c.a = profile_.index(src.copy_of);
    }
    out.push_back(std::move(c));
  }
  // derived joints: copies after the joints they copy (ankles read hips/knees of other groups)
  std::stable_sort(out.begin(), out.end(), [](const Compiled& a, const Compiled& b) {
    return a.src.kind != SourceKind::copy && b.src.kind == SourceKind::copy;
  });
  return out;
}

void Retargeter::set(Compiled& c, double value, Targets& out) {
  if (auto v = c.map.apply(value)) {
    out.q[c.index] = *v;
    out.set[c.index] = 1;
  }
}

void Retargeter::set_current(const std::vector<double>& q) {
  if (q.size() == current_.size()) current_ = q;
}

void Retargeter::reset_deadbands() {
  for (auto* g : {&body_, &skeleton_, &headset_, &gamepad_, &derived_})
    for (auto& c : *g) c.map.reset();
}

void Retargeter::map_body(const BodyInput& in, Targets& out) {
  ++(in.has_orientations ? stats_.body_samples : stats_.skeleton_samples);
  auto& group = in.has_orientations ? body_ : skeleton_;
  // torso frame: the chest segment (MVN) or the shoulders/neck/hips (skeleton)
  std::optional<Eigen::Matrix3d> torso;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  if (in.has_orientations && in.segment_valid[kT8]) {
    torso = in.orientation[kT8].toRotationMatrix();
    origin = in.position[kT8];
  } else if (in.point(Point::left_shoulder) && in.point(Point::right_shoulder) &&
             in.point(Point::neck) && in.point(Point::mid_hip)) {
    torso = torso_frame(*in.point(Point::left_shoulder), *in.point(Point::right_shoulder),
                        *in.point(Point::neck), *in.point(Point::mid_hip));
    origin = *in.point(Point::neck);
  }
  std::array<std::optional<ArmAngles>, 2> arms;
  bool incomplete = false;
  if (torso) {
    const Eigen::Matrix3d rt = torso->transpose();
    const Point pts[2][3] = {{Point::left_shoulder, Point::left_elbow, Point::left_wrist},
                             {Point::right_shoulder, Point::right_elbow, Point::right_wrist}};
    for (int s = 0; s < 2; ++s) {
      const auto& sh = in.point(pts[s][0]);
      const auto& el = in.point(pts[s][1]);
      const auto& wr = in.point(pts[s][2]);
      if (!sh || !el || !wr) continue;
      arms[s] = arm_angles(s == 0 ? Side::left : Side::right, Eigen::Vector3d::Zero(),
                           rt * (*el - *sh), rt * (*wr - *sh), last_elbow_yaw_[s]);
      if (arms[s]) last_elbow_yaw_[s] = arms[s]->elbow_yaw;
    }
  }
  bool have_features = false;
  if (learned_ && in.has_orientations) {
    have_features = compute_features(in, features_);
    if (have_features) learned_->predict(features_, learned_out_);
  }
  for (auto& c : group) {
    switch (c.src.kind) {
      case SourceKind::rotation: {
        if (!in.segment_valid[c.src.parent] || !in.segment_valid[c.src.child]) {
          incomplete = true;
          break;
        }
        const Euler e =
            euler_xyz(relative_rotation(in.orientation[c.src.parent], in.orientation[c.src.child]));
        set(c, c.src.axis == 0 ? e.x : (c.src.axis == 1 ? e.y : e.z), out);
        break;
      }
      case SourceKind::arm: {
        const auto& a = arms[c.src.side == Side::left ? 0 : 1];
        if (!a) {
          incomplete = true;
          break;
        }
        double v = 0;
        switch (c.src.arm_angle) {
          case ArmAngle::shoulder_pitch: v = a->shoulder_pitch; break;
          case ArmAngle::shoulder_roll: v = a->shoulder_roll; break;
          case ArmAngle::elbow_yaw: v = a->elbow_yaw; break;
          case ArmAngle::elbow_roll: v = a->elbow_roll; break;
        }
        set(c, v, out);
        break;
      }
      case SourceKind::learned: {
        if (!have_features) {
          incomplete = true;
          break;
        }
        for (size_t k = 0; k < learned_index_.size(); ++k)
          if (learned_index_[k] == c.index) set(c, learned_out_[k], out);
        break;
      }
      default: break;
    }
  }
  // hands (seed 003 method 3)
  hand_goal_[0].reset();
  hand_goal_[1].reset();
  if (mapping_.hands.enabled && torso) {
    Eigen::Isometry3d torso_t = Eigen::Isometry3d::Identity();
    torso_t.linear() = *torso;
    torso_t.translation() = origin;
    const std::optional<Eigen::Isometry3d>* palms[2] = {&in.left_palm, &in.right_palm};
    for (int s = 0; s < 2; ++s) {
      Hand& h = hands_[s];
      if (!h.ik || !*palms[s] || h.q.empty()) continue;
      const Eigen::Isometry3d op = torso_t.inverse() * (**palms[s]);
      if (!h.follower.tracking()) {
        h.follower.start(op, h.ik->forward(h.q));
        continue;
      }
      const Eigen::Isometry3d goal =
          h.follower.target(op, mapping_.hands.position_scale, mapping_.hands.orientation);
      hand_goal_[s] = goal;
      IkResult r = h.ik->solve(goal, h.q, mapping_.hands.orientation);
      ++stats_.ik_solves;
      if (r.position_error_m > mapping_.hands.max_position_error_m) ++stats_.ik_failures;
      h.q = r.q;
      for (size_t k = 0; k < h.q.size(); ++k) {
        const size_t idx = h.ik->joints()[k];
        out.q[idx] = h.q[k];
        out.set[idx] = 1;
      }
    }
  }
  if (incomplete) ++stats_.incomplete_inputs;
}

void Retargeter::start_hands(const std::vector<double>& current_q) {
  for (auto& h : hands_) {
    if (!h.ik) continue;
    h.q.resize(h.ik->size());
    for (size_t k = 0; k < h.q.size(); ++k) {
      const size_t idx = h.ik->joints()[k];
      h.q[k] = idx < current_q.size() ? current_q[idx] : 0.0;
    }
    h.follower.stop();  // starts at the next body sample, from that operator pose
  }
}

void Retargeter::stop_hands() {
  for (auto& h : hands_) {
    h.follower.stop();
    h.q.clear();
  }
}

bool Retargeter::hands_tracking() const {
  return hands_[0].follower.tracking() || hands_[1].follower.tracking();
}

void Retargeter::map_headset(const Eigen::Quaterniond& q, Targets& out) {
  if (!q.coeffs().allFinite()) return;
  const Euler e = euler_xyz(q);
  for (auto& c : headset_) set(c, c.src.axis == 0 ? e.x : (c.src.axis == 1 ? e.y : e.z), out);
}

void Retargeter::map_gamepad(const GamepadInput& pad, double dt_s, Targets& out) {
  dt_s = std::clamp(std::isfinite(dt_s) ? dt_s : 0.0, 0.0, 0.1);
  for (auto& c : gamepad_) {
    const float raw = pad.axis(c.src.gamepad_axis);
    const double a = std::isfinite(raw) ? std::clamp(static_cast<double>(raw), -1.0, 1.0) : 0.0;
    const auto& j = profile_.joints()[c.index];
    if (c.src.kind == SourceKind::stick_rate) {
      const double v = (c.src.invert ? -a : a) * c.src.rate_radps;
      current_[c.index] = j.clamp(current_[c.index] + (std::abs(a) < 0.1 ? 0.0 : v * dt_s));
      set(c, current_[c.index], out);
    } else {
      const double t = std::clamp(c.src.invert ? 1.0 - a : a, 0.0, 1.0);
      set(c, j.lower_rad + t * j.range(), out);
    }
  }
}

void Retargeter::map_derived(Targets& out) {
  for (auto& c : derived_) {
    if (c.src.kind == SourceKind::ankle_parallel) {
      if (c.src.ankle_pitch) {
        if (out.set[*c.a] && out.set[*c.b]) set(c, -(out.q[*c.a] + out.q[*c.b]), out);
      } else if (out.set[*c.a]) {
        set(c, -out.q[*c.a], out);
      }
    } else if (c.src.kind == SourceKind::copy) {
      if (c.a && out.set[*c.a]) set(c, out.q[*c.a], out);
    }
  }
}

}  // namespace mimic::retargeter
