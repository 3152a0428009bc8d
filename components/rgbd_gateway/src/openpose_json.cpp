#include "mimic/rgbd_gateway/openpose_json.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace mimic::rgbd_gateway {
namespace {

using json = nlohmann::json;

// Reads a flat [x, y, c, ...] array into keypoints. `what` names the field in errors.
Expected<std::vector<msg::Keypoint2D>> triples(const json& a, const std::string& what) {
  if (!a.is_array()) return fail(what + " is not an array");
  if (a.size() % 3 != 0)
    return fail(what + " has " + std::to_string(a.size()) + " values, not x,y,c triples");
  std::vector<msg::Keypoint2D> out(a.size() / 3);
  for (size_t i = 0; i < a.size(); ++i) {
    const json& v = a[i];
    if (!v.is_number()) return fail(what + "[" + std::to_string(i) + "] is not a number");
    const double d = v.get<double>();
    if (!std::isfinite(d) || std::abs(d) > 1e7)
      return fail(what + "[" + std::to_string(i) + "] is out of range");
    auto& k = out[i / 3];
    switch (i % 3) {
      case 0: k.x(static_cast<float>(d)); break;
      case 1: k.y(static_cast<float>(d)); break;
      default:
        if (d < 0) return fail(what + "[" + std::to_string(i) + "]: negative confidence");
        k.confidence(static_cast<float>(std::min(d, 1.0)));  // heat-map peaks can exceed 1 slightly
    }
  }
  return out;
}

}  // namespace

Expected<OpenPoseFrame> parse_openpose_json(std::string_view text, const ParseOptions& opt) {
  const json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return fail("not valid JSON");
  if (!doc.is_object()) return fail("top level is not an object");
  const auto people_it = doc.find("people");
  if (people_it == doc.end()) return fail("no \"people\" array");
  if (!people_it->is_array()) return fail("\"people\" is not an array");
  if (people_it->size() > opt.max_people) {
    return fail(std::to_string(people_it->size()) + " people (more than " +
                std::to_string(opt.max_people) + ")");
  }
  OpenPoseFrame frame;
  for (size_t p = 0; p < people_it->size(); ++p) {
    const json& person = (*people_it)[p];
    const std::string where = "people[" + std::to_string(p) + "].";
    if (!person.is_object()) return fail("people[" + std::to_string(p) + "] is not an object");
    msg::Person2D out;
    out.person_id(-1);
    if (const auto id = person.find("person_id"); id != person.end()) {
      // OpenPose writes [-1] (a list, one id per tracked view) or a plain number
      const json* v = &*id;
      if (v->is_array() && !v->empty()) v = &(*v)[0];
      if (v->is_number_integer()) {
        const auto n = v->get<int64_t>();
        if (n >= INT32_MIN && n <= INT32_MAX) out.person_id(static_cast<int32_t>(n));
      }
    }
    if (const auto body = person.find("pose_keypoints_2d"); body != person.end()) {
      auto k = triples(*body, where + "pose_keypoints_2d");
      if (!k) return fail(k.error().message);
      if (!k->empty()) {
        std::string model;
        if (k->size() == 25) {
          model = "BODY_25";
        } else if (k->size() == 18) {
          model = "COCO_18";
        } else {
          return fail(where + "pose_keypoints_2d has " + std::to_string(k->size()) +
                      " keypoints: not BODY_25 (25) or COCO-18 (18)");
        }
        if (!frame.body_model.empty() && frame.body_model != model) {
          return fail(where + "pose_keypoints_2d is " + model + " but an earlier person is " +
                      frame.body_model);
        }
        frame.body_model = model;
        out.body(std::move(*k));
      }
    }
    for (const char* hand : {"hand_left_keypoints_2d", "hand_right_keypoints_2d"}) {
      const auto h = person.find(hand);
      if (h == person.end()) continue;
      auto k = triples(*h, where + hand);
      if (!k) return fail(k.error().message);
      if (!k->empty() && k->size() != 21) {
        return fail(where + hand + " has " + std::to_string(k->size()) + " keypoints, not 21");
      }
      if (hand[5] == 'l') {
        out.left_hand(std::move(*k));
      } else {
        out.right_hand(std::move(*k));
      }
    }
    frame.people.push_back(std::move(out));
  }
  if (frame.body_model.empty()) frame.body_model = opt.default_body_model;
  return frame;
}

std::optional<int64_t> frame_index(std::string_view name) {
  const auto slash = name.find_last_of('/');
  if (slash != std::string_view::npos) name.remove_prefix(slash + 1);
  size_t end = name.size();
  while (end > 0 && !std::isdigit(static_cast<unsigned char>(name[end - 1]))) --end;
  if (end == 0) return std::nullopt;
  size_t begin = end;
  while (begin > 0 && std::isdigit(static_cast<unsigned char>(name[begin - 1]))) --begin;
  if (end - begin > 18) begin = end - 18;  // fits int64
  int64_t v = 0;
  for (size_t i = begin; i < end; ++i) v = v * 10 + (name[i] - '0');
  return v;
}

}  // namespace mimic::rgbd_gateway
