#include "mimic/ros2_gateway/convert.hpp"

#include <cmath>

#include "mimic/motion/body_model.hpp"
#include "mimic/ros2/names.hpp"

namespace mimic::ros2_gateway {
namespace {

ros2::Quaternion to_ros(const msg::Quaternion& q) {
  ros2::Quaternion r;
  r.x(q.x());
  r.y(q.y());
  r.z(q.z());
  r.w(q.w());
  return r;
}

template <class M>
ros2::JointState joints(const M& m) {
  ros2::JointState s;
  s.header(to_ros_header(m.header()));
  s.name(m.names());
  s.position(m.positions());
  s.velocity(m.velocities());
  return s;
}

std::string segment_name(uint32_t id) {
  for (const auto& s : motion::kMvnSegments)
    if (s.id == id) return s.mvn_name;
  return "segment_" + std::to_string(id);
}

}  // namespace

ros2::Header to_ros_header(const msg::Header& h) {
  ros2::Header r;
  r.stamp(ros2::to_time(h.publish_stamp_ns() != 0 ? h.publish_stamp_ns() : h.source_stamp_ns()));
  r.frame_id(h.frame_id());
  return r;
}

ros2::JointState to_ros(const msg::JointState& m) {
  auto s = joints(m);
  s.effort(m.efforts());
  return s;
}
ros2::JointState to_ros(const msg::JointCommand& m) { return joints(m); }
ros2::JointState to_ros(const msg::JointTarget& m) { return joints(m); }

ros2::TFMessage to_tf(const msg::BodyPose& m, const std::string& parent,
                      const std::string& prefix) {
  ros2::TFMessage tf;
  auto header = to_ros_header(m.header());
  header.frame_id(parent);
  for (const auto& seg : m.segments()) {
    ros2::TransformStamped t;
    t.header(header);
    t.child_frame_id(prefix + segment_name(seg.id()));
    t.transform().translation().x(seg.position().x());
    t.transform().translation().y(seg.position().y());
    t.transform().translation().z(seg.position().z());
    t.transform().rotation(to_ros(seg.orientation()));
    tf.transforms().push_back(std::move(t));
  }
  return tf;
}

std::optional<ros2::PoseStamped> to_pose(const msg::HandTarget& m, bool left) {
  const auto& g = left ? m.left() : m.right();
  if (!g.valid()) return std::nullopt;
  ros2::PoseStamped p;
  p.header(to_ros_header(m.header()));
  p.pose().position().x(g.pose().position().x());
  p.pose().position().y(g.pose().position().y());
  p.pose().position().z(g.pose().position().z());
  p.pose().orientation(to_ros(g.pose().orientation()));
  return p;
}

ros2::CompressedImage to_ros(const msg::CompressedImage& m) {
  ros2::CompressedImage c;
  c.header(to_ros_header(m.header()));
  c.format(m.format());
  c.data(m.data());
  return c;
}

ros2::Image to_ros(const msg::ColorImage& m) {
  ros2::Image i;
  i.header(to_ros_header(m.header()));
  i.height(m.height());
  i.width(m.width());
  i.encoding(m.encoding());
  i.is_bigendian(0);
  i.step(m.step());
  i.data(m.data());
  return i;
}

std::optional<msg::WalkCommand> to_walk(const ros2::Twist& t, const std::string& robot) {
  if (!std::isfinite(t.linear().x()) || !std::isfinite(t.linear().y()) ||
      !std::isfinite(t.angular().z()))
    return std::nullopt;
  msg::WalkCommand w;
  w.robot(robot);
  w.forward_mps(t.linear().x());
  w.side_mps(t.linear().y());
  w.turn_radps(t.angular().z());
  return w;
}

std::optional<msg::JointTarget> to_target(const ros2::JointState& s, const std::string& robot) {
  const size_t n = s.name().size();
  if (n == 0 || s.position().size() != n || (!s.velocity().empty() && s.velocity().size() != n))
    return std::nullopt;
  for (double q : s.position())
    if (!std::isfinite(q)) return std::nullopt;
  for (double v : s.velocity())
    if (!std::isfinite(v)) return std::nullopt;
  msg::JointTarget t;
  t.robot(robot);
  t.names(s.name());
  t.positions(s.position());
  t.velocities(s.velocity());
  t.tracking_confidence(1.0f);
  t.persons_in_view(1);
  t.header().frame_id(s.header().frame_id());
  return t;
}

}  // namespace mimic::ros2_gateway
