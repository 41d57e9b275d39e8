// Mesh obstacles in scenes: both backends collide with the triangles, not their bounding box
// (a probe in the empty corner of an L is free, one on a bar is not); the spheres backend's
// verdicts are FCL's on random states and motions; a robot's mesh link and a box in its bounding
// box's empty part are free; mesh files load as obstacles; bad meshes are errors naming the
// argument.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/neural_planner.h>
#include <simpnet/scene.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <unistd.h>

#include "test_support.h"

namespace simpnet {
namespace {

namespace fs = std::filesystem;
using namespace simpnet::test;

/// Vertices and triangles of a mesh under construction.
struct MeshArrays {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::int64_t, 3>> triangles;

  /// The 8 corners and 12 triangles of the box [lo, hi].
  void add_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    const auto first = static_cast<std::int64_t>(vertices.size());
    for (int i = 0; i < 8; ++i)
      vertices.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
      triangles.push_back({first + q[0], first + q[1], first + q[2]});
      triangles.push_back({first + q[0], first + q[2], first + q[3]});
    }
  }
  RowMatrix vertex_matrix() const {
    RowMatrix v(static_cast<Eigen::Index>(vertices.size()), 3);
    for (std::size_t i = 0; i < vertices.size(); ++i) v.row(i) = vertices[i].transpose();
    return v;
  }
  TriangleIndices triangle_matrix() const {
    TriangleIndices t(static_cast<Eigen::Index>(triangles.size()), 3);
    for (std::size_t i = 0; i < triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) t(i, k) = triangles[i][k];
    return t;
  }
  void write_obj(const fs::path& path) const {
    std::ofstream out(path);
    for (const auto& v : vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
    for (const auto& t : triangles) out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  }
};

/// An L of two 4 cm square bars along x and y from the origin, 0.4 m long: its bounding box
/// [0, 0.4]^2 x [0, 0.04] is mostly empty.
MeshArrays l_mesh() {
  MeshArrays m;
  m.add_box({0, 0, 0}, {0.4, 0.04, 0.04});
  m.add_box({0, 0.04, 0}, {0.04, 0.4, 0.04});
  return m;
}

/// The pose every test gives the L: 30 degrees about z, then about x, away from the origin.
Eigen::Isometry3d l_pose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  return t;
}

Scene l_scene() {
  const MeshArrays m = l_mesh();
  Scene scene;
  const Eigen::Isometry3d pose = l_pose();
  scene.add_mesh(m.vertex_matrix(), m.triangle_matrix(), pose.translation(), Eigen::Quaterniond(pose.linear()), "ell");
  return scene;
}

/// A probe robot: three prismatic joints (x, y, z) carrying `geometry`, so q is where it is.
std::string probe_urdf(const std::string& geometry) {
  std::string xml = "<?xml version=\"1.0\"?>\n<robot name=\"probe\">\n<link name=\"base\"/>\n";
  const char* axes[3] = {"1 0 0", "0 1 0", "0 0 1"};
  std::string parent = "base";
  for (int i = 0; i < 3; ++i) {
    const std::string link = i == 2 ? "tool" : "slide" + std::to_string(i);
    xml += "<joint name=\"j" + std::to_string(i) + "\" type=\"prismatic\"><parent link=\"" + parent +
           "\"/><child link=\"" + link + "\"/><axis xyz=\"" + axes[i] +
           "\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n";
    xml += "<link name=\"" + link + "\">" +
           (i == 2 ? "<collision><geometry>" + geometry + "</geometry></collision>" : std::string()) + "</link>\n";
    parent = link;
  }
  return xml + "</robot>\n";
}

const Robot& sphere_probe() {
  static const Robot robot = Robot::from_urdf_string(probe_urdf("<sphere radius=\"0.02\"/>"));
  return robot;
}

/// Both backends' verdicts on probe position `p` (mesh frame of the L), which must agree.
bool probe_valid(const Scene& scene, const Eigen::Vector3d& p_mesh) {
  const Config q = l_pose() * p_mesh;
  const bool fcl = CollisionChecker(sphere_probe(), scene, "fcl").is_valid(q);
  const bool spheres = CollisionChecker(sphere_probe(), scene, "spheres").is_valid(q);
  EXPECT_EQ(fcl, spheres) << "probe at " << p_mesh.transpose() << " (mesh frame)";
  return fcl;
}

TEST(SceneMesh, CollidesWithTheTrianglesNotTheBoundingBox) {
  const Scene scene = l_scene();
  ASSERT_EQ(scene.size(), 1);
  EXPECT_EQ(scene.obstacles()[0].type, Obstacle::Type::Mesh);
  EXPECT_TRUE(scene.boxes().rows() == 0);
  // In the L's bounding box, 0.2 m from either bar: free (the bound alone would call it hit).
  EXPECT_TRUE(probe_valid(scene, {0.3, 0.3, 0.02}));
  EXPECT_TRUE(probe_valid(scene, {0.2, 0.2, 0.02}));
  // On a bar, inside it, and grazing its face: colliding.
  EXPECT_FALSE(probe_valid(scene, {0.3, 0.02, 0.02}));
  EXPECT_FALSE(probe_valid(scene, {0.02, 0.3, 0.05}));   // 1 cm above the bar's top face
  EXPECT_FALSE(probe_valid(scene, {0.3, 0.055, 0.02}));  // 1.5 cm beyond the face, radius 2 cm
  // Just clear of a face, and far away: free.
  EXPECT_TRUE(probe_valid(scene, {0.3, 0.065, 0.02}));
  EXPECT_TRUE(probe_valid(scene, {-0.5, 0.5, 0.5}));
}

TEST(SceneMesh, SpheresVerdictsEqualFclWithMeshesInTheScene) {
  // The UR5e among an L, a thin slanted plate (two triangles) and a box: every verdict the
  // spheres backend gives on random states and short motions is FCL's.
  Scene scene;
  MeshArrays ell = l_mesh();
  for (auto& v : ell.vertices) v *= 1.5;
  scene.add_mesh(ell.vertex_matrix(), ell.triangle_matrix(), {0.2, 0.1, 0.2},
                 Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY())));
  RowMatrix plate(4, 3);
  plate << -0.3, -0.3, 0, 0.3, -0.3, 0, 0.3, 0.3, 0, -0.3, 0.3, 0;
  TriangleIndices two(2, 3);
  two << 0, 1, 2, 0, 2, 3;
  scene.add_mesh(plate, two, {-0.3, 0.3, 0.5}, Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 1, 0).normalized())));
  scene.add_box({0.0, -0.5, 0.3}, {0.2, 0.2, 0.2});
  const CollisionChecker fcl(ur5e(), scene, "fcl"), spheres(ur5e(), scene, "spheres");
  std::mt19937 rng(3);
  int free_both = 0, colliding_both = 0;
  RowMatrix qs(3000, 6);
  for (int i = 0; i < qs.rows(); ++i) qs.row(i) = random_config(rng, ur5e()).transpose();
  const auto fast = spheres.is_valid_batch(qs), exact = fcl.is_valid_batch(qs);
  for (int i = 0; i < qs.rows(); ++i) {
    const Config q = qs.row(i).transpose();
    ASSERT_EQ(spheres.is_collision_free_with_scene(q), fcl.is_collision_free_with_scene(q)) << q.transpose();
    EXPECT_EQ(fast[i], exact[i]);
    free_both += fast[i] && exact[i];
    colliding_both += !fast[i] && !exact[i];
  }
  EXPECT_GT(free_both, 300);
  EXPECT_GT(colliding_both, 300);
  for (int i = 0; i < 300; ++i) {
    const Config a = random_config(rng, ur5e()), b = random_config(rng, ur5e());
    const Config c = a + 0.1 * (b - a);
    EXPECT_EQ(spheres.check_motion(a, c, 0.01), fcl.check_motion(a, c, 0.01));
  }
}

/// A fresh empty folder under the temp directory, removed at scope end.
struct TempDir {
  fs::path path = fs::temp_directory_path() / ("simpnet_scene_mesh_" + std::to_string(::getpid()));
  TempDir() { fs::create_directories(path); }
  ~TempDir() { fs::remove_all(path); }
};

TEST(SceneMesh, AMeshLinkIsFreeBesideABoxInItsBoundingBox) {
  // The probe carries the L as its mesh link; a small box lies in the L's empty corner, on the
  // mid-line of its bounding box (where the separation filters' capsule runs): free under both
  // backends, as FCL has it; moved onto a bar's face: colliding (wholly inside the closed bar it
  // would touch no triangle).
  TempDir dir;
  l_mesh().write_obj(dir.path / "ell.obj");
  const Robot robot = Robot::from_urdf_string(probe_urdf("<mesh filename=\"ell.obj\"/>"), "", "", {}, "<probe>", "",
                                              {}, dir.path.string());
  const Config q = Config::Zero(3);
  for (const auto& [center, valid] : {std::pair{Eigen::Vector3d(0.3, 0.2, 0.02), true},
                                      std::pair{Eigen::Vector3d(0.3, 0.04, 0.02), false}}) {
    Scene scene;
    scene.add_box(center, {0.02, 0.02, 0.02});
    EXPECT_EQ(CollisionChecker(robot, scene, "fcl").is_valid(q), valid) << center.transpose();
    EXPECT_EQ(CollisionChecker(robot, scene, "spheres").is_valid(q), valid) << center.transpose();
  }
}

TEST(SceneMesh, MeshFilesLoadAsObstacles) {
  TempDir dir;
  l_mesh().write_obj(dir.path / "ell.obj");
  Scene from_file;
  const Eigen::Isometry3d pose = l_pose();
  from_file.add_mesh_file((dir.path / "ell.obj").string(), pose.translation(), Eigen::Quaterniond(pose.linear()),
                          Eigen::Vector3d::Ones(), "ell", {{"props", dir.path.string()}});
  Scene from_package;
  from_package.add_mesh_file("package://props/ell.obj", pose.translation(), Eigen::Quaterniond(pose.linear()),
                             {2, 2, 2}, "", {{"props", dir.path.string()}});
  ASSERT_EQ(from_file.obstacles()[0].mesh->triangles.size(), 24u);
  EXPECT_EQ(from_package.obstacles()[0].name, "mesh0");
  EXPECT_NEAR(mesh_bounds(*from_package.obstacles()[0].mesh).second.x(), 0.8, 1e-6);  // scaled
  EXPECT_TRUE(probe_valid(from_file, {0.3, 0.3, 0.02}));
  EXPECT_FALSE(probe_valid(from_file, {0.3, 0.02, 0.02}));
  for (const auto& [filename, expected] :
       {std::pair{std::string("missing.obj"), std::string("cannot be opened")},
        std::pair{std::string("package://nope/ell.obj"), std::string("package 'nope' is not in package_dirs")}}) {
    try {
      Scene().add_mesh_file(filename);
      ADD_FAILURE() << filename;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("filename"), std::string::npos) << e.what();
    }
  }
}

TEST(SceneMesh, BadMeshesAreErrorsNamingTheArgument) {
  const MeshArrays m = l_mesh();
  const RowMatrix v = m.vertex_matrix();
  const TriangleIndices t = m.triangle_matrix();
  auto expect_error = [](auto add, const std::string& expected) {
    try {
      Scene scene;
      add(scene);
      ADD_FAILURE() << "no error, expected: " << expected;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  RowMatrix nan = v;
  nan(3, 1) = std::nan("");
  RowMatrix far = v;
  far(0, 0) = 2e6;
  TriangleIndices out_of_range = t, negative = t;
  out_of_range(5, 2) = v.rows();
  negative(0, 0) = -1;
  TriangleIndices degenerate(2, 3);
  degenerate << 0, 0, 1, 2, 2, 2;
  RowMatrix collinear(3, 3);
  collinear << 0, 0, 0, 1, 1, 1, 2, 2, 2;
  TriangleIndices one(1, 3);
  one << 0, 1, 2;
  expect_error([&](Scene& s) { s.add_mesh(nan, t); }, "vertices: expected finite");
  expect_error([&](Scene& s) { s.add_mesh(far, t); }, "vertices: expected finite coordinates within 1e6 m");
  expect_error([&](Scene& s) { s.add_mesh(v.leftCols(2), t); }, "vertices: expected an (n, 3) array");
  expect_error([&](Scene& s) { s.add_mesh(v, t.leftCols(2)); }, "triangles: expected an (m, 3) array");
  expect_error([&](Scene& s) { s.add_mesh(v, TriangleIndices(0, 3)); }, "triangles: expected an (m, 3) array");
  expect_error([&](Scene& s) { s.add_mesh(v, out_of_range); }, "triangles: row 5 indexes vertex 16");
  expect_error([&](Scene& s) { s.add_mesh(v, negative); }, "triangles: row 0 indexes vertex -1");
  expect_error([&](Scene& s) { s.add_mesh(v, degenerate); }, "triangles: every triangle has zero area");
  expect_error([&](Scene& s) { s.add_mesh(collinear, one); }, "triangles: every triangle has zero area");
  expect_error([&](Scene& s) { s.add_mesh(v, t, {std::nan(""), 0, 0}); }, "center:");
  expect_error([&](Scene& s) { s.add_mesh(v, t, {0, 0, 0}, Eigen::Quaterniond(0, 0, 0, 0)); }, "quat_xyzw:");
}

TEST(SceneMesh, TheNeuralPlannerRefusesAMeshItIsNotToldHowToSee) {
  const Scene scene = l_scene();
  const CollisionChecker checker(ur5e(), scene, "fcl");
  NeuralPlannerOptions options;
  options.time_limit = 0.1;
  // The sampler is never asked: the scene is refused before planning starts.
  struct NeverSampler final : Sampler {
    FeatureKind feature_kind() const override { return FeatureKind::Full; }
    void propose(const SamplerQuery&, float*) override { ADD_FAILURE() << "sampled"; }
  } sampler;
  try {
    plan_neural(checker, arm(0.3), arm(0.5), sampler, options);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("obstacles: the scene's obstacle 'ell' is a mesh"), std::string::npos)
        << e.what();
  }
  // Nor does it drop or misread any other shape the networks do not read.
  Scene shapes;
  shapes.add_cylinder({0.5, 0.5, 0.3}, 0.05, 0.3, Eigen::Quaterniond::Identity(), "post");
  Scene rotated;
  rotated.add_box({0.5, 0.5, 0.3}, {0.1, 0.1, 0.1}, Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                  "tilted");
  for (const auto& [bad, expected] : {std::pair{shapes, "'post' is a cylinder"}, std::pair{rotated, "'tilted' is a rotated box"}}) {
    const CollisionChecker c(ur5e(), bad, "fcl");
    try {
      plan_neural(c, arm(0.3), arm(0.5), sampler, options);
      ADD_FAILURE() << "no error for " << expected;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace simpnet
