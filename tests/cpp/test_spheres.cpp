// The spheres backend: the cover contains every primitive, the backend never calls a state valid
// that FCL finds colliding, counters and motions behave as with FCL, concurrent use agrees.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/motion.h>
#include <simpnet/ompl_planner.h>
#include <simpnet/sphere_model.h>

#include <cmath>
#include <random>
#include <thread>

#include "complex_workspace.h"
#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;


/// A uniform random point inside `shape`, in its link frame.
Eigen::Vector3d point_in(const Shape& shape, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  switch (shape.type) {
    case Shape::Type::Box:
      p = Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(shape.size / 2);
      break;
    case Shape::Type::Cylinder:
      do p = Eigen::Vector3d(u(rng), u(rng), 0); while (p.squaredNorm() > 1);
      p = p * shape.radius + Eigen::Vector3d(0, 0, u(rng) * shape.length / 2);
      break;
    case Shape::Type::Sphere:
      do p = Eigen::Vector3d(u(rng), u(rng), u(rng)); while (p.squaredNorm() > 1);
      p *= shape.radius;
      break;
    case Shape::Type::Mesh:  // a vertex (test_mesh.cpp samples the triangles)
      p = shape.mesh->vertices[std::uniform_int_distribution<std::size_t>(
          0, shape.mesh->vertices.size() - 1)(rng)];
      break;
  }
  return shape.pose() * p;
}

bool covered(const std::vector<Sphere>& spheres, const Eigen::Vector3d& p) {
  for (const auto& s : spheres)
    if ((p - s.center).norm() <= s.radius) return true;
  return false;
}

std::vector<Shape> sample_shapes() {
  std::vector<Shape> shapes;
  Shape box;
  box.type = Shape::Type::Box;
  box.center << 0.1, -0.2, 0.3;
  box.orientation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  for (const Eigen::Vector3d& size : {Eigen::Vector3d(0.3, 0.1, 0.02), Eigen::Vector3d(0.1, 0.1, 0.1),
                                     Eigen::Vector3d(0.01, 0.5, 0.2), Eigen::Vector3d(2.0, 3.0, 0.005)}) {
    box.size = size;
    shapes.push_back(box);
  }
  Shape cylinder;
  cylinder.type = Shape::Type::Cylinder;
  cylinder.center = box.center, cylinder.orientation = box.orientation;
  for (const auto& [r, l] : {std::pair{0.06, 0.425}, std::pair{0.2, 0.02}, std::pair{0.01, 1.0}}) {
    cylinder.radius = r, cylinder.length = l;
    shapes.push_back(cylinder);
  }
  Shape sphere;
  sphere.type = Shape::Type::Sphere;
  sphere.center = box.center, sphere.orientation = box.orientation;
  sphere.radius = 0.05;
  shapes.push_back(sphere);
  return shapes;
}

TEST(SphereCover, RandomPointsOfEveryPrimitiveLieInsideSomeSphere) {
  std::mt19937 rng(5);
  for (const auto& shape : sample_shapes()) {
    for (double overshoot : {0.002, 0.01, 0.05}) {
      const auto cover = sphere_cover(shape, overshoot);
      ASSERT_FALSE(cover.empty());
      ASSERT_LE(cover.size(), 1024u);
      for (int i = 0; i < 2000; ++i) {
        const Eigen::Vector3d p = point_in(shape, rng);
        ASSERT_TRUE(covered(cover, p)) << "type " << static_cast<int>(shape.type) << " overshoot "
                                       << overshoot << " point " << p.transpose();
      }
      // The corners (worst case for a box, rim points for a cylinder) too.
      if (shape.type == Shape::Type::Box)
        for (int c = 0; c < 8; ++c) {
          const Eigen::Vector3d corner((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
          EXPECT_TRUE(covered(cover, shape.pose() * corner.cwiseProduct(shape.size / 2)));
        }
    }
  }
}

TEST(SphereCover, ASphereIsItselfAndCylinderSidesOvershootAtMostTheParameter) {
  Shape sphere;
  sphere.type = Shape::Type::Sphere;
  sphere.radius = 0.05;
  sphere.center << 1, 2, 3;
  const auto one = sphere_cover(sphere);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_NEAR(one[0].radius, 0.05, 1e-9);
  EXPECT_TRUE(one[0].center.isApprox(Eigen::Vector3d(1, 2, 3)));

  Shape cylinder;
  cylinder.type = Shape::Type::Cylinder;
  cylinder.radius = 0.06, cylinder.length = 0.425;
  for (const auto& s : sphere_cover(cylinder, 0.01)) {
    EXPECT_LE(s.radius, 0.06 + 0.01 + 1e-9);  // radial overshoot bounded by the parameter
    EXPECT_NEAR(s.center.head<2>().norm(), 0, 1e-12);
  }
  // A finer overshoot needs more spheres.
  EXPECT_GT(sphere_cover(cylinder, 0.002).size(), sphere_cover(cylinder, 0.01).size());
}

TEST(SphereCover, BadOvershootIsRejectedByName) {
  Shape box;
  box.size << 0.1, 0.1, 0.1;
  for (double bad : {0.0, -0.01, std::nan(""), HUGE_VAL}) {
    try {
      sphere_cover(box, bad);
      ADD_FAILURE() << "accepted overshoot " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("overshoot"), std::string::npos);
    }
    EXPECT_THROW(collision_spheres(ur5e(), bad), std::invalid_argument);
  }
}

TEST(SphereCover, TheRobotsSpheresAreCachedAndBoundEachLink) {
  const auto a = collision_spheres(ur5e());
  const auto b = collision_spheres(Robot::ur5e());
  EXPECT_EQ(a.get(), b.get());  // same geometry: one cover
  ASSERT_EQ(a->size(), ur5e().links().size());
  std::mt19937 rng(3);
  for (std::size_t l = 0; l < a->size(); ++l) {
    const auto& link = (*a)[l];
    EXPECT_EQ(link.spheres.empty(), ur5e().links()[l].shapes.empty());
    for (const auto& s : link.spheres)
      EXPECT_LE((s.center - link.bound.center).norm() + s.radius, link.bound.radius + 1e-12);
    for (const auto& shape : ur5e().links()[l].shapes)
      for (int i = 0; i < 500; ++i) ASSERT_TRUE(covered(link.spheres, point_in(shape, rng)));
  }
}

/// No state the sphere backend `backend` calls valid collides under FCL; returns the share of
/// FCL-valid states it rejects.
double expect_no_false_valid(const Scene& scene, int states, unsigned seed, const std::string& backend = "spheres") {
  const CollisionChecker fcl(ur5e(), scene, "fcl"), spheres(ur5e(), scene, backend);
  std::mt19937 rng(seed);
  int fcl_valid = 0, rejected = 0;
  for (int i = 0; i < states; ++i) {
    const Config q = random_config(rng, ur5e());
    const bool exact = fcl.is_valid(q), fast = spheres.is_valid(q);
    EXPECT_FALSE(fast && !exact) << backend << " calls a colliding state valid: " << q.transpose();
    EXPECT_FALSE(spheres.is_collision_free_with_scene(q) && !fcl.is_collision_free_with_scene(q));
    EXPECT_FALSE(spheres.is_self_collision_free(q) && !fcl.is_self_collision_free(q));
    fcl_valid += exact;
    rejected += exact && !fast;
  }
  return fcl_valid ? static_cast<double>(rejected) / fcl_valid : 0.0;
}

TEST(SphereBackend, NeverCallsAStateValidThatFclFindsColliding) {
  std::mt19937 rng(11);
  for (int s = 0; s < 4; ++s) expect_no_false_valid(random_scene(rng, 15), 1000, 100 + s);
  const double rejected = expect_no_false_valid(bench::complex_workspace(), 3000, 7);
  EXPECT_LE(rejected, 0.001);  // contacts are confirmed exactly: the verdicts are FCL's
  EXPECT_LE(expect_no_false_valid(Scene(), 1000, 8), 0.001);  // self-collision alone
}

TEST(SphereBackend, BoxesTurnedByQuarterTurnsAreTestedAsTheBoxesTheyAre) {
  // Long bars turned by quarter and half turns about the world axes (their rotations have
  // entries of about 1e-16 where zeros belong; the backend tests such a box as an axis-aligned
  // one, its extents along the world axes), and one turned a little off the axes (tested as an
  // oriented box): the exact backend's verdicts are FCL's, the cover's conservative.
  Scene scene;
  const Eigen::Vector3d bar(0.9, 0.05, 0.08);
  const double quarter = std::acos(-1.0) / 2;
  const Eigen::Quaterniond turns[] = {
      Eigen::Quaterniond(Eigen::AngleAxisd(quarter, Eigen::Vector3d::UnitZ())),
      Eigen::Quaterniond(Eigen::AngleAxisd(quarter, Eigen::Vector3d::UnitX())),
      Eigen::Quaterniond(Eigen::AngleAxisd(2 * quarter, Eigen::Vector3d::UnitY())),
      Eigen::AngleAxisd(quarter, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(quarter, Eigen::Vector3d::UnitZ()),
      Eigen::Quaterniond(Eigen::AngleAxisd(quarter + 1e-3, Eigen::Vector3d::UnitZ())),
  };
  const Eigen::Vector3d centres[] = {{0.45, 0.0, 0.35}, {-0.2, 0.45, 0.5}, {0.0, -0.45, 0.2},
                                     {-0.45, -0.1, 0.6}, {0.3, 0.3, 0.8}};
  for (int i = 0; i < 5; ++i) scene.add_box(centres[i], bar, turns[i]);
  EXPECT_LE(expect_no_false_valid(scene, 3000, 41), 0.001);
  const double rejected = expect_no_false_valid(scene, 3000, 42, "cover");
  EXPECT_LT(rejected, 0.3);
  // The bars are in the arm's way: a good share of the states collide with them.
  const CollisionChecker fcl(ur5e(), scene, "fcl");
  std::mt19937 rng(43);
  int scene_hits = 0;
  for (int i = 0; i < 1000; ++i) scene_hits += !fcl.is_collision_free_with_scene(random_config(rng, ur5e()));
  EXPECT_GT(scene_hits, 100);
}

TEST(SphereBackend, KnownStatesAndNearMisses) {
  // The table under a folded arm: valid; a sphere at the elbow: not; far away: valid.
  const Config q = arm(0.3);
  Scene table;
  table.add_box({0, 0, -0.075}, {2, 2, 0.1});
  EXPECT_TRUE(CollisionChecker(ur5e(), table, "spheres").is_valid(q));
  const Eigen::MatrixXd nodes = ur5e().joint_positions(q);
  Scene at_elbow;
  at_elbow.add_sphere(nodes.row(2).transpose(), 0.01);
  EXPECT_FALSE(CollisionChecker(ur5e(), at_elbow, "spheres").is_valid(q));
  Scene far;
  far.add_box({50, 50, 50}, {1, 1, 1});
  far.add_cylinder({-50, 0, 0}, 1, 1);
  EXPECT_TRUE(CollisionChecker(ur5e(), far, "spheres").is_valid(q));
  // Out of bounds is invalid whatever the backend.
  Config out = q;
  out[0] = 10;
  EXPECT_FALSE(CollisionChecker(ur5e(), Scene(), "spheres").is_valid(out));
}

TEST(SphereBackend, MotionsAndBatchesAgreeWithFcl) {
  // The motion's batch screen (8 states at once) clears states only when no sphere touches, and
  // the contacts it flags are decided exactly: every motion and batch verdict is FCL's.
  std::mt19937 rng(21);
  std::vector<Scene> scenes{bench::complex_workspace(), random_scene(rng, 20), random_scene(rng, 25)};
  for (const Scene& scene : scenes) {
    const CollisionChecker fcl(ur5e(), scene, "fcl"), spheres(ur5e(), scene, "spheres");
    int free_both = 0, colliding_both = 0;
    for (int i = 0; i < 300; ++i) {
      const Config a = random_config(rng, ur5e()), b = random_config(rng, ur5e());
      const Config c = a + 0.1 * (b - a);
      const bool fast = spheres.check_motion(a, c, 0.01), exact = fcl.check_motion(a, c, 0.01);
      EXPECT_EQ(fast, exact) << a.transpose() << " -> " << c.transpose();
      free_both += fast && exact;
      colliding_both += !fast && !exact;
    }
    EXPECT_GT(free_both, 10);
    EXPECT_GT(colliding_both, 10);
    RowMatrix qs(203, 6);  // not a multiple of the batch width
    for (int i = 0; i < qs.rows(); ++i) qs.row(i) = random_config(rng, ur5e()).transpose();
    EXPECT_EQ(spheres.is_valid_batch(qs), fcl.is_valid_batch(qs));
  }
}

TEST(SphereBackend, CountersMatchTheStatesOfAFreeMotion) {
  const CollisionChecker c(ur5e(), Scene(), "spheres");
  const Config a = arm(0.0), b = arm(1.0);
  ASSERT_TRUE(c.check_motion(a, b, 0.01));
  const int n = segment_steps(1.0, 0.01);
  EXPECT_EQ(c.counters().motion_checks, 1u);
  EXPECT_EQ(c.counters().state_checks, static_cast<std::uint64_t>(n + 1));
  c.is_valid(a);
  RowMatrix batch(11, 6);
  for (int i = 0; i < 11; ++i) batch.row(i) = arm(0.1 * i).transpose();
  batch(3, 0) = 10;  // out of bounds: invalid, still counted
  const auto valid = c.is_valid_batch(batch);
  for (int i = 0; i < 11; ++i) EXPECT_EQ(valid[i], i != 3) << i;
  EXPECT_EQ(c.counters().state_checks, static_cast<std::uint64_t>(n + 1 + 1 + 11));
  const_cast<CollisionChecker&>(c).reset_counters();
  EXPECT_EQ(c.counters().state_checks, 0u);
}

TEST(SphereBackend, MotionsTestTheirEndsFirstLikeTheExactBackend) {
  // The spheres backend poses a motion's ends in one batch with its interior; it still tests
  // and counts them first, as the FCL backend does one state at a time.
  std::mt19937 rng(5);
  const Scene scene = bench::complex_workspace();
  const CollisionChecker fast(ur5e(), scene, "spheres"), exact(ur5e(), scene, "fcl");
  Config free_state, colliding;
  bool have_free = false, have_colliding = false;
  while (!have_free || !have_colliding) {
    const Config q = random_config(rng, ur5e());
    if (exact.is_valid(q)) free_state = q, have_free = true;
    else colliding = q, have_colliding = true;
  }
  Config out_of_bounds = free_state;
  out_of_bounds[0] = 100;
  struct Case {
    Config a, b;
    std::uint64_t states;  // counted: the ends up to the first invalid one
  };
  for (const Case& k : {Case{colliding, free_state, 1}, Case{free_state, colliding, 2},
                        Case{out_of_bounds, free_state, 1}, Case{free_state, out_of_bounds, 2}})
    for (const CollisionChecker* c : {&fast, &exact}) {
      const_cast<CollisionChecker*>(c)->reset_counters();
      EXPECT_FALSE(c->check_motion(k.a, k.b, 0.01)) << c->backend();
      EXPECT_EQ(c->counters().state_checks, k.states) << c->backend();
    }
}

TEST(SphereBackend, BatchAgreesWithSingleStates) {
  std::mt19937 rng(31);
  const CollisionChecker c(ur5e(), bench::complex_workspace(), "spheres");
  RowMatrix qs(37, 6);
  for (int i = 0; i < qs.rows(); ++i) qs.row(i) = random_config(rng, ur5e()).transpose();
  const auto batch = c.is_valid_batch(qs);
  for (int i = 0; i < qs.rows(); ++i) EXPECT_EQ(batch[i], c.is_valid(Config(qs.row(i).transpose()))) << i;
}

// The cover's one-state test places and tests a link's spheres in lanes of eight (padded with
// repeats), the batch screen group by group across the states: the same verdicts on every state,
// in the complex workspace and in scenes of oriented boxes and cylinders (and no scene at all).
TEST(CoverBackend, OneStateAndBatchAgreeOnEveryState) {
  std::mt19937 rng(41);
  std::vector<Scene> scenes{bench::complex_workspace(), random_scene(rng, 12), random_scene(rng, 25), Scene()};
  int valid = 0, total = 0;
  for (const Scene& scene : scenes) {
    const CollisionChecker c(ur5e(), scene, "cover");
    RowMatrix qs(3000, 6);
    for (int i = 0; i < qs.rows(); ++i) qs.row(i) = random_config(rng, ur5e()).transpose();
    const auto batch = c.is_valid_batch(qs);
    for (int i = 0; i < qs.rows(); ++i) {
      const bool one = c.is_valid(qs.row(i).data());
      EXPECT_EQ(batch[i], one) << i;
      valid += one, ++total;
    }
  }
  EXPECT_GT(valid, total / 10);  // both verdicts occur
  EXPECT_LT(valid, total * 9 / 10);
}

TEST(SphereBackend, SingleStatesStopAtTheirFirstContactAndLeaveTheScratchSound) {
  // is_valid poses one state link by link and stops at the first link in contact; the scene and
  // self tests (which pose every link) must give the same verdict, on the same checker, with
  // the calls interleaved so that each starts from what a stopped or finished one left.
  std::mt19937 rng(43);
  std::vector<Scene> scenes = {bench::complex_workspace(), random_scene(rng, 15), Scene()};
  for (const Scene& scene : scenes) {
    const CollisionChecker c(ur5e(), scene, "spheres"), fcl(ur5e(), scene, "fcl");
    int stopped = 0, valid = 0;
    for (int i = 0; i < 1500; ++i) {
      const Config q = random_config(rng, ur5e());
      const bool fast = c.is_valid(q);
      const bool scene_free = c.is_collision_free_with_scene(q), self_free = c.is_self_collision_free(q);
      ASSERT_EQ(fast, scene_free && self_free) << q.transpose();
      EXPECT_EQ(fast, c.is_valid(q));
      EXPECT_FALSE(fast && !fcl.is_valid(q)) << q.transpose();
      stopped += !scene_free;
      valid += fast;
    }
    if (!scene.empty()) {
      EXPECT_GT(stopped, 100);
    }
    EXPECT_GT(valid, 50);
  }
}

TEST(SphereBackend, ConcurrentChecksAgreeWithOneThread) {
  std::mt19937 rng(41);
  const CollisionChecker c(ur5e(), bench::complex_workspace(), "spheres");
  std::vector<Config> qs;
  for (int i = 0; i < 400; ++i) qs.push_back(random_config(rng, ur5e()));
  std::vector<char> expected;
  for (const auto& q : qs) expected.push_back(c.is_valid(q) && c.check_motion(q, arm(0.0), 0.05));
  std::vector<std::thread> threads;
  std::vector<int> mismatches(8, 0);
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < qs.size(); ++i)
        if ((c.is_valid(qs[i]) && c.check_motion(qs[i], arm(0.0), 0.05)) != static_cast<bool>(expected[i]))
          ++mismatches[t];
    });
  for (auto& t : threads) t.join();
  for (int t = 0; t < 8; ++t) EXPECT_EQ(mismatches[t], 0) << "thread " << t;
}

TEST(SphereBackend, UnknownBackendIsRejectedByName) {
  try {
    CollisionChecker(ur5e(), Scene(), "bullet");
    ADD_FAILURE() << "accepted backend 'bullet'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("backend"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("bullet"), std::string::npos);
  }
  EXPECT_EQ(CollisionChecker(ur5e(), Scene()).backend(), "spheres");  // the default
  EXPECT_EQ(CollisionChecker(ur5e(), Scene(), "fcl").backend(), "fcl");
  EXPECT_EQ(CollisionChecker(ur5e(), Scene(), "spheres").backend(), "spheres");
  EXPECT_EQ(CollisionChecker(ur5e(), Scene(), "cover").backend(), "cover");
  try {
    CollisionChecker(ur5e(), Scene(), "Spheres");
    ADD_FAILURE() << "accepted backend 'Spheres'";
  } catch (const std::invalid_argument& e) {  // the message lists every backend
    for (const char* name : {"'spheres'", "'cover'", "'fcl'"}) EXPECT_NE(std::string(e.what()).find(name), std::string::npos);
  }
}

TEST(CoverBackend, IsConservativeAgainstFclAndTheExactSpheres) {
  // The cover alone decides: every state it calls valid is valid under FCL (and so under the
  // exact spheres backend), and it rejects some FCL-valid states but not most of them.
  std::mt19937 rng(12);
  for (int s = 0; s < 4; ++s) EXPECT_LT(expect_no_false_valid(random_scene(rng, 15), 1000, 200 + s, "cover"), 0.5);
  const double rejected = expect_no_false_valid(bench::complex_workspace(), 3000, 9, "cover");
  EXPECT_GT(rejected, 0.0);  // not the exact backend under another name
  EXPECT_LT(rejected, 0.3);
  EXPECT_LT(expect_no_false_valid(Scene(), 1000, 10, "cover"), 0.3);  // self-collision alone
}

TEST(CoverBackend, MotionsAndBatchesAreConservative) {
  std::mt19937 rng(22);
  std::vector<Scene> scenes{bench::complex_workspace(), random_scene(rng, 20)};
  int free = 0;  // motions the cover calls free (few of them in the dense complex workspace)
  for (const Scene& scene : scenes) {
    const CollisionChecker fcl(ur5e(), scene, "fcl"), cover(ur5e(), scene, "cover");
    for (int i = 0; i < 300; ++i) {
      const Config a = random_config(rng, ur5e()), b = random_config(rng, ur5e());
      const Config c = a + 0.1 * (b - a);
      const bool fast = cover.check_motion(a, c, 0.01);
      EXPECT_FALSE(fast && !fcl.check_motion(a, c, 0.01)) << a.transpose() << " -> " << c.transpose();
      free += fast;
    }
    RowMatrix qs(203, 6);
    for (int i = 0; i < qs.rows(); ++i) qs.row(i) = random_config(rng, ur5e()).transpose();
    const auto fast = cover.is_valid_batch(qs), exact = fcl.is_valid_batch(qs);
    for (int i = 0; i < qs.rows(); ++i) {
      EXPECT_FALSE(fast[i] && !exact[i]) << i;
      EXPECT_EQ(fast[i], cover.is_valid(Config(qs.row(i).transpose()))) << i;  // batch == single
    }
  }
  EXPECT_GT(free, 10);
}

TEST(SphereBackend, ConservativeMotionsAreFreeUnderFclAndLeaveTheChecksExact) {
  // check_motion_conservative counts every contact of the cover: it is true only where FCL finds
  // the motion free, false for some motions FCL finds free (grazing ones), and the exact checks
  // after it on the same checker (the same pooled scratch) still confirm contacts.
  std::mt19937 rng(23);
  std::vector<Scene> scenes{bench::complex_workspace(), random_scene(rng, 20)};
  int free_both = 0, stricter = 0;
  for (const Scene& scene : scenes) {
    const CollisionChecker fcl(ur5e(), scene, "fcl"), spheres(ur5e(), scene, "spheres"), cover(ur5e(), scene, "cover");
    for (int i = 0; i < 300; ++i) {
      const Config a = random_config(rng, ur5e()), b = random_config(rng, ur5e());
      const Config c = a + 0.1 * (b - a);
      const bool conservative = spheres.check_motion_conservative(a, c, 0.01);
      const bool exact = fcl.check_motion(a, c, 0.01);
      EXPECT_FALSE(conservative && !exact) << a.transpose() << " -> " << c.transpose();
      EXPECT_EQ(spheres.check_motion(a, c, 0.01), exact) << a.transpose() << " -> " << c.transpose();
      // Where nothing confirms, it is check_motion.
      EXPECT_EQ(cover.check_motion_conservative(a, c, 0.01), cover.check_motion(a, c, 0.01));
      EXPECT_EQ(fcl.check_motion_conservative(a, c, 0.01), exact);
      free_both += conservative;
      stricter += exact && !conservative;
    }
  }
  EXPECT_GT(free_both, 10);
  EXPECT_GT(stricter, 0);  // not check_motion under another name
}

TEST(SphereBackend, RrtConnectPlansAValidPathOnItAndOnTheCover) {
  const Scene scene = bench::complex_workspace();
  const CollisionChecker fcl(ur5e(), scene, "fcl");
  for (const char* backend : {"spheres", "cover"}) {
    const CollisionChecker checker(ur5e(), scene, backend);
    ClassicalPlannerOptions options;
    options.time_limit = 5.0;
    options.seed = 3;
    const Config start = arm(-1.0), goal = arm(1.2);
    ASSERT_TRUE(checker.is_valid(start) && checker.is_valid(goal)) << backend;
    const PlanResult result = plan_classical(checker, start, goal, options);
    ASSERT_TRUE(result.success()) << backend;
    EXPECT_TRUE(checker.check_path(result.path, 0.01)) << backend;
    EXPECT_TRUE(fcl.check_path(result.path, 0.01)) << backend;  // conservative: valid under FCL too
  }
}

}  // namespace
}  // namespace simpnet
