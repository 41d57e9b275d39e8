#pragma once
// Helpers the C++ tests share (kPi comes from simpnet/types.h): the UR5e loaded once, configurations from values, the folded arm, random scenes.
#include <simpnet/robot.h>
#include <simpnet/scene.h>
#include <simpnet/types.h>

#include <fstream>
#include <initializer_list>
#include <random>
#include <sstream>
#include <string>

#include "random_config.h"

namespace simpnet::test {

/// The shipped UR5e, loaded once per test binary.
inline const Robot& ur5e() {
  static const Robot robot = Robot::ur5e();
  return robot;
}

/// The text of tests/data/<name> ("" when missing).
inline std::string test_data(const std::string& name) {
  std::ifstream in(std::string(SIMPNET_TEST_DATA_DIR) + "/" + name);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A hand-written 7-DOF arm (alternating yaw and pitch joints, cylinder links, a box hand on a
/// fixed joint), with `base_geometry` for the base link.
inline std::string seven_dof_urdf(const std::string& base_geometry =
                               "<cylinder radius=\"0.08\" length=\"0.1\"/>") {
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"arm7\">\n";
  xml += "<link name=\"base\"><collision><origin xyz=\"0 0 0.05\"/><geometry>" + base_geometry +
         "</geometry></collision></link>\n";
  std::string parent = "base";
  for (int i = 1; i <= 7; ++i) {
    const std::string link = "link" + std::to_string(i);
    const char* axis = i % 2 ? "0 0 1" : "0 1 0";  // alternate yaw and pitch joints
    xml += "<joint name=\"joint" + std::to_string(i) + "\" type=\"revolute\"><parent link=\"" +
           parent + "\"/><child link=\"" + link + "\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"" + axis +
           "\"/><limit lower=\"-2.5\" upper=\"2.5\" effort=\"10\" "
           "velocity=\"1\"/></joint>\n";
    xml += "<link name=\"" + link +
           "\"><collision><origin xyz=\"0 0 0.1\"/><geometry><cylinder radius=\"0.04\" "
           "length=\"0.15\"/></geometry></collision></link>\n";
    parent = link;
  }
  xml += "<joint name=\"flange\" type=\"fixed\"><parent link=\"link7\"/><child link=\"hand\"/>"
         "<origin xyz=\"0 0 0.1\"/></joint>\n"
         "<link name=\"hand\"><collision><geometry><box size=\"0.05 0.1 0.02\"/></geometry>"
         "</collision></link>\n</robot>\n";
  return xml;
}

/// A configuration from its joint values.
inline Config config(std::initializer_list<double> values) {
  Config q(static_cast<Eigen::Index>(values.size()));
  Eigen::Index j = 0;
  for (double v : values) q[j++] = v;
  return q;
}

using bench::random_config;  // random_config.h (tests/support), shared with the benchmarks

/// The UR5e folded above the table, panned to `pan` (shoulder lift `lift`).
inline Config arm(double pan, double lift = -1.2) { return config({pan, lift, 1.2, -1.57, -1.57, 0.0}); }

/// Random scenes of oriented boxes, cylinders and spheres around the arm.
inline Scene random_scene(std::mt19937& rng, int obstacles) {
  std::uniform_real_distribution<double> pos(-0.9, 0.9), height(-0.2, 1.0), size(0.03, 0.4),
      angle(-3.2, 3.2);
  Scene scene;
  for (int i = 0; i < obstacles; ++i) {
    const Eigen::Vector3d c(pos(rng), pos(rng), height(rng));
    const Eigen::Quaterniond o(Eigen::AngleAxisd(angle(rng), Eigen::Vector3d(pos(rng), pos(rng), 1).normalized()));
    switch (i % 3) {
      case 0: scene.add_box(c, {size(rng), size(rng), size(rng)}, o); break;
      case 1: scene.add_cylinder(c, size(rng) / 3, size(rng), o); break;
      default: scene.add_sphere(c, size(rng) / 3); break;
    }
  }
  return scene;
}

}  // namespace simpnet::test
