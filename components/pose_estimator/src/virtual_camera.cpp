#include "mimic/pose_estimator/virtual_camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mimic/motion/body_model.hpp"
#include "mimic/motion/bvh.hpp"

namespace mimic::pose_estimator {

const std::array<Eigen::Vector3d, 21>& hand_template() {
  // (a, t, n): along the hand to the fingers, towards the thumb side, out of the palm. Metres.
  static const std::array<Eigen::Vector3d, 21> k = {{
      {0.000, 0.000, 0.000},  // 0 wrist
      {0.025, 0.022, 0.010},  {0.048, 0.040, 0.018},
      {0.072, 0.052, 0.022},  {0.095, 0.060, 0.024},  // thumb
      {0.090, 0.028, 0.000},  {0.130, 0.030, 0.004},
      {0.155, 0.031, 0.008},  {0.175, 0.032, 0.011},  // index
      {0.095, 0.008, 0.000},  {0.140, 0.008, 0.004},
      {0.168, 0.008, 0.008},  {0.190, 0.008, 0.011},  // middle
      {0.090, -0.012, 0.000}, {0.132, -0.013, 0.004},
      {0.158, -0.014, 0.008}, {0.178, -0.014, 0.011},  // ring
      {0.080, -0.030, 0.000}, {0.112, -0.034, 0.004},
      {0.132, -0.036, 0.007}, {0.150, -0.037, 0.010},  // pinky
  }};
  return k;
}

namespace {

// Hand axes (a, t, n) in the CMU BVH wrist joint frame (x left, y up, z forward at rest: a T-pose
// with the palms down and the thumbs forward).
Eigen::Matrix3d hand_axes(Hand h) {
  Eigen::Matrix3d m;
  m.col(0) =
      h == Hand::left ? Eigen::Vector3d::UnitX() : Eigen::Vector3d(-Eigen::Vector3d::UnitX());
  m.col(1) = Eigen::Vector3d::UnitZ();
  m.col(2) = -Eigen::Vector3d::UnitY();
  return m;
}

HandPresent all_present() {
  HandPresent p;
  p.fill(true);
  return p;
}

// Radius within which a keypoint counts as "on its own surface" for the occlusion test.
constexpr std::array<double, 25> kBodyVisRadiusM = {
    0.015, 0.06, 0.07, 0.05, 0.04, 0.07, 0.05, 0.04, 0.10, 0.09, 0.07, 0.05, 0.09,
    0.07,  0.05, 0.02, 0.02, 0.03, 0.03, 0.04, 0.04, 0.04, 0.04, 0.04, 0.04};
constexpr double kHandVisRadiusM = 0.02;

struct Capsule {
  Eigen::Vector3d a, b;
  double r;
};

// Ray o = 0, direction d (d.z = 1, so t is the optical-axis depth). A capsule is the union of a
// finite cylinder and two spheres; the nearest hit of the union is the nearest of the three
// (the camera is outside the body).
double hit_sphere(const Eigen::Vector3d& d, const Eigen::Vector3d& centre, double r) {
  const double dd = d.dot(d), b = -d.dot(centre), c = centre.dot(centre) - r * r;
  const double h = b * b - dd * c;
  if (h < 0) return std::numeric_limits<double>::infinity();
  const double t = (-b - std::sqrt(h)) / dd;
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

double hit(const Eigen::Vector3d& d, const Capsule& c) {
  double t = std::min(hit_sphere(d, c.a, c.r), hit_sphere(d, c.b, c.r));
  const Eigen::Vector3d ba = c.b - c.a, oa = -c.a;
  const double baba = ba.dot(ba);
  if (baba < 1e-12) return t;
  const double bard = ba.dot(d), baoa = ba.dot(oa), rdoa = d.dot(oa), oaoa = oa.dot(oa),
               dd = d.dot(d);
  const double a = baba * dd - bard * bard;
  if (a < 1e-12) return t;  // ray along the axis: only the caps can be hit first
  const double b = baba * rdoa - baoa * bard;
  const double cc = baba * oaoa - baoa * baoa - c.r * c.r * baba;
  const double h = b * b - a * cc;
  if (h < 0) return t;
  const double tc = (-b - std::sqrt(h)) / a;
  const double y = baoa + tc * bard;
  if (tc > 0 && y > 0 && y < baba) t = std::min(t, tc);
  return t;
}

void body_capsules(const BodyKeypoints& p, std::vector<Capsule>& out) {
  const auto& k = p.body;
  auto cap = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
    out.push_back({a, b, r});
  };
  const Eigen::Vector3d head = 0.5 * (k[17] + k[18]);
  cap(head, head, 0.095);
  const Eigen::Vector3d nose_dir = (k[0] - head).normalized();
  cap(head, k[0] - 0.01 * nose_dir, 0.01);
  cap(k[1], head, 0.05);
  cap(k[1], k[2], 0.045);
  cap(k[1], k[5], 0.045);
  cap(k[1] + 0.25 * (k[8] - k[1]), k[8], 0.10);
  cap(k[2] + 0.15 * (k[9] - k[2]), k[9], 0.065);
  cap(k[5] + 0.15 * (k[12] - k[5]), k[12], 0.065);
  cap(k[9], k[12], 0.08);
  cap(k[2], k[3], 0.045);
  cap(k[5], k[6], 0.045);
  cap(k[3], k[4], 0.035);
  cap(k[6], k[7], 0.035);
  cap(k[9], k[10], 0.07);
  cap(k[12], k[13], 0.07);
  cap(k[10], k[11], 0.05);
  cap(k[13], k[14], 0.05);
  for (auto [ankle, big, small, heel] :
       {std::array<size_t, 4>{11, 22, 23, 24}, std::array<size_t, 4>{14, 19, 20, 21}}) {
    cap(k[ankle], k[big], 0.035);
    cap(k[ankle], k[small], 0.03);
    cap(k[ankle], k[heel], 0.035);
    cap(k[heel], k[big], 0.03);
  }
  for (const HandPoints* h : {&p.left_hand, &p.right_hand}) {
    const auto& q = *h;
    cap(q[0], q[9], 0.02);
    cap(q[5], q[17], 0.015);
    cap(q[0], q[5], 0.015);
    cap(q[0], q[17], 0.015);
    cap(q[0], q[1], 0.013);
    for (size_t f = 0; f < 5; ++f) {
      const size_t base = 1 + 4 * f;
      const double r = f == 0 ? 0.011 : (f == 4 ? 0.008 : 0.009);
      for (size_t j = base; j < base + 3; ++j) cap(q[j], q[j + 1], r);
    }
  }
}

}  // namespace

Expected<BodyKeypoints> body_keypoints(const motion::Bvh& bvh, const motion::BvhPose& pose,
                                       bool center_root) {
  auto b25 = motion::body25_points(bvh, pose);
  if (!b25) return fail(b25.error().message);
  BodyKeypoints out;
  out.body = *b25;
  const Eigen::Matrix3d& c = motion::bvh_to_operator();
  for (Hand h : {Hand::left, Hand::right}) {
    const int wrist = bvh.index(h == Hand::left ? "LeftHand" : "RightHand");
    if (wrist < 0) return fail("BVH skeleton has no hand joint");
    const Eigen::Isometry3d& w = pose.world[static_cast<size_t>(wrist)];
    const Eigen::Matrix3d axes = hand_axes(h);
    HandPoints& pts = h == Hand::left ? out.left_hand : out.right_hand;
    for (size_t i = 0; i < 21; ++i) pts[i] = c * (w * (axes * hand_template()[i]));
  }
  if (center_root) {
    const int root = bvh.index("Hips");
    if (root < 0) return fail("BVH skeleton has no Hips joint");
    Eigen::Vector3d shift = c * pose.world[static_cast<size_t>(root)].translation();
    shift.z() = 0;
    for (auto& p : out.body) p -= shift;
    for (auto& p : out.left_hand) p -= shift;
    for (auto& p : out.right_hand) p -= shift;
  }
  const auto lp = palm_frame(out.left_hand, all_present(), Hand::left);
  const auto rp = palm_frame(out.right_hand, all_present(), Hand::right);
  if (!lp || !rp) return fail("hand template gives no palm frame");
  out.left_palm = *lp;
  out.right_palm = *rp;
  return out;
}

BodyKeypoints transformed(const BodyKeypoints& b, const Eigen::Isometry3d& t) {
  BodyKeypoints o = b;
  for (auto& p : o.body) p = t * p;
  for (auto& p : o.left_hand) p = t * p;
  for (auto& p : o.right_hand) p = t * p;
  o.left_palm = t.linear() * b.left_palm;
  o.right_palm = t.linear() * b.right_palm;
  return o;
}

msg::CameraIntrinsics to_msg(const Intrinsics& k) {
  msg::CameraIntrinsics m;
  m.width(static_cast<uint32_t>(k.width));
  m.height(static_cast<uint32_t>(k.height));
  m.fx(k.fx);
  m.fy(k.fy);
  m.cx(k.cx);
  m.cy(k.cy);
  return m;
}

VirtualCamera::VirtualCamera(VirtualCameraConfig cfg)
    : cfg_(std::move(cfg)), op_to_cam_(cfg_.camera_in_operator.inverse()), rng_(cfg_.seed) {}

void VirtualCamera::render(const std::vector<BodyKeypoints>& people, int64_t stamp_ns,
                           VirtualFrame& out) {
  const Intrinsics& k = cfg_.intrinsics;
  const int w = k.width, h = k.height;
  const size_t npx = static_cast<size_t>(w) * static_cast<size_t>(h);
  const double inf = std::numeric_limits<double>::infinity();

  // background: wall and floor
  zbuf_.assign(npx, std::numeric_limits<float>::infinity());
  const Eigen::Matrix3d& rc = cfg_.camera_in_operator.linear();
  const double cam_height = cfg_.camera_in_operator.translation().z();
  const Eigen::Vector3d up_in_cam = rc.row(2).transpose();  // operator z axis, camera coordinates
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Eigen::Vector3d d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
      double z = cfg_.background_m > 0 ? cfg_.background_m : inf;
      if (cfg_.floor) {
        const double den = up_in_cam.dot(d);
        if (den < -1e-9) z = std::min(z, -cam_height / den);
      }
      zbuf_[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)] =
          static_cast<float>(z);
    }
  }

  // bodies: capsules in the camera frame, each rasterised over its projected bounding box
  std::vector<BodyKeypoints> cam;
  cam.reserve(people.size());
  for (const auto& p : people) cam.push_back(transformed(p, op_to_cam_));
  std::vector<Capsule> caps;
  caps.reserve(people.size() * 80);
  for (const auto& p : cam) body_capsules(p, caps);
  for (const Capsule& c : caps) {
    const Eigen::Vector3d lo = c.a.cwiseMin(c.b).array() - c.r,
                          hi = c.a.cwiseMax(c.b).array() + c.r;
    int x0 = 0, x1 = w - 1, y0 = 0, y1 = h - 1;
    if (lo.z() > 0.05) {
      double u0 = inf, u1 = -inf, v0 = inf, v1 = -inf;
      for (int i = 0; i < 8; ++i) {
        const Eigen::Vector3d corner((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                                     (i & 4) ? hi.z() : lo.z());
        const double u = k.fx * corner.x() / corner.z() + k.cx,
                     v = k.fy * corner.y() / corner.z() + k.cy;
        u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
      }
      if (u1 < 0 || v1 < 0 || u0 > w - 1 || v0 > h - 1) continue;
      x0 = std::max(0, static_cast<int>(std::floor(u0))),
      x1 = std::min(w - 1, static_cast<int>(std::ceil(u1)));
      y0 = std::max(0, static_cast<int>(std::floor(v0))),
      y1 = std::min(h - 1, static_cast<int>(std::ceil(v1)));
    } else if (hi.z() <= 0) {
      continue;  // behind the camera
    }
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector3d d((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
        const double t = hit(d, c);
        float& z = zbuf_[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)];
        if (t < z) z = static_cast<float>(t);
      }
    }
  }
  clean_.resize(npx);
  for (size_t i = 0; i < npx; ++i) clean_[i] = zbuf_[i] <= cfg_.max_range_m ? zbuf_[i] : 0.0f;

  // keypoints
  std::normal_distribution<double> n01(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto& kp = out.keypoints;
  kp.header().source_stamp_ns(stamp_ns);
  kp.header().frame_id("camera");
  kp.image_width(static_cast<uint32_t>(w));
  kp.image_height(static_cast<uint32_t>(h));
  kp.body_model("BODY_25");
  kp.people().resize(cam.size());
  std::vector<Eigen::Vector2i> hole_centres;
  auto keypoint = [&](const Eigen::Vector3d& pc, double vis_radius, bool& visible) {
    msg::Keypoint2D q;
    visible = false;
    const auto uv = project(k, pc);
    if (!uv) return q;
    const double ur = std::floor(uv->x() + 0.5), vr = std::floor(uv->y() + 0.5);
    if (ur < 0 || vr < 0 || ur > w - 1 || vr > h - 1) return q;
    const size_t idx = static_cast<size_t>(vr) * static_cast<size_t>(w) + static_cast<size_t>(ur);
    const bool occluded = cfg_.occlusion && static_cast<double>(zbuf_[idx]) <
                                                pc.z() - vis_radius - cfg_.occlusion_margin_m;
    if (occluded && !(cfg_.occluded_confidence > 0)) return q;
    double x = uv->x(), y = uv->y();
    if (cfg_.keypoint_noise_px > 0) {
      x += cfg_.keypoint_noise_px * n01(rng_);
      y += cfg_.keypoint_noise_px * n01(rng_);
    }
    q.x(static_cast<float>(std::clamp(x, 0.0, w - 1.0)));
    q.y(static_cast<float>(std::clamp(y, 0.0, h - 1.0)));
    q.confidence(occluded ? cfg_.occluded_confidence : cfg_.visible_confidence);
    visible = !occluded;
    if (cfg_.keypoint_hole_probability > 0 && u01(rng_) < cfg_.keypoint_hole_probability) {
      const double r = cfg_.hole_radius_px;
      hole_centres.emplace_back(static_cast<int>(ur + std::round((2 * u01(rng_) - 1) * r)),
                                static_cast<int>(vr + std::round((2 * u01(rng_) - 1) * r)));
    }
    return q;
  };
  for (size_t pi = 0; pi < cam.size(); ++pi) {
    auto& person = kp.people()[pi];
    person.person_id(-1);
    person.body().resize(25);
    person.left_hand().resize(21);
    person.right_hand().resize(21);
    for (size_t i = 0; i < 25; ++i) {
      bool vis;
      person.body()[i] = keypoint(cam[pi].body[i], kBodyVisRadiusM[i], vis);
      if (pi == 0) out.body_visible[i] = vis;
    }
    for (size_t i = 0; i < 21; ++i) {
      bool vis;
      person.left_hand()[i] = keypoint(cam[pi].left_hand[i], kHandVisRadiusM, vis);
      if (pi == 0) out.left_hand_visible[i] = vis;
      person.right_hand()[i] = keypoint(cam[pi].right_hand[i], kHandVisRadiusM, vis);
      if (pi == 0) out.right_hand_visible[i] = vis;
    }
  }
  if (!people.empty()) {
    out.truth_operator = people[0];
    out.truth_camera = cam[0];
  }

  // depth image: noise, dropouts, edges, holes
  std::vector<float> z(clean_);
  if (cfg_.depth_noise) {
    for (size_t i = 0; i < npx; ++i) {
      if (z[i] <= 0) continue;
      const double dz = z[i] - 0.4;
      const double sigma = cfg_.noise_a_m + cfg_.noise_b_per_m * dz * dz;
      z[i] = static_cast<float>(z[i] + sigma * n01(rng_));
    }
  }
  if (cfg_.edge_dropout_probability > 0) {
    std::vector<uint8_t> drop(npx, 0);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const size_t i = static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x);
        const bool jump_r = x + 1 < w && std::abs(clean_[i] - clean_[i + 1]) > cfg_.edge_jump_m;
        const bool jump_d = y + 1 < h && std::abs(clean_[i] - clean_[i + static_cast<size_t>(w)]) >
                                             cfg_.edge_jump_m;
        if ((jump_r || jump_d) && u01(rng_) < cfg_.edge_dropout_probability) drop[i] = 1;
      }
    }
    for (size_t i = 0; i < npx; ++i) {
      if (drop[i]) z[i] = 0;
    }
  }
  if (cfg_.dropout_probability > 0) {
    // geometric skipping: exact per-pixel Bernoulli without a draw per pixel
    const double p = std::min(cfg_.dropout_probability, 0.999);
    std::geometric_distribution<size_t> gap(p);
    for (size_t i = gap(rng_); i < npx; i += 1 + gap(rng_)) z[i] = 0;
  }
  std::uniform_int_distribution<int> ux(0, w - 1), uy(0, h - 1);
  for (int i = 0; i < cfg_.hole_patches; ++i) hole_centres.emplace_back(ux(rng_), uy(rng_));
  std::uniform_int_distribution<int> ur(1, std::max(1, cfg_.hole_radius_px));
  for (const auto& c : hole_centres) {
    const int r = ur(rng_);
    for (int y = std::max(0, c.y() - r); y <= std::min(h - 1, c.y() + r); ++y) {
      for (int x = std::max(0, c.x() - r); x <= std::min(w - 1, c.x() + r); ++x) {
        if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) <= r * r) {
          z[static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x)] = 0;
        }
      }
    }
  }
  auto& dm = out.depth;
  dm.header().source_stamp_ns(stamp_ns);
  dm.header().frame_id("camera");
  dm.intrinsics(to_msg(k));
  dm.width(static_cast<uint32_t>(w));
  dm.height(static_cast<uint32_t>(h));
  dm.step(static_cast<uint32_t>(2 * w));
  dm.encoding("16UC1");
  dm.depth_unit_m(static_cast<float>(cfg_.depth_unit_m));
  dm.data().resize(2 * npx);
  uint8_t* px = dm.data().data();
  for (size_t i = 0; i < npx; ++i) {
    const double units = z[i] > 0 ? std::round(z[i] / cfg_.depth_unit_m) : 0.0;
    const uint16_t v = static_cast<uint16_t>(std::clamp(units, 0.0, 65535.0));
    px[2 * i] = static_cast<uint8_t>(v & 0xff);
    px[2 * i + 1] = static_cast<uint8_t>(v >> 8);
  }
}

}  // namespace mimic::pose_estimator
