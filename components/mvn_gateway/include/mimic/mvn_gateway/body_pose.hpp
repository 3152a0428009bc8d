#pragma once
// A decoded MVN pose sample as the mimic message mimic::msg::BodyPose ("operator/body_pose").
#include "body.h"  // mimic::msg::BodyPose (IDL-generated)
#include "mimic/mvn_gateway/decoder.hpp"

namespace mimic::mvn_gateway {

constexpr const char* kBodyPoseTopic = "operator/body_pose";
constexpr const char* kFrameId = "mvn_world";

// Fills out from s (reusing out's sequences): header.source_stamp_ns = s.receive_stamp_ns,
// frame_id "mvn_world", positions x position_scale (stream units -> metres), orientations w,x,y,z
// renormalised in double. header.seq / publish_stamp_ns are left to the writer.
void to_body_pose(const PoseSample& s, double position_scale, msg::BodyPose& out);

}  // namespace mimic::mvn_gateway
