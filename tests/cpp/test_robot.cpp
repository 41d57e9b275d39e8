// Robot: UR5e kinematics against the published DH parameters, URDF loading (trees, fixed-joint
// links riding on their moving ancestor) and its errors.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/resources.h>
#include <simpnet/robot.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

constexpr std::array<double, 6> kA = {0, -0.425, -0.3922, 0, 0, 0};
constexpr std::array<double, 6> kD = {0.1625, 0, 0, 0.1333, 0.0997, 0.0996};
constexpr std::array<double, 6> kAlpha = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};

Eigen::Isometry3d rot_z(double q) { return Eigen::Isometry3d(Eigen::AngleAxisd(q, Eigen::Vector3d::UnitZ())); }
Eigen::Isometry3d rot_x(double a) { return Eigen::Isometry3d(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX())); }
Eigen::Isometry3d trans(double x, double y, double z) {
  return Eigen::Isometry3d(Eigen::Translation3d(x, y, z));
}

/// Standard DH transform of joint i: Rz(q) Tz(d) Tx(a) Rx(alpha).
Eigen::Isometry3d dh(int i, double q) {
  return rot_z(q) * trans(0, 0, kD[i]) * trans(kA[i], 0, 0) * rot_x(kAlpha[i]);
}

/// Frames of the DH chain: out[k] = DH_1 ... DH_k (out[0] = identity).
std::array<Eigen::Isometry3d, 7> dh_frames(const Config& q) {
  std::array<Eigen::Isometry3d, 7> out;
  out[0] = Eigen::Isometry3d::Identity();
  for (int i = 0; i < 6; ++i) out[i + 1] = out[i] * dh(i, q[i]);
  return out;
}

Config random_config(std::mt19937& rng, double range = 2 * kPi) {
  std::uniform_real_distribution<double> u(-range, range);
  Config q(6);
  for (int j = 0; j < 6; ++j) q[j] = u(rng);
  return q;
}

TEST(Robot, Ur5eBasics) {
  const Robot& robot = ur5e();
  EXPECT_EQ(robot.name(), "ur5e");
  EXPECT_EQ(robot.dof(), 6);
  const std::vector<std::string> names = {"shoulder_pan_joint", "shoulder_lift_joint",
                                          "elbow_joint",        "wrist_1_joint",
                                          "wrist_2_joint",      "wrist_3_joint"};
  EXPECT_EQ(robot.joint_names(), names);
  EXPECT_EQ(robot.base_link(), "base_link");
  EXPECT_EQ(robot.tip_link(), "tool0");
  EXPECT_FALSE(robot.urdf_path().empty());
  // Planning bounds default to [-pi, pi] on every joint.
  for (int j = 0; j < 6; ++j) {
    EXPECT_DOUBLE_EQ(robot.lower()[j], -kPi);
    EXPECT_DOUBLE_EQ(robot.upper()[j], kPi);
  }
  // base + 6 moving links; tool0 (on a fixed joint) rides on wrist_3_link.
  ASSERT_EQ(robot.links().size(), 7u);
  EXPECT_EQ(robot.links()[0].name, "base_link");
  EXPECT_EQ(robot.links()[3].name, "forearm_link");
  EXPECT_EQ(robot.links()[6].name, "wrist_3_link");
}

TEST(Robot, EePositionMatchesDhOn1000RandomConfigs) {
  const Robot& robot = ur5e();
  std::mt19937 rng(7);
  double worst = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Config q = random_config(rng);
    const Eigen::Vector3d expected = dh_frames(q)[6].translation();
    worst = std::max(worst, (robot.ee_position(q) - expected).norm());
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Robot, TipFrameOrientationMatchesDh) {
  const Robot& robot = ur5e();
  std::mt19937 rng(8);
  std::vector<Eigen::Isometry3d> frames(robot.links().size());
  for (int trial = 0; trial < 200; ++trial) {
    const Config q = random_config(rng);
    robot.link_frames(q.data(), frames.data());
    const Eigen::Isometry3d expected = dh_frames(q)[6];
    EXPECT_LT((frames.back().matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// Joint i's origin is the DH product of the joints before it, then Tz(d_i) (the URDF header's
// regrouping: Rz commutes with Tz, so the origin sits d_i along the previous z axis).
TEST(Robot, JointPositionsAreJointOriginsInBaseOrder) {
  const Robot& robot = ur5e();
  std::mt19937 rng(9);
  double worst = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const Config q = random_config(rng);
    const RowMatrix p = robot.joint_positions(q);
    ASSERT_EQ(p.rows(), 6);
    ASSERT_EQ(p.cols(), 3);
    const auto frames = dh_frames(q);
    for (int i = 0; i < 6; ++i) {
      const Eigen::Vector3d expected = (frames[i] * trans(0, 0, kD[i])).translation();
      worst = std::max(worst, (p.row(i).transpose() - expected).norm());
    }
    // Row 0 never moves.
    EXPECT_NEAR(p(0, 0), 0.0, 1e-12);
    EXPECT_NEAR(p(0, 1), 0.0, 1e-12);
    EXPECT_NEAR(p(0, 2), 0.1625, 1e-12);
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(Robot, JointPositionsAtZero) {
  // At q = 0 the UR arm lies along -x. Frame axes after the alphas: joint 1-3 axes along world
  // -y (alpha1 = pi/2), joint 4's along world -z (alpha4 = pi/2), joint 5's along -y again.
  const Config zero = Config::Zero(6);
  const RowMatrix p = ur5e().joint_positions(zero);
  const double d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996;
  RowMatrix expected(6, 3);
  expected << 0, 0, d1,            // shoulder pan
      0, 0, d1,                    // shoulder lift (d2 = 0)
      a2, 0, d1,                   // elbow
      a2 + a3, -d4, d1,            // wrist 1
      a2 + a3, -d4, d1 - d5,       // wrist 2
      a2 + a3, -d4 - d6, d1 - d5;  // wrist 3
  EXPECT_LT((p - expected).cwiseAbs().maxCoeff(), 1e-9) << p;
  // The tool flange sits on wrist 3's origin: UR's published zero pose (-0.8172, -0.2329, 0.0628).
  EXPECT_LT((ur5e().ee_position(zero) - Eigen::Vector3d(-0.8172, -0.2329, 0.0628)).norm(), 1e-9);
}

TEST(Robot, JointPositionsRawPointerBatchAndChecks) {
  const Robot& robot = ur5e();
  std::mt19937 rng(10);
  RowMatrix qs(5, 6);
  for (int i = 0; i < 5; ++i) qs.row(i) = random_config(rng).transpose();
  const RowMatrix batch = robot.joint_positions_batch(qs);
  ASSERT_EQ(batch.rows(), 5);
  ASSERT_EQ(batch.cols(), 18);
  for (int i = 0; i < 5; ++i) {
    const Config q = qs.row(i).transpose();
    const RowMatrix single = robot.joint_positions(q);
    double raw[18];
    robot.joint_positions(q.data(), raw);
    for (int k = 0; k < 18; ++k) {
      EXPECT_DOUBLE_EQ(batch(i, k), single(k / 3, k % 3));
      EXPECT_DOUBLE_EQ(raw[k], single(k / 3, k % 3));
    }
  }
  EXPECT_THROW(robot.joint_positions(Config::Zero(5)), std::invalid_argument);
  Config nan = Config::Zero(6);
  nan[2] = std::nan("");
  EXPECT_THROW(robot.joint_positions(nan), std::invalid_argument);
  EXPECT_THROW(robot.ee_position(nan), std::invalid_argument);
  EXPECT_THROW(robot.joint_positions_batch(RowMatrix::Zero(3, 7)), std::invalid_argument);
}

TEST(Robot, BoundsAndSetBounds) {
  Robot robot = ur5e();  // a cheap copy: its bounds are its own
  Config q = Config::Zero(6);
  EXPECT_TRUE(robot.in_bounds(q));
  q[4] = 3.2;
  EXPECT_FALSE(robot.in_bounds(q));
  Config lo = Config::Constant(6, -1.0), hi = Config::Constant(6, 1.0);
  robot.set_bounds(lo, hi);
  EXPECT_EQ(robot.lower(), lo);
  EXPECT_EQ(robot.upper(), hi);
  q[4] = 1.5;
  EXPECT_FALSE(robot.in_bounds(q));
  EXPECT_DOUBLE_EQ(ur5e().upper()[4], kPi);  // the original is untouched
  EXPECT_THROW(robot.set_bounds(hi, lo), std::invalid_argument);
  EXPECT_THROW(robot.set_bounds(Config::Zero(5), hi), std::invalid_argument);
}

TEST(Robot, Ur5eCollisionGeometryIsPrimitives) {
  const Robot& robot = ur5e();
  // The forearm tube: a cylinder of radius 0.055 and length a3 in forearm_link.
  const auto& forearm = robot.links()[3].shapes;
  ASSERT_EQ(forearm.size(), 2u);
  EXPECT_EQ(forearm[1].type, Shape::Type::Cylinder);
  EXPECT_DOUBLE_EQ(forearm[1].radius, 0.055);
  EXPECT_DOUBLE_EQ(forearm[1].length, 0.3922);
  // Adjacent links are never checked against each other.
  const auto& skip = robot.self_collision_skip();
  for (int l = 0; l + 1 < static_cast<int>(robot.links().size()); ++l)
    EXPECT_TRUE(std::binary_search(skip.begin(), skip.end(), std::make_pair(l, l + 1))) << l;
}

// --- a hand-written 7-DOF arm -------------------------------------------------------------

TEST(Robot, LoadsSevenDofUrdfString) {
  const Robot robot = Robot::from_urdf_string(seven_dof_urdf());
  EXPECT_EQ(robot.name(), "arm7");
  EXPECT_EQ(robot.dof(), 7);
  EXPECT_EQ(robot.joint_names().size(), 7u);
  EXPECT_EQ(robot.joint_names().front(), "joint1");
  EXPECT_EQ(robot.base_link(), "base");
  EXPECT_EQ(robot.tip_link(), "hand");
  EXPECT_TRUE(robot.urdf_path().empty());
  // The limits (+-2.5) lie inside [-pi, pi], so they are the planning bounds.
  EXPECT_DOUBLE_EQ(robot.lower()[6], -2.5);
  EXPECT_DOUBLE_EQ(robot.upper()[0], 2.5);
  const RowMatrix p = robot.joint_positions(Config::Zero(7));
  ASSERT_EQ(p.rows(), 7);
  for (int i = 0; i < 7; ++i) {
    // Straight up at q = 0: every joint 0.2 above the previous one.
    EXPECT_NEAR(p(i, 2), 0.2 * (i + 1), 1e-12);
    EXPECT_NEAR(std::hypot(p(i, 0), p(i, 1)), 0.0, 1e-12);
  }
  EXPECT_NEAR(robot.ee_position(Config::Zero(7)).z(), 1.5, 1e-12);
  // The hand (on a fixed joint) rides on link7: one link, its box posed 0.1 up link7's z.
  ASSERT_EQ(robot.links().size(), 8u);
  EXPECT_EQ(robot.links()[7].name, "link7");
  ASSERT_EQ(robot.links()[7].shapes.size(), 2u);
  EXPECT_EQ(robot.links()[7].shape_links[1], "hand");
  EXPECT_NEAR(robot.links()[7].shapes[1].center.z(), 0.1, 1e-12);
  // A chain that starts higher up: the links above the base are not part of the robot.
  const Robot mid = Robot::from_urdf_string(seven_dof_urdf(), "link2", "");
  EXPECT_EQ(mid.dof(), 5);
  EXPECT_EQ(mid.joint_names().front(), "joint3");
  // A tip above moving joints would leave what they move unchecked: refused, naming the first.
  try {
    Robot::from_urdf_string(seven_dof_urdf(), "", "link4");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("joint 'joint5' (revolute) moves link 'link5' off the chain"),
              std::string::npos) << e.what();
  }
}

TEST(Robot, MissingFileIsFileNotFoundError) {
  EXPECT_THROW(Robot::from_urdf("/nonexistent/dir/robot.urdf"), FileNotFoundError);
}

TEST(Robot, MalformedXmlIsInvalidArgument) {
  EXPECT_THROW(Robot::from_urdf_string("<robot name=\"x\"><link name=\"a\">"), std::invalid_argument);
  EXPECT_THROW(Robot::from_urdf_string("not xml at all"), std::invalid_argument);
  EXPECT_THROW(Robot::from_urdf_string(""), std::invalid_argument);
}

TEST(Robot, UnknownBaseOrTipLinkIsInvalidArgument) {
  EXPECT_THROW(Robot::from_urdf_string(seven_dof_urdf(), "no_such_base"), std::invalid_argument);
  EXPECT_THROW(Robot::from_urdf_string(seven_dof_urdf(), "", "no_such_tip"), std::invalid_argument);
  // A tip that is not below the base.
  EXPECT_THROW(Robot::from_urdf_string(seven_dof_urdf(), "link5", "link2"), std::invalid_argument);
}

TEST(Robot, MeshWithoutPackageDirsIsInvalidArgument) {
  const std::string xml = seven_dof_urdf("<mesh filename=\"package://arm/base.stl\"/>");
  try {
    Robot::from_urdf_string(xml);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("package 'arm' is not in package_dirs"), std::string::npos)
        << e.what();
  }
}

// --- URDF trees: fixed-joint links ride on their moving ancestor --------------------------

/// A box of edge 0.01 touching the sphere of `robot`'s shape from URDF link `link` at q: centred
/// 0.009 beyond it along `direction` (world), so its near face is 0.004 from the centre, inside
/// the radius-0.006 sphere.
Eigen::Vector3d beside_shape(const Robot& robot, const std::string& link, const Config& q,
                             const Eigen::Vector3d& direction) {
  std::vector<Eigen::Isometry3d> frames(robot.links().size());
  robot.link_frames(q.data(), frames.data());
  for (const auto& c : robot.collision_shapes())
    if (c.source_link == link) return frames[c.link] * c.shape.center + 0.009 * direction.normalized();
  ADD_FAILURE() << "no shape of link " << link;
  return Eigen::Vector3d::Zero();
}

TEST(RobotTree, Ur5RobotiqGripperLoadsWithoutTipAndEveryShapeIsChecked) {
  const std::string xml = test_data("urdf/ur5_robotiq.urdf");
  const Robot robot = Robot::from_urdf_string(xml);
  EXPECT_EQ(robot.dof(), 6);
  EXPECT_EQ(robot.base_link(), "world");
  // wrist_3_link branches (ee_link, tool0): the default tip stops there.
  EXPECT_EQ(robot.tip_link(), "wrist_3_link");
  ASSERT_EQ(robot.links().size(), 7u);
  EXPECT_EQ(robot.links()[0].name, "world");  // base_link and base ride on the root
  // Every primitive of the URDF is checked: the arm's, ee_link's and the gripper's 13.
  const auto shapes = robot.collision_shapes();
  EXPECT_EQ(shapes.size(), ur5e().collision_shapes().size() + 1 + 13);
  int on_wrist = 0;
  for (const auto& c : shapes) on_wrist += c.link == 6;
  EXPECT_EQ(on_wrist, 1 + 1 + 13);  // wrist_3_link's own, ee_link's, the gripper's
  // A box touching only the left finger tip (beyond it along the tool axis) is a collision.
  const Config q = arm(0.0);
  std::vector<Eigen::Isometry3d> frames(robot.links().size());
  robot.link_frames(q.data(), frames.data());
  const Eigen::Vector3d tool_z = frames[6].linear().col(2);
  Scene touching;
  touching.add_box(beside_shape(robot, "left_finger_tip", q, tool_z), Eigen::Vector3d::Constant(0.01));
  EXPECT_TRUE(CollisionChecker(robot, Scene()).is_valid(q));
  EXPECT_FALSE(CollisionChecker(robot, touching).is_valid(q));
  // The same box with the finger tip's sphere removed from the URDF touches nothing.
  std::string no_tip = xml;
  const std::string tip = "<link name=\"left_finger_tip\">";
  const auto at = no_tip.find(tip);
  no_tip.replace(at, no_tip.find("</link>", at) + 7 - at, "<link name=\"left_finger_tip\"/>");
  EXPECT_TRUE(CollisionChecker(Robot::from_urdf_string(no_tip), touching).is_valid(q));
  // With tip_link="tool0" (which used to drop the gripper) the finger is still checked.
  const Robot to_tool0 = Robot::from_urdf_string(xml, "", "tool0");
  EXPECT_EQ(to_tool0.collision_shapes().size(), shapes.size());
  EXPECT_FALSE(CollisionChecker(to_tool0, touching).is_valid(q));
  EXPECT_LT((to_tool0.ee_position(q) - ur5e().ee_position(q)).norm(), 1e-12);
}

TEST(RobotTree, TwoFingerGripperOnFixedJointsIsChecked) {
  std::string xml = seven_dof_urdf();
  const std::string fingers =
      "<joint name=\"palm_joint\" type=\"fixed\"><parent link=\"hand\"/><child link=\"palm\"/>"
      "<origin xyz=\"0 0 0.02\"/></joint><link name=\"palm\"/>"
      "<joint name=\"left_joint\" type=\"fixed\"><parent link=\"palm\"/><child link=\"left\"/>"
      "<origin xyz=\"0 0.04 0.03\" rpy=\"0.3 0 0\"/></joint>"
      "<link name=\"left\"><collision><origin xyz=\"0 0 0.02\"/><geometry><box size=\"0.01 0.01 0.04\"/>"
      "</geometry></collision></link>"
      "<joint name=\"left_tip_joint\" type=\"fixed\"><parent link=\"left\"/><child link=\"left_tip\"/>"
      "<origin xyz=\"0 0 0.045\"/></joint>"
      "<link name=\"left_tip\"><collision><geometry><sphere radius=\"0.006\"/></geometry></collision></link>"
      "<joint name=\"right_joint\" type=\"fixed\"><parent link=\"palm\"/><child link=\"right\"/>"
      "<origin xyz=\"0 -0.04 0.03\" rpy=\"-0.3 0 0\"/></joint>"
      "<link name=\"right\"><collision><origin xyz=\"0 0 0.02\"/><geometry><box size=\"0.01 0.01 0.04\"/>"
      "</geometry></collision></link>";
  xml.insert(xml.rfind("</robot>"), fingers);
  const Robot robot = Robot::from_urdf_string(xml);
  EXPECT_EQ(robot.tip_link(), "palm");  // it branches into two fingers
  ASSERT_EQ(robot.links().size(), 8u);
  EXPECT_EQ(robot.links()[7].shapes.size(), 5u);  // link7, hand, left, left_tip, right
  Config q = Config::Zero(7);
  q[1] = 1.0;  // tipped sideways, the gripper clear of the arm
  std::vector<Eigen::Isometry3d> frames(robot.links().size());
  robot.link_frames(q.data(), frames.data());
  Scene touching;
  touching.add_box(beside_shape(robot, "left_tip", q, frames[7].linear().col(2)),
                   Eigen::Vector3d::Constant(0.01));
  EXPECT_TRUE(CollisionChecker(robot, Scene()).is_valid(q));
  EXPECT_FALSE(CollisionChecker(robot, touching).is_valid(q));
  // The finger tip is posed by the composed fixed transforms hand -> palm -> left -> left_tip.
  const Eigen::Isometry3d expected = Eigen::Translation3d(0, 0, 0.1) * Eigen::Translation3d(0, 0, 0.02) *
                                     Eigen::Translation3d(0, 0.04, 0.03) *
                                     Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()) *
                                     Eigen::Translation3d(0, 0, 0.045);
  const auto& riders = robot.links()[7].shape_links;
  const auto k = std::find(riders.begin(), riders.end(), "left_tip") - riders.begin();
  ASSERT_LT(k, static_cast<long>(riders.size()));
  EXPECT_LT((robot.links()[7].shapes[k].center - expected.translation()).norm(), 1e-12);
}

TEST(RobotTree, MergedLinksAreOneLinkForSelfCollision) {
  const Robot robot = Robot::from_urdf_string(test_data("urdf/ur5_robotiq.urdf"));
  const int n = static_cast<int>(robot.links().size());
  const auto& skip = robot.self_collision_skip();
  for (const auto& [a, b] : skip) {
    EXPECT_LT(a, b);
    EXPECT_LT(b, n);
  }
  for (int l = 0; l + 1 < n; ++l)
    EXPECT_TRUE(std::binary_search(skip.begin(), skip.end(), std::make_pair(l, l + 1))) << l;
  // The elbow can fold the wrist (gripper included) onto the upper arm: still checked.
  EXPECT_FALSE(std::binary_search(skip.begin(), skip.end(), std::make_pair(2, 6)));
}

TEST(RobotTree, MovingJointOffTheChainIsRefusedNamingIt) {
  std::string xml = seven_dof_urdf();
  for (const std::string f : {"f1", "f2"})
    xml.insert(xml.rfind("</robot>"),
               "<joint name=\"" + f + "_joint\" type=\"prismatic\"><parent link=\"link7\"/><child link=\"" +
                   f + "\"/><axis xyz=\"0 1 0\"/><limit lower=\"0\" upper=\"0.04\" effort=\"1\" "
                   "velocity=\"1\"/></joint><link name=\"" + f + "\"><collision><geometry><sphere "
                   "radius=\"0.01\"/></geometry></collision></link>");
  for (const std::string tip : {"", "hand", "f1"}) {
    try {
      Robot::from_urdf_string(xml, "", tip);
      FAIL() << "expected std::invalid_argument for tip '" << tip << "'";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      if (tip.empty())  // two moving fingers end two chains: the default tip is ambiguous
        EXPECT_NE(what.find("end in several branches (joints 'f1_joint' and 'f2_joint')"),
                  std::string::npos) << what;
      else
        EXPECT_NE(what.find(tip == "f1" ? "joint 'f2_joint' (prismatic) moves link 'f2' off the chain"
                                        : "joint 'f1_joint' (prismatic) moves link 'f1' off the chain"),
                  std::string::npos) << what;
    }
  }
  // One moving finger ends the one chain: it is the default tip.
  const std::string one = xml.substr(0, xml.find("<joint name=\"f2_joint\"")) + "</robot>";
  const Robot robot = Robot::from_urdf_string(one);
  EXPECT_EQ(robot.dof(), 8);
  EXPECT_EQ(robot.tip_link(), "f1");
}

// --- URDF structure: what urdfdom and kdl_parser would recurse on, refused first --------

std::string structure_urdf(const std::string& joints, const std::string& links = "") {
  std::string xml = "<robot name=\"s\"><link name=\"root\"/><link name=\"a\"/><link name=\"b\"/>"
                    "<link name=\"c\"/>" + links;
  return xml + joints + "</robot>";
}

std::string joint(const std::string& name, const std::string& parent, const std::string& child,
                  const std::string& type = "revolute") {
  return "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
         "\"/><child link=\"" + child + "\"/><axis xyz=\"0 0 1\"/>"
         "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>";
}

TEST(RobotStructure, BadGraphsAreRefusedNamingTheOffence) {
  const std::string chain = joint("ra", "root", "a") + joint("ab", "a", "b") + joint("bc", "b", "c");
  struct Row { std::string xml, tip, message; };
  const std::vector<Row> rows = {
      // root -> a -> b -> c and c -> a: a has two parents (issue 17: a segfault, or a hang with tip c).
      {structure_urdf(chain + joint("ca", "c", "a")), "", "link 'a' is the child of two joints, 'ra' and 'ca'"},
      {structure_urdf(chain + joint("ca", "c", "a")), "c", "link 'a' is the child of two joints"},
      // A loop that no root reaches: a -> b -> c -> a beside root.
      {structure_urdf(joint("ab", "a", "b") + joint("bc", "b", "c") + joint("ca", "c", "a")), "",
       "kinematic loop through links a -> b -> c -> a (joint 'ca' closes it)"},
      {"<robot name=\"s\"><link name=\"a\"/><joint name=\"aa\" type=\"fixed\"><parent link=\"a\"/>"
       "<child link=\"a\"/></joint></robot>", "", "kinematic loop through links a -> a (joint 'aa'"},
      {structure_urdf(joint("ra", "root", "a") + joint("ab", "a", "b")), "",
       "links 'root' and 'c' both have no parent joint; a URDF has one root link"},
      {structure_urdf(chain + joint("cd", "c", "d")), "", "joint 'cd' names child link 'd', which does not exist"},
      {structure_urdf(joint("xa", "x", "a") + chain), "", "joint 'xa' names parent link 'x', which does not exist"},
      {structure_urdf(chain, "<link name=\"b\"/>"), "", "two links are named 'b'"},
      {structure_urdf(chain + joint("ab", "c", "d"), "<link name=\"d\"/>"), "", "two joints are named 'ab'"},
      {structure_urdf(joint("ra", "root", "a", "floating") + joint("ab", "a", "b") + joint("bc", "b", "c")),
       "", "joint 'ra' is floating; expected revolute, continuous, prismatic or fixed"},
      {structure_urdf(joint("ra", "root", "a") + joint("ab", "a", "b", "planar") + joint("bc", "b", "c")),
       "b", "joint 'ab' is planar"},
      {"<robot name=\"one\"><link name=\"a\"/></robot>", "", "the URDF has no joints; a robot needs at least one"},
      {structure_urdf(joint("ra", "root", "a", "fixed") + joint("ab", "a", "b", "fixed") +
                      joint("bc", "b", "c", "fixed")),
       "", "no movable joint below base_link 'root'"},
  };
  for (const auto& row : rows) {
    SCOPED_TRACE(row.message);
    try {
      Robot::from_urdf_string(row.xml, "", row.tip, {10, 1}, "s.urdf");
      ADD_FAILURE() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("s.urdf: " + row.message), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(Robot::from_urdf_string(structure_urdf(chain)).tip_link(), "c");
}

TEST(RobotStructure, TooManyLinksIsRefused) {
  std::string xml = "<robot name=\"big\">";
  for (int i = 0; i <= 10000; ++i) xml += "<link name=\"l" + std::to_string(i) + "\"/>";
  xml += "</robot>";
  EXPECT_THROW(Robot::from_urdf_string(xml), std::invalid_argument);
}

TEST(Robot, PlanningBoundsAreCapped) {
  Robot robot = ur5e();
  robot.set_bounds(Config::Constant(6, -kMaxBound), Config::Constant(6, kMaxBound));
  try {
    robot.set_bounds(Config::Constant(6, -1e300), Config::Constant(6, 1e300));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lower, upper: expected bounds within +-1000"), std::string::npos)
        << e.what();
  }
}

TEST(Resources, FindsTheShippedUrdf) {
  const std::string path = find_data_file("robots/ur5e.urdf");
  EXPECT_NE(path.find("ur5e.urdf"), std::string::npos);
  EXPECT_EQ(ur5e().urdf_path(), path);
  EXPECT_THROW(find_data_file("robots/no_such_robot.urdf"), FileNotFoundError);
  EXPECT_FALSE(version().empty());
}

}  // namespace
}  // namespace simpnet
