#include "mimic/motion/bvh.hpp"

#include <cmath>
#include <fstream>
#include <sstream>

namespace mimic::motion {
namespace {

class Tokens {
 public:
  explicit Tokens(std::string_view text) : text_(text) {}
  bool next(std::string& out) {
    while (pos_ < text_.size() && std::isspace(static_cast<unsigned char>(text_[pos_]))) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) return false;
    const size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    out.assign(text_.substr(start, pos_ - start));
    return true;
  }
  std::string expect_any() {
    std::string t;
    if (!next(t)) throw std::runtime_error("unexpected end of file");
    return t;
  }
  void expect(const char* word) {
    const std::string t = expect_any();
    if (t != word)
      throw std::runtime_error(std::string("expected '") + word + "', found '" + t + "'");
  }
  double number() {
    const std::string t = expect_any();
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || !std::isfinite(v))
      throw std::runtime_error("bad number '" + t + "'");
    return v;
  }
  int line() const { return line_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  int line_ = 1;
};

Channel channel_of(const std::string& s) {
  if (s == "Xposition") return Channel::x_position;
  if (s == "Yposition") return Channel::y_position;
  if (s == "Zposition") return Channel::z_position;
  if (s == "Xrotation") return Channel::x_rotation;
  if (s == "Yrotation") return Channel::y_rotation;
  if (s == "Zrotation") return Channel::z_rotation;
  throw std::runtime_error("unknown channel '" + s + "'");
}

}  // namespace

Expected<Bvh> Bvh::parse(std::string_view text, double unit_m) {
  Bvh bvh;
  bvh.unit_m_ = unit_m;
  Tokens tok(text);
  try {
    tok.expect("HIERARCHY");
    std::vector<int> stack;
    std::string t = tok.expect_any();
    if (t != "ROOT") throw std::runtime_error("expected ROOT");
    // Iterative parse of the joint tree.
    auto open_joint = [&](const std::string& name, bool end_site) {
      BvhJoint j;
      j.name = name;
      j.parent = stack.empty() ? -1 : stack.back();
      j.end_site = end_site;
      tok.expect("{");
      tok.expect("OFFSET");
      for (int a = 0; a < 3; ++a) j.offset_m[a] = tok.number() * unit_m;
      bvh.joints_.push_back(j);
      stack.push_back(static_cast<int>(bvh.joints_.size()) - 1);
    };
    open_joint(tok.expect_any(), false);
    while (!stack.empty()) {
      t = tok.expect_any();
      if (t == "CHANNELS") {
        BvhJoint& j = bvh.joints_[static_cast<size_t>(stack.back())];
        if (j.end_site) throw std::runtime_error("End Site with channels");
        const double n = tok.number();
        if (n < 0 || n > 6 || n != std::floor(n)) throw std::runtime_error("bad channel count");
        j.first_channel = bvh.channel_count_;
        for (int c = 0; c < static_cast<int>(n); ++c)
          j.channels.push_back(channel_of(tok.expect_any()));
        bvh.channel_count_ += j.channels.size();
      } else if (t == "JOINT") {
        open_joint(tok.expect_any(), false);
      } else if (t == "End") {
        tok.expect("Site");
        open_joint(bvh.joints_[static_cast<size_t>(stack.back())].name + "_end", true);
      } else if (t == "}") {
        stack.pop_back();
      } else {
        throw std::runtime_error("unexpected '" + t + "' in HIERARCHY");
      }
    }
    tok.expect("MOTION");
    tok.expect("Frames:");
    const double frames = tok.number();
    tok.expect("Frame");
    tok.expect("Time:");
    bvh.frame_time_s_ = tok.number();
    if (frames < 0 || frames > 1e7 || bvh.frame_time_s_ <= 0)
      throw std::runtime_error("bad frame header");
    bvh.frames_.reserve(static_cast<size_t>(frames));
    for (size_t f = 0; f < static_cast<size_t>(frames); ++f) {
      std::vector<double> values(bvh.channel_count_);
      for (auto& v : values) v = tok.number();
      bvh.frames_.push_back(std::move(values));
    }
  } catch (const std::exception& e) {
    return fail("BVH line " + std::to_string(tok.line()) + ": " + e.what());
  }
  if (bvh.frames_.empty()) return fail("BVH has no frames");
  return bvh;
}

Expected<Bvh> Bvh::load(const std::string& path, double unit_m) {
  std::ifstream f(path);
  if (!f) return fail("cannot read BVH file '" + path + "'");
  std::stringstream s;
  s << f.rdbuf();
  auto b = parse(s.str(), unit_m);
  if (!b) return fail(path + ": " + b.error().message);
  return b;
}

int Bvh::index(std::string_view name) const {
  for (size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

BvhPose Bvh::pose(size_t frame) const { return pose_of(frames_.at(frame)); }

BvhPose Bvh::pose_of(const std::vector<double>& values) const {
  BvhPose p;
  p.world.resize(joints_.size());
  constexpr double kDeg = M_PI / 180.0;
  for (size_t i = 0; i < joints_.size(); ++i) {
    const BvhJoint& j = joints_[i];
    Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
    local.translation() = j.offset_m;
    Eigen::Vector3d moved = Eigen::Vector3d::Zero();
    Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
    for (size_t c = 0; c < j.channels.size(); ++c) {
      const double v = values.at(j.first_channel + c);
      switch (j.channels[c]) {
        case Channel::x_position: moved.x() = v * unit_m_; break;
        case Channel::y_position: moved.y() = v * unit_m_; break;
        case Channel::z_position: moved.z() = v * unit_m_; break;
        // rotations compose in the order listed (intrinsic): R = R1 * R2 * R3
        case Channel::x_rotation:
          rot = rot * Eigen::AngleAxisd(v * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
          break;
        case Channel::y_rotation:
          rot = rot * Eigen::AngleAxisd(v * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix();
          break;
        case Channel::z_rotation:
          rot = rot * Eigen::AngleAxisd(v * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
          break;
      }
    }
    // a root with position channels is placed by them (its OFFSET is usually zero)
    local.translation() += moved;
    local.linear() = rot;
    p.world[i] = j.parent < 0 ? local : p.world[static_cast<size_t>(j.parent)] * local;
  }
  return p;
}

}  // namespace mimic::motion
