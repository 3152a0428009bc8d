#include "mimic/robot_adapter/mjcf.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "mimic/core/xml_escape.hpp"

namespace mimic::robot_adapter {
namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", std::abs(v) < 1e-15 ? 0.0 : v);
  return b;
}

std::string vec(double x, double y, double z) { return num(x) + " " + num(y) + " " + num(z); }

std::string quat(const urdf::Rotation& r) {
  double x, y, z, w;
  r.getQuaternion(x, y, z, w);
  return num(w) + " " + num(x) + " " + num(y) + " " + num(z);
}

bool movable(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
         j.type == urdf::Joint::PRISMATIC;
}

double mass_of(const urdf::Link& l) { return l.inertial ? l.inertial->mass : 0.0; }

struct Gen {
  const robot_model::RobotProfile& profile;
  const MjcfOptions& opt;
  std::map<std::string, size_t> profile_index;  // joint name -> profile index
  std::set<std::string> camera_rigid;           // links rigidly attached to the camera
  MjcfModel out;
  std::ostringstream xml;
  std::vector<std::string> seen_profile_joints;

  void body(const urdf::LinkConstSharedPtr& link, int depth) {
    const std::string ind(static_cast<size_t>(2 * depth), ' ');
    const bool hidden = camera_rigid.count(link->name) > 0;
    const std::string group = hidden ? " group=\"" + std::to_string(kCameraHiddenGroup) + "\"" : "";
    ++out.links;
    if (link->inertial && link->inertial->mass > 0) {
      // MJCF's fullinertia is in the body frame: rotate the URDF inertial frame's tensor into it.
      const auto& in = *link->inertial;
      double qx, qy, qz, qw;
      in.origin.rotation.getQuaternion(qx, qy, qz, qw);
      const double R[3][3] = {
          {1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)},
          {2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)},
          {2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)}};
      const double I[3][3] = {
          {in.ixx, in.ixy, in.ixz}, {in.ixy, in.iyy, in.iyz}, {in.ixz, in.iyz, in.izz}};
      double B[3][3] = {};
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          for (int k = 0; k < 3; ++k)
            for (int l = 0; l < 3; ++l) B[a][b] += R[a][k] * I[k][l] * R[b][l];
      xml << ind << "  <inertial pos=\""
          << vec(in.origin.position.x, in.origin.position.y, in.origin.position.z) << "\" mass=\""
          << num(in.mass) << "\" fullinertia=\"" << num(B[0][0]) << " " << num(B[1][1]) << " "
          << num(B[2][2]) << " " << num(B[0][1]) << " " << num(B[0][2]) << " " << num(B[1][2])
          << "\"/>\n";
    }
    bool any_shape = false;
    for (const auto& child : link->child_links) {
      const auto& p = child->parent_joint->parent_to_joint_origin_transform.position;
      const double len = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      if (len < 0.005) continue;
      const double r = std::clamp(0.12 * len, 0.008, 0.04);
      xml << ind << "  <geom type=\"capsule\" fromto=\"0 0 0 " << vec(p.x, p.y, p.z) << "\" size=\""
          << num(r) << "\"" << group << "/>\n";
      any_shape = true;
    }
    if (mass_of(*link) > 0) {
      // a sphere of the link's mass at density 2000 kg/m^3, at its centre of mass
      const double r =
          std::clamp(std::cbrt(3.0 * mass_of(*link) / (4.0 * M_PI * 2000.0)), 0.008, 0.06);
      const auto& c = link->inertial->origin.position;
      xml << ind << "  <geom type=\"sphere\" pos=\"" << vec(c.x, c.y, c.z) << "\" size=\"" << num(r)
          << "\"" << group << " rgba=\"0.55 0.6 0.7 1\"/>\n";
      any_shape = true;
    }
    if (!any_shape && link->parent_joint && movable(*link->parent_joint)) {
      xml << ind << "  <geom type=\"sphere\" size=\"0.012\"" << group << "/>\n";
    }
    if (link->name == out.camera_link && !out.camera.empty()) {
      // optical frame (z forward, y down) -> MuJoCo camera (looks along -z, y up): 180 deg about x
      xml << ind << "  <camera name=\"" << kCameraName
          << "\" pos=\"0 0 0\" quat=\"0 1 0 0\" fovy=\"" << num(out.camera_fovy_deg) << "\"/>\n";
    }
    for (const auto& child : link->child_links) {
      const auto& j = *child->parent_joint;
      const auto& o = j.parent_to_joint_origin_transform;
      xml << ind << "  <body name=\"" << xml_escape(child->name) << "\" pos=\""
          << vec(o.position.x, o.position.y, o.position.z) << "\" quat=\"" << quat(o.rotation)
          << "\">\n";
      if (movable(j)) {
        auto it = profile_index.find(j.name);
        if (it == profile_index.end()) {
          out.frozen_joints.push_back(j.name);
        } else {
          const auto& ji = profile.joints()[it->second];
          double ax = j.axis.x, ay = j.axis.y, az = j.axis.z;
          const double n = std::sqrt(ax * ax + ay * ay + az * az);
          if (n < 1e-9) throw std::runtime_error("joint " + j.name + " has a zero axis");
          ax /= n, ay /= n, az /= n;
          xml << ind << "    <joint name=\"" << xml_escape(j.name) << "\" type=\""
              << (j.type == urdf::Joint::PRISMATIC ? "slide" : "hinge") << "\" axis=\""
              << vec(ax, ay, az) << "\" limited=\"true\" range=\"" << num(ji.lower_rad) << " "
              << num(ji.upper_rad)
              // stiff joint-limit constraint (default solref 0.02 lets a swinging forearm pass its
              // limit by ~0.02 rad); the time constant stays >= 2 timesteps for stability
              << "\" solreflimit=\"" << num(std::max(0.004, 2 * opt.timestep_s)) << " 1\"/>\n";
          seen_profile_joints.push_back(j.name);
        }
      }
      body(child, depth + 1);
      xml << ind << "  </body>\n";
    }
  }
};

}  // namespace

double vertical_fov_deg(double hfov_deg, int width, int height) {
  const double h = hfov_deg * M_PI / 180.0;
  return 2.0 *
         std::atan(std::tan(h / 2.0) * static_cast<double>(height) / static_cast<double>(width)) *
         180.0 / M_PI;
}

Expected<MjcfModel> build_mjcf(const robot_model::RobotProfile& profile, const MjcfOptions& opt) {
  urdf::ModelInterfaceSharedPtr urdf;
  try {
    urdf = urdf::parseURDFFile(profile.urdf_path());
  } catch (const std::exception& e) {
    return fail("cannot parse URDF " + profile.urdf_path() + ": " + e.what());
  }
  if (!urdf) return fail("cannot parse URDF " + profile.urdf_path());
  const auto base = urdf->getLink(profile.base_link());
  if (!base)
    return fail("URDF " + profile.urdf_path() + " has no base link '" + profile.base_link() + "'");

  Gen g{profile, opt, {}, {}, {}, {}, {}};
  for (size_t i = 0; i < profile.joints().size(); ++i)
    g.profile_index[profile.joints()[i].name] = i;
  g.out.base_body = profile.base_link();
  g.out.joints = profile.joint_names();

  const auto& cam = profile.camera();
  if (opt.camera && !cam.link.empty()) {
    auto cl = urdf->getLink(cam.link);
    if (!cl) return fail("camera link '" + cam.link + "' is not in the URDF");
    g.out.camera = kCameraName;
    g.out.camera_link = cam.link;
    g.out.camera_width = opt.camera_width > 0 ? opt.camera_width : cam.width;
    g.out.camera_height = opt.camera_height > 0 ? opt.camera_height : cam.height;
    g.out.camera_fovy_deg =
        vertical_fov_deg(cam.horizontal_fov_deg, g.out.camera_width, g.out.camera_height);
    // The camera's rigid body: up through fixed joints to the first moving one, then every link
    // attached to that one without a moving joint in between.
    urdf::LinkConstSharedPtr root = cl;
    while (root->parent_joint && !movable(*root->parent_joint) &&
           root->name != profile.base_link()) {
      root = root->getParent();
    }
    std::function<void(const urdf::LinkConstSharedPtr&)> mark =
        [&](const urdf::LinkConstSharedPtr& l) {
          g.camera_rigid.insert(l->name);
          for (const auto& c : l->child_links) {
            if (!movable(*c->parent_joint)) mark(c);
          }
        };
    mark(root);
  }

  const int offw = std::max(g.out.camera_width, 64), offh = std::max(g.out.camera_height, 64);
  auto& x = g.xml;
  x << "<mujoco model=\"" << xml_escape(profile.id()) << "\">\n"
    << "  <!-- generated by robot_adapter from " << xml_escape(profile.urdf_path()) << " -->\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"auto\" balanceinertia=\"true\" "
       "boundmass=\"0.001\" "
       "boundinertia=\"1e-7\"/>\n"
    << "  <option timestep=\"" << num(opt.timestep_s)
    << "\" integrator=\"Euler\" gravity=\"0 0 -9.81\"/>\n"
    << "  <size njmax=\"500\" nconmax=\"200\"/>\n"
    << "  <visual>\n"
    << "    <global offwidth=\"" << offw << "\" offheight=\"" << offh << "\"/>\n"
    << "    <quality shadowsize=\"0\" offsamples=\"0\"/>\n"
    << "    <headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.5 0.5 0.5\" specular=\"0.1 0.1 "
       "0.1\"/>\n"
    << "  </visual>\n"
    << "  <default>\n"
    << "    <joint armature=\"" << num(opt.armature) << "\" damping=\"" << num(opt.damping)
    << "\"/>\n"
    << "    <geom contype=\"" << (opt.floor_contact ? 1 : 0)
    << "\" conaffinity=\"0\" rgba=\"0.8 0.8 0.85 1\" friction=\"0.8 0.01 0.001\"/>\n"
    << "  </default>\n"
    << "  <asset>\n"
    << "    <texture name=\"grid\" type=\"2d\" builtin=\"checker\" width=\"256\" height=\"256\" "
       "rgb1=\"0.25 0.3 0.35\" rgb2=\"0.45 0.5 0.55\"/>\n"
    << "    <material name=\"grid\" texture=\"grid\" texrepeat=\"10 10\" reflectance=\"0\"/>\n"
    << "    <texture name=\"sky\" type=\"skybox\" builtin=\"gradient\" width=\"64\" height=\"64\" "
       "rgb1=\"0.55 0.7 0.9\" rgb2=\"0.1 0.15 0.25\"/>\n"
    << "  </asset>\n"
    << "  <worldbody>\n"
    << "    <light name=\"sun\" directional=\"true\" pos=\"0 0 5\" dir=\"-0.3 0.2 -1\" "
       "castshadow=\"false\" "
       "diffuse=\"0.6 0.6 0.6\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" size=\"10 10 0.05\" material=\"grid\" "
       "contype=\"0\" "
       "conaffinity=\"1\"/>\n";
  if (opt.props) {
    // a few fixed coloured blocks in front of the robot, so the head camera sees something
    x << "    <geom name=\"prop_red\" type=\"box\" pos=\"1.5 0.6 0.25\" size=\"0.25 0.25 0.25\" "
         "rgba=\"0.8 0.15 0.1 1\" "
         "contype=\"0\" conaffinity=\"1\"/>\n"
      << "    <geom name=\"prop_green\" type=\"box\" pos=\"2.0 -0.8 0.4\" size=\"0.2 0.2 0.4\" "
         "rgba=\"0.1 0.7 0.2 1\" "
         "contype=\"0\" conaffinity=\"1\"/>\n"
      << "    <geom name=\"prop_blue\" type=\"cylinder\" pos=\"3.0 0 0.5\" size=\"0.2 0.5\" "
         "rgba=\"0.15 0.3 0.85 1\" "
         "contype=\"0\" conaffinity=\"1\"/>\n";
  }
  x << "    <body name=\"" << xml_escape(base->name) << "\" pos=\"0 0 0\" mocap=\"true\">\n";
  try {
    g.body(base, 2);
  } catch (const std::exception& e) {
    return fail(std::string("URDF -> MJCF: ") + e.what());
  }
  x << "    </body>\n  </worldbody>\n  <actuator>\n";
  for (const auto& ji : profile.joints()) {
    if (std::find(g.seen_profile_joints.begin(), g.seen_profile_joints.end(), ji.name) ==
        g.seen_profile_joints.end()) {
      return fail("profile joint '" + ji.name + "' is not a movable joint below '" +
                  profile.base_link() + "' in " + profile.urdf_path());
    }
    x << "    <position name=\"" << xml_escape(ji.name) << "\" joint=\"" << xml_escape(ji.name)
      << "\" kp=\"" << num(opt.kp) << "\" ctrllimited=\"true\" ctrlrange=\"" << num(ji.lower_rad)
      << " " << num(ji.upper_rad) << "\"";
    if (opt.effort_limits && ji.effort && *ji.effort > 0) {
      x << " forcelimited=\"true\" forcerange=\"" << num(-*ji.effort) << " " << num(*ji.effort)
        << "\"";
    }
    x << "/>\n";
  }
  x << "  </actuator>\n</mujoco>\n";
  g.out.xml = x.str();
  return g.out;
}

}  // namespace mimic::robot_adapter
