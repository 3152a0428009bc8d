#include "mimic/mvn_gateway/body_pose.hpp"

#include <cmath>

namespace mimic::mvn_gateway {

namespace {
void fill(const std::vector<SegmentQuat>& in, double scale, std::vector<msg::Segment>& out) {
  out.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const auto& s = in[i];
    auto& m = out[i];
    m.id(static_cast<uint32_t>(s.id));
    m.position().x(static_cast<double>(s.position[0]) * scale);
    m.position().y(static_cast<double>(s.position[1]) * scale);
    m.position().z(static_cast<double>(s.position[2]) * scale);
    double q[4];
    double n2 = 0;
    for (size_t k = 0; k < 4; ++k) {
      q[k] = static_cast<double>(s.orientation[k]);
      n2 += q[k] * q[k];
    }
    const double inv = 1.0 / std::sqrt(n2);  // the parser guarantees |q| within 1 +- tolerance
    m.orientation().w(q[0] * inv);
    m.orientation().x(q[1] * inv);
    m.orientation().y(q[2] * inv);
    m.orientation().z(q[3] * inv);
  }
}
}  // namespace

void to_body_pose(const PoseSample& s, double position_scale, msg::BodyPose& out) {
  out.header().source_stamp_ns(s.receive_stamp_ns);
  if (out.header().frame_id() != kFrameId) out.header().frame_id(kFrameId);
  out.character_id(s.character_id);
  out.sample_counter(s.sample_counter);
  out.time_code_ms(s.time_code_ms);
  fill(s.segments, position_scale, out.segments());
  fill(s.props, position_scale, out.props());
  fill(s.fingers, position_scale, out.fingers());
}

}  // namespace mimic::mvn_gateway
