#include "mimic/pose_estimator/estimator.hpp"
#include "mimic/core/clock.hpp"

#include <algorithm>
#include <cmath>

#include "mimic/msg/all.hpp"

namespace mimic::pose_estimator {

// Nose/eyes are skin points; ears a little inside; the rest are limb/trunk radii.
const std::array<double, kBody25> kBody25SurfaceOffsetM = {
    0.00,                      // 0 Nose
    0.05,                      // 1 Neck
    0.05,  0.04,  0.03,        // 2-4 RShoulder RElbow RWrist
    0.05,  0.04,  0.03,        // 5-7 LShoulder LElbow LWrist
    0.09,                      // 8 MidHip
    0.08,  0.05,  0.04,        // 9-11 RHip RKnee RAnkle
    0.08,  0.05,  0.04,        // 12-14 LHip LKnee LAnkle
    0.00,  0.00,  0.01, 0.01,  // 15-18 eyes, ears
    0.025, 0.025, 0.03,        // 19-21 LBigToe LSmallToe LHeel
    0.025, 0.025, 0.03,        // 22-24 RBigToe RSmallToe RHeel
};
const std::array<double, kHandPoints> kHandSurfaceOffsetM = {
    0.020,                       // 0 wrist
    0.012, 0.010, 0.009, 0.008,  // thumb
    0.012, 0.009, 0.008, 0.007,  // index
    0.012, 0.009, 0.008, 0.007,  // middle
    0.012, 0.009, 0.008, 0.007,  // ring
    0.011, 0.008, 0.007, 0.006,  // pinky
};

namespace {

constexpr std::array<size_t, 18> kCocoToBody25 = {0,  1,  2,  3,  4,  5,  6,  7,  9,
                                                  10, 11, 12, 13, 14, 15, 16, 17, 18};
constexpr std::array<size_t, 6> kTorso = {1, 2, 5, 8, 9, 12};

double median_of(double* v, size_t n) {
  std::nth_element(v, v + n / 2, v + n);
  return v[n / 2];
}

}  // namespace

PoseEstimator::PoseEstimator(EstimatorConfig cfg) : cfg_(std::move(cfg)), selector_(cfg_.selector) {
  candidates_.reserve(8);
  candidate_person_.reserve(8);
}

void PoseEstimator::reset() {
  selector_.reset();
  body_hist_ = {};
  hand_hist_ = {};
}

bool PoseEstimator::measure(const DepthView& d, const Intrinsics& k, double sx, double sy, float x,
                            float y, float c, double offset_m, const SamplerConfig& sampler,
                            Point& out) {
  out = Point{};
  out.confidence = c;
  if (!(c >= cfg_.min_confidence) || !std::isfinite(x) || !std::isfinite(y) ||
      (x == 0 && y == 0 && c == 0)) {
    ++stats_.low_confidence;
    return false;
  }
  const double u = x * sx, v = y * sy;
  const auto s = sample_depth(d, u, v, sampler);
  if (!s) {
    ++stats_.no_depth;
    return false;
  }
  if (s->repaired) ++stats_.holes_repaired;
  const Eigen::Vector3d surface = deproject(k, u, v, s->z_m);
  out.p = surface + (offset_m * cfg_.joint_depth_offset_scale) * surface.normalized();
  out.z = s->z_m;
  out.present = true;
  return true;
}

void PoseEstimator::gate_depth(Point* pts, size_t n, double gate_m) {
  if (gate_m <= 0) return;
  std::array<double, kBody25> z{};
  size_t m = 0;
  for (size_t i = 0; i < n; ++i) {
    if (pts[i].present) z[m++] = pts[i].z;
  }
  if (m < 3) return;
  const double med = median_of(z.data(), m);
  for (size_t i = 0; i < n; ++i) {
    if (pts[i].present && std::abs(pts[i].z - med) > gate_m) {
      pts[i].present = false;
      ++stats_.depth_gated;
    }
  }
}

void PoseEstimator::gate_jumps(Point* pts, JointState* hist, size_t n, int64_t stamp_ns) {
  for (size_t i = 0; i < n; ++i) {
    JointState& h = hist[i];
    if (!pts[i].present) continue;
    if (cfg_.max_joint_speed_m_s > 0 && h.valid) {
      const double dt = ns_to_seconds(stamp_ns - h.stamp_ns);
      if (dt >= 0 && dt <= cfg_.jump_memory_s) {
        const double allowed = cfg_.max_joint_speed_m_s * dt + cfg_.jump_margin_m;
        if ((pts[i].p - h.position).norm() > allowed &&
            h.rejected + 1 < cfg_.jump_reacquire_frames) {
          ++h.rejected;
          pts[i].present = false;
          ++stats_.jumps_rejected;
          continue;
        }
      }
    }
    h.position = pts[i].p;
    h.stamp_ns = stamp_ns;
    h.valid = true;
    h.rejected = 0;
  }
}

Expected<void> PoseEstimator::estimate(const msg::Keypoints2D& kp, const msg::DepthImage& depth,
                                       msg::Skeleton& out) {
  auto view = view_of(depth);
  if (!view) return fail(view.error().message);
  const DepthView& d = *view;
  const msg::CameraIntrinsics& ki = depth.intrinsics();
  Intrinsics k;
  k.fx = ki.fx();
  k.fy = ki.fy();
  k.cx = ki.cx();
  k.cy = ki.cy();
  k.width = d.width;
  k.height = d.height;
  if (!(std::isfinite(k.fx) && std::isfinite(k.fy) && k.fx > 0 && k.fy > 0 && std::isfinite(k.cx) &&
        std::isfinite(k.cy))) {
    return fail("depth intrinsics are not set (fx, fy must be positive)");
  }
  if (ki.width() > 0 && ki.height() > 0 &&
      (ki.width() != depth.width() || ki.height() != depth.height())) {
    // intrinsics given for another resolution of the same sensor: rescale
    const double ax = static_cast<double>(depth.width()) / ki.width();
    const double ay = static_cast<double>(depth.height()) / ki.height();
    k.fx *= ax;
    k.cx = (k.cx + 0.5) * ax - 0.5;
    k.fy *= ay;
    k.cy = (k.cy + 0.5) * ay - 0.5;
  }
  // keypoints are in the colour image: registered to the depth image, possibly another size
  const double sx = kp.image_width() > 0 ? static_cast<double>(d.width) / kp.image_width() : 1.0;
  const double sy = kp.image_height() > 0 ? static_cast<double>(d.height) / kp.image_height() : 1.0;
  const bool coco = kp.body_model() == "COCO_18";
  if (!coco && kp.body_model() != "BODY_25") {
    return fail("body model '" + kp.body_model() + "' is not BODY_25 or COCO_18");
  }
  const size_t n_model = coco ? 18 : 25;
  auto body25_of = [&](size_t i) { return coco ? kCocoToBody25[i] : i; };

  ++stats_.frames;
  const int64_t stamp = kp.header().source_stamp_ns();

  // candidates: every detection with enough confident body keypoints
  candidates_.clear();
  candidate_person_.clear();
  for (size_t pi = 0; pi < kp.people().size(); ++pi) {
    const auto& body = kp.people()[pi].body();
    if (body.size() != n_model) {
      ++stats_.malformed_people;
      continue;
    }
    PersonCandidate c;
    int confident = 0;
    Eigen::Vector2d torso_sum(0, 0), all_sum(0, 0);
    int torso_n = 0;
    std::array<double, 3 * kTorso.size()> xyz{};
    size_t n3 = 0;
    for (size_t i = 0; i < n_model; ++i) {
      const auto& q = body[i];
      if (!(q.confidence() >= cfg_.min_confidence) || !std::isfinite(q.x()) ||
          !std::isfinite(q.y()))
        continue;
      ++confident;
      c.score += q.confidence();
      all_sum += Eigen::Vector2d(q.x(), q.y());
      const size_t b = body25_of(i);
      if (std::find(kTorso.begin(), kTorso.end(), b) == kTorso.end()) continue;
      torso_sum += Eigen::Vector2d(q.x(), q.y());
      ++torso_n;
      const auto s = sample_depth(d, q.x() * sx, q.y() * sy, cfg_.sampler);
      if (s) {
        const Eigen::Vector3d p = deproject(k, q.x() * sx, q.y() * sy, s->z_m);
        xyz[n3] = p.x();
        xyz[kTorso.size() + n3] = p.y();
        xyz[2 * kTorso.size() + n3] = p.z();
        ++n3;
      }
    }
    if (confident < cfg_.min_person_keypoints) continue;
    c.centroid_px =
        torso_n > 0 ? Eigen::Vector2d(torso_sum / torso_n) : Eigen::Vector2d(all_sum / confident);
    if (n3 > 0) {
      c.anchor_m =
          Eigen::Vector3d(median_of(xyz.data(), n3), median_of(xyz.data() + kTorso.size(), n3),
                          median_of(xyz.data() + 2 * kTorso.size(), n3));
    }
    candidates_.push_back(c);
    candidate_person_.push_back(pi);
  }
  stats_.persons_in_view = static_cast<uint32_t>(candidates_.size());
  selector_.set_image_centre(
      Eigen::Vector2d((kp.image_width() > 0 ? kp.image_width() : depth.width()) / 2.0 - 0.5,
                      (kp.image_height() > 0 ? kp.image_height() : depth.height()) / 2.0 - 0.5));
  const Selection sel = selector_.select(candidates_);
  if (sel.acquired) {
    ++stats_.acquisitions;
    body_hist_ = {};
    hand_hist_ = {};
  }

  // the message: every joint listed, absent until measured
  const bool hands_out = cfg_.publish_hand_joints;
  const size_t n_out = kBody25 + (hands_out ? 2 * kHandPoints : 0);
  out.header().source_stamp_ns(stamp);
  out.header().frame_id(cfg_.output_operator_frame ? cfg_.operator_frame_id : cfg_.camera_frame_id);
  out.person_id(sel.person_id);
  out.persons_in_view(stats_.persons_in_view);
  out.joint_set(hands_out ? "BODY_25_HANDS" : "BODY_25");
  out.joints().resize(n_out);
  for (size_t i = 0; i < n_out; ++i) {
    auto& j = out.joints()[i];
    j.id(static_cast<uint32_t>(i));
    j.present(false);
    j.confidence(0.0f);
    j.position(msg::Vector3{});
  }
  out.left_hand_valid(false);
  out.right_hand_valid(false);
  out.left_hand(msg::Pose{});
  out.right_hand(msg::Pose{});
  if (!sel.index) {
    ++stats_.no_person;
    return {};
  }
  const msg::Person2D& person = kp.people()[candidate_person_[*sel.index]];

  // body
  std::array<Point, kBody25> body{};
  for (size_t i = 0; i < n_model; ++i) {
    const size_t b = body25_of(i);
    const auto& q = person.body()[i];
    measure(d, k, sx, sy, q.x(), q.y(), q.confidence(), kBody25SurfaceOffsetM[b], cfg_.sampler,
            body[b]);
  }
  if (coco) {
    body[8] = Point{};
    if (body[9].present && body[12].present) {
      body[8].p = 0.5 * (body[9].p + body[12].p);
      body[8].z = 0.5 * (body[9].z + body[12].z);
      body[8].confidence = std::min(body[9].confidence, body[12].confidence);
      body[8].present = true;
    }
  }
  gate_depth(body.data(), kBody25, cfg_.body_depth_gate_m);
  gate_jumps(body.data(), body_hist_.data(), kBody25, stamp);

  // hands
  std::array<std::array<Point, kHandPoints>, 2> hands{};
  SamplerConfig hand_sampler = cfg_.sampler;
  if (cfg_.hand_radius_px >= 0) hand_sampler.radius_px = cfg_.hand_radius_px;
  for (int h = 0; h < 2; ++h) {
    const auto& src = h == 0 ? person.left_hand() : person.right_hand();
    auto& pts = hands[static_cast<size_t>(h)];
    if (src.size() != kHandPoints) continue;
    for (size_t i = 0; i < kHandPoints; ++i) {
      measure(d, k, sx, sy, src[i].x(), src[i].y(), src[i].confidence(), kHandSurfaceOffsetM[i],
              hand_sampler, pts[i]);
    }
    gate_depth(pts.data(), kHandPoints, cfg_.hand_depth_gate_m);
    gate_jumps(pts.data(), hand_hist_.data() + static_cast<size_t>(h) * kHandPoints, kHandPoints,
               stamp);
  }

  // output frame
  const Eigen::Isometry3d t =
      cfg_.output_operator_frame ? cfg_.camera_in_operator : Eigen::Isometry3d::Identity();
  auto put = [&](size_t idx, const Point& p) {
    if (!p.present) return;
    auto& j = out.joints()[idx];
    const Eigen::Vector3d q = t * p.p;
    j.present(true);
    j.confidence(p.confidence);
    j.position(msg::Vector3{});
    j.position().x(q.x());
    j.position().y(q.y());
    j.position().z(q.z());
  };
  for (size_t i = 0; i < kBody25; ++i) put(i, body[i]);
  if (hands_out) {
    for (size_t i = 0; i < kHandPoints; ++i) {
      put(kLeftHandJointBase + i, hands[0][i]);
      put(kRightHandJointBase + i, hands[1][i]);
    }
  }
  for (int h = 0; h < 2; ++h) {
    const auto& pts = hands[static_cast<size_t>(h)];
    HandPoints hp;
    HandPresent present;
    for (size_t i = 0; i < kHandPoints; ++i) {
      hp[i] = pts[i].p;
      present[i] = pts[i].present;
    }
    const auto r = palm_frame(hp, present, h == 0 ? Hand::left : Hand::right);
    if (!r) continue;
    const Point& wrist = pts[0].present ? pts[0] : body[h == 0 ? 7 : 4];
    if (!wrist.present) continue;
    const Eigen::Quaterniond q(t.linear() * *r);
    const Eigen::Vector3d pos = t * wrist.p;
    msg::Pose pose;
    pose.position().x(pos.x());
    pose.position().y(pos.y());
    pose.position().z(pos.z());
    pose.orientation().w(q.w());
    pose.orientation().x(q.x());
    pose.orientation().y(q.y());
    pose.orientation().z(q.z());
    ++stats_.hand_frames;
    if (h == 0) {
      out.left_hand_valid(true);
      out.left_hand(pose);
    } else {
      out.right_hand_valid(true);
      out.right_hand(pose);
    }
  }
  return {};
}

}  // namespace mimic::pose_estimator
