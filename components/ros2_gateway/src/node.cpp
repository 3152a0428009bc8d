#include "node.hpp"

#include "mimic/core/clock.hpp"
#include "mimic/msg/all.hpp"
#include "mimic/ros2/names.hpp"
#include "mimic/ros2_gateway/convert.hpp"

namespace mimic::ros2_gateway {
namespace {

dds::Qos qos_of(const Mapping& m, const dds::Qos& dflt) {
  if (m.qos.empty()) return dflt;
  return *dds::Qos::by_name(m.qos);  // checked when the mapping was parsed
}

// "a_b/c" -> "a_b_c": a health counter name per mapping
std::string counter_name(const Mapping& m) {
  std::string s = m.kind + "_" + (m.publish ? m.from : m.to);
  for (auto& c : s)
    if (c == '/') c = '_';
  return s;
}

}  // namespace

void Ros2GatewayNode::add(const Mapping& m, Context& ctx) {
  auto& dp = ctx.participant();
  auto b = std::make_unique<Bridge>();
  b->name = (m.publish ? m.from : *ros2::ros_topic(m.dds_ros)) + " -> " +
            (m.publish ? *ros2::ros_topic(m.dds_ros) : m.to);
  b->counter = counter_name(m);
  Bridge* self = b.get();
  // mimic -> ROS 2: In read with mimic's QoS for the topic, Out written on the ROS 2 topic
  auto forward = [&](auto in_tag, auto out_tag, const dds::Qos& in_qos, const dds::Qos& out_qos,
                     auto convert) {
    using In = typename decltype(in_tag)::type;
    using Out = typename decltype(out_tag)::type;
    std::shared_ptr<dds::Reader<In>> in = dp.reader<In>(m.from, in_qos);
    std::shared_ptr<dds::Writer<Out>> out = dp.writer<Out>(m.dds_ros, qos_of(m, out_qos));
    wakeup_.attach(*in);
    self->pump = [in, out, self, convert] {
      In s;
      while (in->take_next(s)) {
        out->write_verbatim(convert(s));
        ++self->forwarded;
      }
    };
  };
  const auto sensor = dds::Qos::sensor_stream();
  const auto ros_default = dds::Qos::ros2_default();
  const auto ros_sensor = dds::Qos::ros2_sensor_data();
  auto tag = [](auto x) { return std::type_identity<decltype(x)>{}; };
  if (m.kind == "joint_state") {
    forward(tag(msg::JointState{}), tag(ros2::JointState{}), sensor, ros_default,
            [](const msg::JointState& s) { return to_ros(s); });
  } else if (m.kind == "joint_command") {
    forward(tag(msg::JointCommand{}), tag(ros2::JointState{}), sensor, ros_default,
            [](const msg::JointCommand& s) { return to_ros(s); });
  } else if (m.kind == "joint_target") {
    forward(tag(msg::JointTarget{}), tag(ros2::JointState{}), sensor, ros_default,
            [](const msg::JointTarget& s) { return to_ros(s); });
  } else if (m.kind == "body_tf") {
    const std::string parent = m.parent_frame, prefix = m.frame_prefix;
    forward(tag(msg::BodyPose{}), tag(ros2::TFMessage{}), sensor, ros_default,
            [parent, prefix](const msg::BodyPose& s) { return to_tf(s, parent, prefix); });
  } else if (m.kind == "stereo_view") {
    forward(tag(msg::CompressedImage{}), tag(ros2::CompressedImage{}), dds::Qos::video(),
            ros_sensor, [](const msg::CompressedImage& s) { return to_ros(s); });
  } else if (m.kind == "camera_image") {
    forward(tag(msg::ColorImage{}), tag(ros2::Image{}), dds::Qos::video(), ros_sensor,
            [](const msg::ColorImage& s) { return to_ros(s); });
  } else if (m.kind == "hand_target") {
    std::shared_ptr<dds::Reader<msg::HandTarget>> in = dp.reader<msg::HandTarget>(m.from, sensor);
    std::shared_ptr<dds::Writer<ros2::PoseStamped>> left =
        dp.writer<ros2::PoseStamped>(m.dds_ros + "/left", qos_of(m, ros_default));
    std::shared_ptr<dds::Writer<ros2::PoseStamped>> right =
        dp.writer<ros2::PoseStamped>(m.dds_ros + "/right", qos_of(m, ros_default));
    wakeup_.attach(*in);
    b->name = m.from + " -> " + *ros2::ros_topic(m.dds_ros) + "/{left,right}";
    self->pump = [in, left, right, self] {
      msg::HandTarget s;
      while (in->take_next(s)) {
        if (auto p = to_pose(s, true)) left->write_verbatim(*p);
        if (auto p = to_pose(s, false)) right->write_verbatim(*p);
        ++self->forwarded;
      }
    };
  } else if (m.kind == "walk_twist") {
    // a ROS 2 input: read best effort (matches every writer), written as mimic's producers do
    std::shared_ptr<dds::Reader<ros2::Twist>> in =
        dp.reader<ros2::Twist>(m.dds_ros, qos_of(m, ros_sensor));
    std::shared_ptr<dds::Writer<msg::WalkCommand>> out = dp.writer<msg::WalkCommand>(m.to, sensor);
    wakeup_.attach(*in);
    const std::string robot = cfg_.robot;
    self->pump = [in, out, self, robot] {
      ros2::Twist t;
      while (in->take_next(t)) {
        auto w = to_walk(t, robot);
        if (!w) {
          ++self->refused;
          continue;
        }
        w->header().source_stamp_ns(wall_now_ns());
        out->write(*w);
        ++self->forwarded;
      }
    };
  } else if (m.kind == "joint_goal") {
    std::shared_ptr<dds::Reader<ros2::JointState>> in =
        dp.reader<ros2::JointState>(m.dds_ros, qos_of(m, ros_sensor));
    std::shared_ptr<dds::Writer<msg::JointTarget>> out = dp.writer<msg::JointTarget>(m.to, sensor);
    wakeup_.attach(*in);
    const std::string robot = cfg_.robot;
    self->pump = [in, out, self, robot] {
      ros2::JointState s;
      while (in->take_next(s)) {
        auto t = to_target(s, robot);
        if (!t) {
          ++self->refused;
          continue;
        }
        t->mode(msg::MODE_FULL_BODY);
        t->header().source_stamp_ns(wall_now_ns());
        out->write(*t);
        ++self->forwarded;
      }
    };
  } else {
    throw StartError("mapping kind '" + m.kind + "' has no bridge");  // parse_mapping checked it
  }
  log().info("{}", b->name);
  bridges_.push_back(std::move(b));
}

void Ros2GatewayNode::configure(const Config& cfg, Context& ctx) {
  cfg_ = cfg;
  Expected<std::vector<Mapping>> mappings =
      cfg.mapping.empty() ? parse_mapping(YAML::Load(default_mapping_yaml()), cfg.ros_namespace)
                          : load_mapping(cfg.mapping, cfg.ros_namespace);
  if (!mappings) throw config::ConfigError(mappings.error().message);
  if (mappings->empty()) throw config::ConfigError("mapping: no entries");
  for (const auto& m : *mappings) add(m, ctx);
  log().info("ros2_gateway: {} mappings ({})", bridges_.size(),
             cfg.mapping.empty() ? "built-in" : cfg.mapping);
}

void Ros2GatewayNode::activate(Context& ctx) { ctx.set_status(msg::STATUS_OK); }

StepResult Ros2GatewayNode::step(Context& ctx) {
  wakeup_.wait_for(std::chrono::milliseconds(100));
  for (auto& b : bridges_) {
    b->pump();
    ctx.set_counter(b->counter + "_forwarded", b->forwarded);
    if (b->refused > 0) ctx.set_counter(b->counter + "_refused", b->refused);
  }
  return StepResult::running;
}

}  // namespace mimic::ros2_gateway
