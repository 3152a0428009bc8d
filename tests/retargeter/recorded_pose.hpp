#pragma once
// BodyPose messages of CMU 01_01 frames, as mvn_gateway would publish them (test and bench input).
#include <vector>

#include "mimic/motion/body_model.hpp"
#include "mimic/msg/all.hpp"

namespace mimic::retargeter::test {

inline const char* kCmuBvh = "/usr/share/assimp/models/BVH/01_01.bvh";

inline msg::BodyPose body_pose_of(const motion::Bvh& bvh, size_t frame) {
  msg::BodyPose b;
  auto segs = motion::mvn_segments(bvh, bvh.pose(frame));
  if (!segs) return b;
  for (size_t i = 0; i < segs->size(); ++i) {
    const auto& s = (*segs)[i];
    msg::Segment m;
    m.id(static_cast<uint32_t>(i + 1));
    m.position().x(s.position_m.x());
    m.position().y(s.position_m.y());
    m.position().z(s.position_m.z());
    m.orientation().w(s.orientation.w());
    m.orientation().x(s.orientation.x());
    m.orientation().y(s.orientation.y());
    m.orientation().z(s.orientation.z());
    b.segments().push_back(m);
  }
  return b;
}

}  // namespace mimic::retargeter::test
