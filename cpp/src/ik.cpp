#include "simpnet/ik.h"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolvervel_wdls.hpp>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "robot_impl.h"

namespace simpnet {
namespace {

KDL::Frame to_kdl(const Eigen::Isometry3d& t) {
  const Eigen::Matrix3d& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0),
                                  r(2, 1), r(2, 2)),
                    KDL::Vector(t.translation().x(), t.translation().y(), t.translation().z()));
}

/// The robot's base -> tip chain as a KDL::Chain, rebuilt from the plain segments FK runs on
/// (so IK and FK cannot disagree): per segment a fixed origin, then the joint about (along) its
/// axis through the joint frame's origin; the tip offset last.
KDL::Chain kdl_chain(const Robot::Impl& impl) {
  using Motion = Robot::Impl::Segment::Motion;
  KDL::Chain chain;
  for (const auto& seg : impl.segments) {
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(seg.origin)));
    if (seg.motion == Motion::Fixed) continue;
    const KDL::Vector axis(seg.axis.x(), seg.axis.y(), seg.axis.z());
    const auto type = seg.motion == Motion::Prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis;
    chain.addSegment(KDL::Segment(KDL::Joint(KDL::Vector::Zero(), axis, type)));
  }
  chain.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(impl.tip_offset)));
  return chain;
}

/// Moves revolute joints by whole turns into [lower, upper]; false if a joint cannot get there.
bool wrap_into_bounds(const Robot::Impl& impl, const Config& lower, const Config& upper, Config& q) {
  using Motion = Robot::Impl::Segment::Motion;
  constexpr double kTurn = 2 * kPi;
  for (const auto& seg : impl.segments) {
    if (seg.joint < 0) continue;
    double& v = q[seg.joint];
    if (!std::isfinite(v)) return false;
    if (seg.motion == Motion::Revolute && (v < lower[seg.joint] || v > upper[seg.joint]))
      v += kTurn * std::ceil((lower[seg.joint] - v) / kTurn);
    if (v < lower[seg.joint] || v > upper[seg.joint]) return false;
  }
  return true;
}

}  // namespace

void IkOptions::validate() const {
  if (attempts < 1) throw std::invalid_argument("attempts: expected >= 1, got " + std::to_string(attempts));
  if (max_solutions < 1)
    throw std::invalid_argument("max_solutions: expected >= 1, got " + std::to_string(max_solutions));
  if (max_iterations < 1)
    throw std::invalid_argument("max_iterations: expected >= 1, got " + std::to_string(max_iterations));
  if (!(position_tolerance > 0) || !std::isfinite(position_tolerance))
    throw std::invalid_argument("position_tolerance: expected a finite value > 0 (m)");
  if (!(orientation_tolerance > 0) || !std::isfinite(orientation_tolerance))
    throw std::invalid_argument("orientation_tolerance: expected a finite value > 0 (rad)");
  if (!(min_distance >= 0) || !std::isfinite(min_distance))
    throw std::invalid_argument("min_distance: expected a finite value >= 0 (rad)");
}

double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized());
}

std::vector<Config> inverse_kinematics(const Robot& robot, const PoseTarget& target,
                                       const CollisionChecker* checker, const IkOptions& options,
                                       const Config* initial) {
  options.validate();
  if (!target.position.allFinite())
    throw std::invalid_argument("position: expected 3 finite values (m)");
  if (target.orientation && !(target.orientation->coeffs().allFinite() &&
                              target.orientation->norm() > 1e-9))
    throw std::invalid_argument("quat_xyzw: expected a finite, non-zero quaternion");
  if (checker && &checker->robot().impl() != &robot.impl())
    throw std::invalid_argument("checker: built for another robot (robot '" +
                                checker->robot().name() + "'); expected a checker of robot '" +
                                robot.name() + "'");
  if (initial) robot.check_config(*initial, "initial");

  const Robot::Impl& impl = robot.impl();
  const int dof = robot.dof();
  const KDL::Chain chain = kdl_chain(impl);
  // Newton-Raphson on KDL's FK and damped least-squares velocity IK (ChainIkSolverVel_wdls,
  // whose SVD is KDL's own svd_eigen_HH). Not ChainIkSolverPos_LMA: its Eigen::JacobiSVD
  // binds at run time to OMPL's exported instantiation of that template (OMPL is linked first,
  // see cpp/CMakeLists.txt) and aborts. Not ChainIkSolverPos_NR: its stop test is the whole
  // twist, which a position-only target never zeroes.
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_wdls velocity(chain, 1e-12, 150);
  velocity.setLambda(1e-3);
  if (!target.orientation) {
    Eigen::MatrixXd task = Eigen::MatrixXd::Identity(6, 6);
    task.bottomRightCorner(3, 3).setZero();  // rotation rows: no weight
    velocity.setWeightTS(task);
  }
  // Stop well inside the tolerances (they are verified with the core's FK afterwards).
  const double stop_position = 0.01 * options.position_tolerance;
  const double stop_rotation = 0.01 * options.orientation_tolerance;
  constexpr double kMaxStep = 0.5;  // rad or m per iteration: no wild jumps from far seeds

  Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
  goal.translation() = target.position;
  Eigen::Quaterniond goal_rotation = Eigen::Quaterniond::Identity();
  if (target.orientation) {
    goal_rotation = target.orientation->normalized();
    goal.linear() = goal_rotation.toRotationMatrix();
  }
  const KDL::Frame kdl_goal = to_kdl(goal);

  std::mt19937 rng(options.seed);
  const Config& lower = robot.lower();
  const Config& upper = robot.upper();
  KDL::JntArray seed(dof), out(dof);
  std::vector<Config> solutions;
  for (int attempt = 0; attempt < options.attempts; ++attempt) {
    if (attempt == 0 && initial) {
      seed.data = *initial;
    } else {
      for (int j = 0; j < dof; ++j)
        seed(j) = std::uniform_real_distribution<double>(lower[j], upper[j])(rng);
    }
    out = seed;
    KDL::Frame reached_frame;
    KDL::JntArray step(dof);
    for (int it = 0; it < options.max_iterations; ++it) {
      fk.JntToCart(out, reached_frame);
      KDL::Twist error = KDL::diff(reached_frame, kdl_goal);
      if (error.vel.Norm() < stop_position && (!target.orientation || error.rot.Norm() < stop_rotation))
        break;
      if (!target.orientation) error.rot = KDL::Vector::Zero();
      if (velocity.CartToJnt(out, error, step) < 0) break;
      const double largest = step.data.cwiseAbs().maxCoeff();
      if (!std::isfinite(largest)) break;
      if (largest > kMaxStep) step.data *= kMaxStep / largest;
      out.data += step.data;
    }
    Config q = out.data;  // the loop's verdict is not trusted: verified below
    if (!wrap_into_bounds(impl, lower, upper, q)) continue;
    const Eigen::Isometry3d reached = robot.ee_pose(q);
    if ((reached.translation() - target.position).norm() > options.position_tolerance) continue;
    if (target.orientation &&
        rotation_angle(Eigen::Quaterniond(reached.linear()), goal_rotation) >
            options.orientation_tolerance)
      continue;
    if (checker && !checker->is_valid(q)) continue;
    bool distinct = true;
    for (const Config& s : solutions) distinct = distinct && (s - q).norm() >= options.min_distance;
    if (!distinct) continue;
    solutions.push_back(q);
    if (static_cast<int>(solutions.size()) >= options.max_solutions) break;
  }
  return solutions;
}

}  // namespace simpnet
