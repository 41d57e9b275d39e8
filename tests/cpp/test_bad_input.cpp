// Bad input at the C++ entry points (issue 8), one table row per case: each must throw
// std::invalid_argument (FileNotFoundError for a missing file) whose message names the
// argument. tests/python/test_bad_input.py is the same table through the bindings.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/motion.h>
#include <simpnet/neural_planner.h>
#include <simpnet/node_features.h>
#include <simpnet/ompl_planner.h>
#include <simpnet/path_ops.h>

#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string two_joints(const std::string& joint_type = "revolute", const std::string& axis = "0 0 1",
                       const std::string& lower = "-1", const std::string& upper = "1",
                       const std::string& geometry = "<cylinder radius=\"0.05\" length=\"0.2\"/>") {
  return "<robot name=\"two\">"
         "<link name=\"base\"><collision><geometry><box size=\"0.1 0.1 0.1\"/></geometry></collision></link>"
         "<link name=\"l1\"><collision><geometry>" + geometry + "</geometry></collision></link>"
         "<link name=\"l2\"><collision><geometry><sphere radius=\"0.05\"/></geometry></collision></link>"
         "<joint name=\"j1\" type=\"" + joint_type + "\"><parent link=\"base\"/><child link=\"l1\"/>"
         "<origin xyz=\"0 0 0.1\"/><axis xyz=\"" + axis + "\"/><limit lower=\"" + lower +
         "\" upper=\"" + upper + "\" effort=\"1\" velocity=\"1\"/></joint>"
         "<joint name=\"j2\" type=\"revolute\"><parent link=\"l1\"/><child link=\"l2\"/>"
         "<origin xyz=\"0 0 0.2\"/><axis xyz=\"0 1 0\"/>"
         "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint></robot>";
}

class Sampler6 : public Sampler {
 public:
  FeatureKind feature_kind() const override { return FeatureKind::None; }
  int max_obstacles() const override { return 1; }
  void propose(const SamplerQuery& query, float* out) override {
    for (int i = 0; i < query.batch * query.dof; ++i) out[i] = query.q_target[i];
  }
};

struct Case {
  const char* name;
  std::function<void()> call;
  const char* message;  ///< a substring of what() (the argument's name, what was expected)
  bool file_not_found = false;
};

class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    robot_ = new Robot(Robot::ur5e());
    Scene scene;
    scene.add_box({0.0, 0.0, -0.075}, {2.0, 2.0, 0.1});
    checker_ = new CollisionChecker(*robot_, scene);
  }
  static void TearDownTestSuite() {
    delete checker_;
    delete robot_;
  }
  static Robot* robot_;
  static CollisionChecker* checker_;
};
Robot* BadInput::robot_ = nullptr;
CollisionChecker* BadInput::checker_ = nullptr;

TEST_F(BadInput, EveryCaseThrowsAClearError) {
  const Robot& robot = *robot_;
  const CollisionChecker& checker = *checker_;
  const Config q0 = arm(0.0), q1 = arm(0.5);
  Config nan_q = q0;
  nan_q[2] = kNaN;
  Path path2(2, 6);
  path2 << q0.transpose(), q1.transpose();
  auto classical = [&](auto edit) {
    return [&checker, q0, q1, edit] {
      ClassicalPlannerOptions options;
      options.time_limit = 1.0;
      edit(options);
      plan_classical(checker, q0, q1, options);
    };
  };
  auto neural = [&](auto edit) {
    return [&checker, q0, q1, edit] {
      NeuralPlannerOptions options;
      options.time_limit = 1.0;
      edit(options);
      Sampler6 sampler;
      plan_neural(checker, q0, q1, sampler, options);
    };
  };
  const std::vector<Case> cases = {
      {"urdf-missing", [] { Robot::from_urdf("/nonexistent/robot.urdf"); }, "urdf: no such file", true},
      {"urdf-empty", [] { Robot::from_urdf_string(""); }, "malformed URDF"},
      {"urdf-garbage", [] { Robot::from_urdf_string("<robot"); }, "malformed URDF"},
      {"urdf-mesh", [] { Robot::from_urdf_string(two_joints("revolute", "0 0 1", "-1", "1", "<mesh filename=\"a.stl\"/>")); },
       "link 'l1': mesh 'a.stl': URDF text reads mesh files only when given base_dir"},
      {"urdf-zero-box", [] { Robot::from_urdf_string(two_joints("revolute", "0 0 1", "-1", "1", "<box size=\"0 1 1\"/>")); },
       "non-positive size"},
      {"urdf-zero-axis", [] { Robot::from_urdf_string(two_joints("revolute", "0 0 0")); }, "zero or non-finite axis"},
      {"urdf-inverted-limits", [] { Robot::from_urdf_string(two_joints("revolute", "0 0 1", "1", "-1")); }, "lower >= upper"},
      {"urdf-hostile-limits", [] { Robot::from_urdf_string(two_joints("prismatic", "0 0 1", "-1e308", "1e308")); },
       "too far apart"},
      {"urdf-huge-box", [] { Robot::from_urdf_string(two_joints("revolute", "0 0 1", "-1", "1", "<box size=\"1e7 1 1\"/>")); },
       "larger or farther than 1e6 m"},
      {"urdf-far-prismatic", [] { Robot::from_urdf_string(two_joints("prismatic", "0 0 1", "-1e7", "1")); }, "too far apart"},
      {"urdf-unknown-base", [] { Robot::from_urdf_string(two_joints(), "nope"); }, "base_link: no link named 'nope'"},
      {"urdf-unknown-tip", [] { Robot::from_urdf_string(two_joints(), "", "nope"); }, "tip_link: no link named 'nope'"},
      {"urdf-tip-above-base", [] { Robot::from_urdf_string(two_joints(), "l2", "base"); }, "is not below base_link"},
      {"urdf-no-movable-joint", [] { Robot::from_urdf_string(two_joints("fixed"), "", "l1"); }, "no movable joint"},
      {"urdf-negative-samples", [] { Robot::from_urdf_string(two_joints(), "", "", {-1, 0}); }, "self_collision.samples"},
      {"fk-size", [&] { robot.joint_positions(Config::Zero(5)); }, "q: expected 6 joint values, got 5"},
      {"fk-nan", [&] { robot.joint_positions(nan_q); }, "q: expected finite"},
      {"fk-batch-cols", [&] { robot.joint_positions_batch(RowMatrix::Zero(2, 7)); }, "q: expected shape (N, 6)"},
      {"ee-size", [&] { robot.ee_position(Config::Zero(7)); }, "q: expected 6 joint values"},
      {"set-bounds-inverted", [&] { Robot r = robot; r.set_bounds(Config::Ones(6), Config::Zero(6)); }, "expected lower < upper"},
      {"set-bounds-size", [&] { Robot r = robot; r.set_bounds(Config::Zero(5), Config::Ones(6)); }, "lower: expected 6 joint values"},
      {"box-zero", [] { Scene().add_box({0, 0, 0}, {0, 1, 1}); }, "size: expected 3 finite full extents > 0"},
      {"box-negative", [] { Scene().add_box({0, 0, 0}, {1, -1, 1}); }, "size: expected"},
      {"box-nan-center", [] { Scene().add_box({kNaN, 0, 0}, {1, 1, 1}); }, "center: expected 3 finite values"},
      {"box-zero-quaternion", [] { Scene().add_box({0, 0, 0}, {1, 1, 1}, Eigen::Quaterniond(0, 0, 0, 0)); },
       "quat_xyzw: expected a finite, non-zero quaternion"},
      {"box-hostile-size", [] { Scene().add_box({0, 0, 0}, {1.6e11, 1, 1}); }, "<= 1e6 m"},
      {"box-hostile-center", [] { Scene().add_box({-2.25e157, 0, 0}, {1, 1, 1}); }, "center: expected 3 finite values within 1e6 m"},
      {"cylinder-hostile-length", [] { Scene().add_cylinder({0, 0, 0}, 0.1, 1.57e11); }, "length: expected a finite value > 0 and <= 1e6 m"},
      {"cylinder-radius", [] { Scene().add_cylinder({0, 0, 0}, 0.0, 1.0); }, "radius: expected a finite value > 0"},
      {"cylinder-length", [] { Scene().add_cylinder({0, 0, 0}, 0.1, kInf); }, "length: expected a finite value > 0"},
      {"sphere-radius", [] { Scene().add_sphere({0, 0, 0}, -1.0); }, "radius: expected a finite value > 0"},
      {"valid-size", [&] { checker.is_valid(Config::Zero(5)); }, "q: expected 6 joint values"},
      {"valid-nan", [&] { checker.is_valid(nan_q); }, "q: expected finite"},
      {"valid-batch-cols", [&] { checker.is_valid_batch(RowMatrix::Zero(3, 5)); }, "q: expected shape (N >= 1, 6)"},
      {"valid-batch-empty", [&] { checker.is_valid_batch(RowMatrix::Zero(0, 6)); }, "q: expected shape (N >= 1, 6)"},
      {"motion-q0", [&] { checker.check_motion(Config::Zero(3), q1); }, "q0: expected 6 joint values"},
      {"motion-q1", [&] { checker.check_motion(q0, nan_q); }, "q1: expected finite"},
      {"motion-resolution-zero", [&] { checker.check_motion(q0, q1, 0.0); }, "resolution: expected a finite value >= 0.0001 rad"},
      {"motion-resolution-nan", [&] { checker.check_motion(q0, q1, kNaN); }, "resolution: expected a finite value >= 0.0001 rad"},
      {"motion-resolution-tiny", [&] { checker.check_motion(q0, q1, 1e-300); }, "resolution: expected a finite value >= 0.0001 rad, got 1e-300"},
      {"path-empty", [&] { checker.check_path(Path(0, 6)); }, "path: expected shape (N >= 1, 6)"},
      {"path-resolution", [&] { checker.check_path(path2, -1.0); }, "resolution: expected a finite value >= 0.0001 rad, got -1"},
      {"first-invalid-cols", [&] { checker.first_invalid_segment(Path::Zero(2, 4)); }, "path: expected shape"},
      {"segment-steps-nan", [] { segment_steps(kNaN, 0.05); }, "length: expected a finite value >= 0"},
      {"segment-steps-resolution", [] { segment_steps(1.0, 0.0); }, "resolution: expected a finite value >= 0.0001 rad"},
      {"interpolate-hostile", [] { Path p(2, 1); p << 0.0, 1e6; interpolate_path(p, 1e-4); }, "resolution: 0.0001 needs more than"},
      {"to-path-empty", [] { to_path(std::vector<Config>{}); }, "path: expected at least one waypoint"},
      {"to-path-mixed", [] { to_path({Config::Zero(6), Config::Zero(5)}); }, "path: waypoints of different sizes"},
      {"contract-resolution", [&] { contract_path(checker, path2, 0.0); }, "resolution: expected a finite value >= 0.0001 rad"},
      {"contract-shape", [&] { contract_path(checker, Path::Zero(2, 3), 0.05); }, "path: expected shape"},
      {"drop-invalid-shape", [&] { drop_invalid_states(checker, Path(0, 6)); }, "path: expected shape"},
      {"feature-kind", [] { parse_feature_kind("fancy", "kind"); }, "kind"},
      {"classical-planner", classical([](auto& o) { o.planner = "prm"; }), "planner: expected one of"},
      {"classical-time-zero", classical([](auto& o) { o.time_limit = 0; }), "time_limit: expected a finite value > 0"},
      {"classical-time-negative", classical([](auto& o) { o.time_limit = -1; }), "time_limit: expected a finite value > 0"},
      {"classical-time-nan", classical([](auto& o) { o.time_limit = kNaN; }), "time_limit: expected a finite value > 0"},
      {"classical-time-inf", classical([](auto& o) { o.time_limit = kInf; }), "time_limit: expected a finite value > 0"},
      {"classical-resolution", classical([](auto& o) { o.resolution = 0; }), "resolution: expected a finite value >= 0.0001 rad"},
      {"classical-range", classical([](auto& o) { o.range = -1; }), "range: expected a finite value >= 0"},
      {"classical-range-bitstar", classical([](auto& o) { o.planner = "bit-star"; o.range = 1; }), "range: bit-star"},
      {"classical-log-level", classical([](auto& o) { o.log_level = "loud"; }), "log_level: expected one of"},
      {"classical-start", [&] { plan_classical(checker, Config::Zero(5), q1); }, "start: expected 6 joint values"},
      {"classical-goal-nan", [&] { plan_classical(checker, q0, nan_q); }, "goal: expected finite"},
      {"classical-goal-bounds", [&] { Config g = q1; g[0] = 99; plan_classical(checker, q0, g); }, "goal: expected a configuration inside"},
      {"neural-max-steps", neural([](auto& o) { o.max_steps = 0; }), "max_steps: expected an integer >= 1"},
      {"neural-resolution", neural([](auto& o) { o.resolution = -0.05; }), "resolution: expected a finite value >= 0.0001 rad"},
      {"neural-replan-attempts", neural([](auto& o) { o.replan_attempts = -1; }), "replan_attempts"},
      {"neural-replan-empty", neural([](auto& o) { o.replan_resolutions.clear(); }), "replan_resolutions: expected at least one"},
      {"neural-replan-zero", neural([](auto& o) { o.replan_resolutions = {0.04, 0.0}; }), "replan_resolutions: expected a finite value >= 0.0001 rad"},
      {"neural-fallback-time", neural([](auto& o) { o.fallback_time = 0; }), "fallback_time: expected a finite value > 0"},
      {"neural-fallback-after", neural([](auto& o) { o.fallback_after = -1; }), "fallback_after: expected a finite value >= 0"},
      {"neural-fallback-after-paper", neural([](auto& o) { o.fallback_after = 0.1; }), "fallback_after: expected 0 without anytime"},
      {"neural-fallback-after-pure", neural([](auto& o) { o.anytime = true, o.fallback_after = 0.1; }), "fallback_after: expected 0 without anytime and fallback"},
      {"neural-proposals", neural([](auto& o) { o.proposals = 0; }), "proposals: expected an integer in [1, 1024]"},
      {"neural-time-limit", neural([](auto& o) { o.time_limit = 0; }), "time_limit: expected a finite value > 0"},
      {"neural-obstacles-cols", neural([](auto& o) { o.obstacles = RowMatrix::Zero(1, 5); }), "obstacles: expected shape (n, 6)"},
      {"neural-obstacles-nan", neural([](auto& o) { o.obstacles = RowMatrix::Constant(1, 6, kNaN); }), "obstacles: expected finite"},
      {"neural-too-many-boxes", neural([](auto& o) { o.obstacles = RowMatrix::Ones(2, 6); o.try_direct = false; }),
       "obstacles: the sampler takes at most 1"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    try {
      c.call();
      ADD_FAILURE() << c.name << ": no exception";
    } catch (const FileNotFoundError& e) {
      EXPECT_TRUE(c.file_not_found) << c.name << ": FileNotFoundError " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.name << ": " << e.what();
    } catch (const std::invalid_argument& e) {
      EXPECT_FALSE(c.file_not_found) << c.name << ": invalid_argument " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.name << ": " << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << c.name << ": unexpected exception type: " << e.what();
    }
  }
  EXPECT_GE(cases.size(), 70u);
}

TEST(BadInputUrdf, AJointLoopIsRefusedNamingIt) {
  // j2 makes l2 its own child. urdfdom's link graph is then a reference cycle (it used to leak
  // when the model was dropped); the loader now refuses the loop before urdfdom sees it.
  std::string xml = two_joints();
  const std::string edge = "<parent link=\"l1\"/><child link=\"l2\"/>";
  xml.replace(xml.find(edge), edge.size(), "<parent link=\"l2\"/><child link=\"l2\"/>");
  try {
    Robot::from_urdf_string(xml, "", "", {10, 1});
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kinematic loop through links l2 -> l2 (joint 'j2'"),
              std::string::npos) << e.what();
  }
}

TEST_F(BadInput, EndsInCollisionOrOutOfBoundsAreStatuses) {
  const CollisionChecker& checker = *checker_;
  Config into_floor = Config::Zero(6);
  into_floor[1] = 0.8;
  ASSERT_FALSE(checker.is_valid(into_floor));
  ClassicalPlannerOptions options;
  options.time_limit = 1.0;
  EXPECT_EQ(plan_classical(checker, into_floor, arm(0.5), options).status, PlanStatus::InvalidStart);
  EXPECT_EQ(plan_classical(checker, arm(0.5), into_floor, options).status, PlanStatus::InvalidGoal);
  Config outside = arm(0.0);
  outside[5] = 10.0;
  EXPECT_EQ(plan_classical(checker, outside, arm(0.5), options).status, PlanStatus::InvalidStart);
  // A huge but finite budget is not an instant timeout (it used to overflow the clock).
  options.time_limit = 1e300;
  options.seed = 1;
  EXPECT_EQ(plan_classical(checker, arm(0.0), arm(0.5), options).status, PlanStatus::Solved);
}

}  // namespace
}  // namespace simpnet
