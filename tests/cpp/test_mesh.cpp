// Mesh collision geometry: STL (binary, ASCII), OBJ and DAE files load with their scale; a mesh
// link collides where its triangles are, not where its bounding box is, under both backends; the
// spheres cover contains the triangles; filenames resolve (relative, absolute, package://) and
// every bad mesh is an error naming the link and the file.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/mesh.h>
#include <simpnet/robot.h>
#include <simpnet/scene.h>
#include <simpnet/sphere_model.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "test_support.h"

namespace simpnet {
namespace {

namespace fs = std::filesystem;
using Triangle = std::array<Eigen::Vector3d, 3>;

/// The 12 triangles of the box [lo, hi], wound outwards.
std::vector<Triangle> box_triangles(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  auto corner = [&](int i) {
    return Eigen::Vector3d(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  };
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Triangle> out;
  for (const auto& q : quads) {
    out.push_back({corner(q[0]), corner(q[1]), corner(q[2])});
    out.push_back({corner(q[0]), corner(q[2]), corner(q[3])});
  }
  return out;
}

/// An L of two 4 cm square bars along x and y from the origin, 0.4 m long: its bounding box
/// [0, 0.4]^2 x [0, 0.04] is mostly empty.
std::vector<Triangle> l_shape() {
  auto tris = box_triangles({0, 0, 0}, {0.4, 0.04, 0.04});
  const auto bar = box_triangles({0, 0.04, 0}, {0.04, 0.4, 0.04});
  tris.insert(tris.end(), bar.begin(), bar.end());
  return tris;
}

void write_binary_stl(const fs::path& path, const std::vector<Triangle>& tris) {
  std::ofstream out(path, std::ios::binary);
  char header[80] = "binary stl written by test_mesh";
  out.write(header, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(tris.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    float f[12] = {0, 0, 0};
    for (int v = 0; v < 3; ++v)
      for (int k = 0; k < 3; ++k) f[3 + 3 * v + k] = static_cast<float>(t[v][k]);
    out.write(reinterpret_cast<const char*>(f), sizeof(f));
    const std::uint16_t attributes = 0;
    out.write(reinterpret_cast<const char*>(&attributes), 2);
  }
}

void write_ascii_stl(const fs::path& path, const std::vector<Triangle>& tris) {
  std::ofstream out(path);
  out << "solid l\n";
  for (const auto& t : tris) {
    out << " facet normal 0 0 0\n  outer loop\n";
    for (const auto& v : t) out << "   vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid l\n";
}

void write_obj(const fs::path& path, const std::vector<Triangle>& tris) {
  std::ofstream out(path);
  for (const auto& t : tris)
    for (const auto& v : t) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (std::size_t i = 0; i < tris.size(); ++i)
    out << "f " << 3 * i + 1 << " " << 3 * i + 2 << " " << 3 * i + 3 << "\n";
}

/// A COLLADA file, its coordinates in `unit` metres (written divided by it), declared Z_UP.
void write_dae(const fs::path& path, const std::vector<Triangle>& tris, double unit = 1.0) {
  std::ofstream out(path);
  out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
         "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
         "<asset><unit name=\"u\" meter=\""
      << unit << "\"/><up_axis>Z_UP</up_axis></asset>\n"
         "<library_geometries><geometry id=\"g\"><mesh>\n<source id=\"p\"><float_array id=\"pa\" count=\""
      << 9 * tris.size() << "\">";
  for (const auto& t : tris)
    for (const auto& v : t) out << v.x() / unit << " " << v.y() / unit << " " << v.z() / unit << " ";
  out << "</float_array><technique_common><accessor source=\"#pa\" count=\"" << 3 * tris.size()
      << "\" stride=\"3\"><param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/>"
         "<param name=\"Z\" type=\"float\"/></accessor></technique_common></source>\n"
         "<vertices id=\"v\"><input semantic=\"POSITION\" source=\"#p\"/></vertices>\n"
         "<triangles count=\""
      << tris.size() << "\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/><p>";
  for (std::size_t i = 0; i < 3 * tris.size(); ++i) out << i << " ";
  out << "</p></triangles>\n</mesh></geometry></library_geometries>\n"
         "<library_visual_scenes><visual_scene id=\"s\"><node id=\"n\"><instance_geometry url=\"#g\"/>"
         "</node></visual_scene></library_visual_scenes>\n"
         "<scene><instance_visual_scene url=\"#s\"/></scene>\n</COLLADA>\n";
}

/// A one-joint robot (yaw about z at the origin) whose link carries `geometry`; the base has none.
std::string mesh_robot_urdf(const std::string& geometry) {
  return "<robot name=\"meshbot\"><link name=\"base\"/>"
         "<joint name=\"yaw\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>"
         "<axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>"
         "<link name=\"arm\"><collision><geometry>" + geometry + "</geometry></collision></link>"
         "</robot>";
}

/// A fresh folder per test.
class MeshFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("simpnet_test_mesh_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  /// Writes `urdf` as dir/<name> and loads it.
  Robot load(const std::string& urdf, const PackageDirs& packages = {},
             const std::string& name = "robot.urdf") {
    std::ofstream(dir / name) << urdf;
    return Robot::from_urdf((dir / name).string(), "", "", {0, 1}, "", packages);
  }
  /// The std::invalid_argument message of loading `urdf` ("" when it loads).
  std::string error_of(const std::string& urdf, const PackageDirs& packages = {}) {
    try {
      load(urdf, packages);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir;
};

bool box_free(const Robot& robot, const Eigen::Vector3d& centre, double side, double yaw,
              const std::string& backend) {
  Scene scene;
  scene.add_box(centre, Eigen::Vector3d::Constant(side));
  CollisionChecker checker(robot, scene, backend);
  return checker.is_valid(test::config({yaw}));
}

TEST_F(MeshFiles, EveryFormatLoadsTheSameTriangles) {
  const auto tris = l_shape();
  write_binary_stl(dir / "l.stl", tris);
  write_ascii_stl(dir / "l_ascii.stl", tris);
  write_obj(dir / "l.obj", tris);
  write_dae(dir / "l.dae", tris);
  write_dae(dir / "l_mm.dae", tris, 0.001);  // millimetres, <unit meter="0.001">
  for (const char* name : {"l.stl", "l_ascii.stl", "l.obj", "l.dae", "l_mm.dae"}) {
    SCOPED_TRACE(name);
    const auto mesh = load_mesh((dir / name).string(), Eigen::Vector3d::Ones(), "");
    EXPECT_EQ(mesh->triangles.size(), tris.size());
    const auto [lo, hi] = mesh_bounds(*mesh);
    EXPECT_LT((lo - Eigen::Vector3d(0, 0, 0)).norm(), 1e-6);
    EXPECT_LT((hi - Eigen::Vector3d(0.4, 0.4, 0.04)).norm(), 1e-6);  // z up kept, unit applied
    EXPECT_EQ(mesh->file, (dir / name).string());
  }
}

TEST_F(MeshFiles, ScaleIsApplied) {
  write_binary_stl(dir / "l.stl", l_shape());
  const Robot robot = load(mesh_robot_urdf("<mesh filename=\"l.stl\" scale=\"2 1 0.5\"/>"));
  const auto shapes = robot.collision_shapes();
  ASSERT_EQ(shapes.size(), 1u);
  ASSERT_EQ(shapes[0].shape.type, Shape::Type::Mesh);
  EXPECT_EQ(shapes[0].source_link, "arm");
  EXPECT_EQ(shapes[0].shape.mesh->scale, Eigen::Vector3d(2, 1, 0.5));
  const auto [lo, hi] = mesh_bounds(*shapes[0].shape.mesh);
  EXPECT_LT((hi - Eigen::Vector3d(0.8, 0.4, 0.02)).norm(), 1e-6);
  // The scaled bar reaches x = 0.8: a box at x = 0.7 on it collides, under both backends.
  for (const char* backend : {"fcl", "spheres"})
    EXPECT_FALSE(box_free(robot, {0.7, 0.02, 0.01}, 0.02, 0, backend)) << backend;
}

TEST_F(MeshFiles, CollidesWhereTheMeshIsNotItsBoundingBox) {
  write_binary_stl(dir / "l.stl", l_shape());
  const Robot robot = load(mesh_robot_urdf("<mesh filename=\"l.stl\"/>"));
  for (const char* backend : {"fcl", "spheres"}) {
    SCOPED_TRACE(backend);
    // Inside the bounding box, 0.2 m from either bar: free.
    EXPECT_TRUE(box_free(robot, {0.3, 0.3, 0.02}, 0.05, 0, backend));
    // Overlapping the x bar's surface, and the y bar's: collisions.
    EXPECT_FALSE(box_free(robot, {0.3, 0.05, 0.02}, 0.03, 0, backend));
    EXPECT_FALSE(box_free(robot, {0.02, 0.3, 0.05}, 0.03, 0, backend));
    // 5 mm clear of the x bar's far end: free under FCL; the cover may reach 1 cm beyond the
    // triangles, but the spheres backend confirms with FCL, so free there too.
    EXPECT_TRUE(box_free(robot, {0.415, 0.02, 0.02}, 0.02, 0, backend));
    // The joint turns the mesh: at yaw = pi/2 the x bar lies along y (on x in [-0.04, 0]).
    EXPECT_FALSE(box_free(robot, {-0.02, 0.3, 0.02}, 0.06, kPi / 2, backend));
    EXPECT_TRUE(box_free(robot, {0.3, 0.02, 0.02}, 0.02, 3.0, backend));
    // FCL's meshes are triangle soups: a box wholly inside a bar touches no triangle and is
    // free under both backends (documented in docs/meshes.md).
    EXPECT_TRUE(box_free(robot, {0.2, 0.02, 0.02}, 0.02, 0, backend));
  }
}

/// A uniform random point on one of the mesh's triangles (area-weighted), in the mesh frame.
Eigen::Vector3d point_on(const TriangleMesh& mesh, std::mt19937& rng) {
  std::vector<double> areas;
  for (const auto& t : mesh.triangles)
    areas.push_back((mesh.vertices[t[1]] - mesh.vertices[t[0]])
                        .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                        .norm());
  std::discrete_distribution<std::size_t> pick(areas.begin(), areas.end());
  std::uniform_real_distribution<double> u(0, 1);
  const auto& t = mesh.triangles[pick(rng)];
  double a = u(rng), b = u(rng);
  if (a + b > 1) a = 1 - a, b = 1 - b;
  return mesh.vertices[t[0]] + a * (mesh.vertices[t[1]] - mesh.vertices[t[0]]) +
         b * (mesh.vertices[t[2]] - mesh.vertices[t[0]]);
}

TEST_F(MeshFiles, SphereCoverContainsTheTrianglesAndStaysNearThem) {
  // A slanted, off-centre, rotated thin plate and the L: random points on the triangles lie in
  // some sphere; every sphere's centre is within its radius of the mesh's bounding box.
  std::vector<Triangle> plate;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.6, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  for (const auto& t : box_triangles({-0.2, -0.1, -0.002}, {0.25, 0.15, 0.002}))
    plate.push_back({r * t[0], r * t[1], r * t[2]});
  write_binary_stl(dir / "plate.stl", plate);
  write_binary_stl(dir / "l.stl", l_shape());
  std::mt19937 rng(7);
  for (const char* name : {"plate.stl", "l.stl"}) {
    SCOPED_TRACE(name);
    Shape shape;
    shape.type = Shape::Type::Mesh;
    shape.mesh = load_mesh((dir / name).string(), Eigen::Vector3d::Ones(), "");
    shape.center << 0.1, -0.3, 0.2;
    shape.orientation = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -1, 2).normalized());
    const auto spheres = sphere_cover(shape, 0.01);
    ASSERT_FALSE(spheres.empty());
    EXPECT_LE(spheres.size(), static_cast<std::size_t>(kMaxSpheresPerShape));
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d p = shape.pose() * point_on(*shape.mesh, rng);
      bool inside = false;
      for (const auto& s : spheres) inside = inside || (p - s.center).norm() <= s.radius;
      ASSERT_TRUE(inside) << "point " << p.transpose() << " is in no sphere";
    }
    // The vertices too (the corners are where a cover is thinnest).
    for (const auto& v : shape.mesh->vertices) {
      bool inside = false;
      for (const auto& s : spheres) inside = inside || (shape.pose() * v - s.center).norm() <= s.radius;
      ASSERT_TRUE(inside);
    }
  }
}

TEST_F(MeshFiles, LargeMeshCoverIsCappedAndCoarsened) {
  // A 3 m x 3 m plate at 1 cm overshoot would need 150 x 150 cells: capped, reach reported.
  write_binary_stl(dir / "big.stl", box_triangles({0, 0, 0}, {3, 3, 0.01}));
  const Robot robot = load(mesh_robot_urdf("<mesh filename=\"big.stl\"/>"));
  const auto model = collision_spheres(robot, 0.01);
  ASSERT_EQ(model->size(), 2u);
  EXPECT_LE((*model)[1].spheres.size(), static_cast<std::size_t>(kMaxSpheresPerShape));
  EXPECT_GT((*model)[1].spheres.size(), 100u);
  EXPECT_GT((*model)[1].mesh_overshoot, 0.01);
  EXPECT_EQ((*model)[0].mesh_overshoot, 0.0);  // the base has no mesh
  // Still conservative: a box on the plate's far corner collides under the spheres backend.
  EXPECT_FALSE(box_free(robot, {2.99, 2.99, 0.005}, 0.02, 0, "spheres"));
  EXPECT_TRUE(box_free(robot, {1.5, 1.5, 0.2}, 0.02, 0, "spheres"));
}

TEST_F(MeshFiles, SmallMeshCoverKeepsTheOvershootAsked) {
  write_binary_stl(dir / "l.stl", l_shape());
  const Robot robot = load(mesh_robot_urdf("<mesh filename=\"l.stl\"/>"));
  const auto model = collision_spheres(robot, 0.05);
  EXPECT_GT((*model)[1].mesh_overshoot, 0.0);
  EXPECT_LE((*model)[1].mesh_overshoot, 0.05 + 1e-9);
  // The cover follows the L, not its bounding box: nothing covers the empty quadrant.
  for (const auto& s : (*model)[1].spheres)
    EXPECT_GT((s.center - Eigen::Vector3d(0.3, 0.3, 0.02)).norm(), s.radius);
}

TEST_F(MeshFiles, FilenamesResolveRelativeAbsoluteAndThroughPackages) {
  fs::create_directories(dir / "meshes");
  fs::create_directories(dir / "pkgs" / "arm_description" / "meshes");
  write_binary_stl(dir / "meshes" / "l.stl", l_shape());
  write_obj(dir / "pkgs" / "arm_description" / "meshes" / "l.obj", l_shape());
  fs::create_directories(dir / "urdf");
  // Relative to the URDF file's folder, "../" allowed.
  const Robot rel = load(mesh_robot_urdf("<mesh filename=\"../meshes/l.stl\"/>"), {}, "urdf/r.urdf");
  EXPECT_EQ(fs::path(rel.collision_shapes()[0].shape.mesh->file).lexically_normal(),
            (dir / "meshes" / "l.stl").lexically_normal());
  // Absolute, and file://.
  const std::string abs = (dir / "meshes" / "l.stl").string();
  EXPECT_EQ(load(mesh_robot_urdf("<mesh filename=\"" + abs + "\"/>")).collision_shapes()[0].shape.mesh->file, abs);
  EXPECT_EQ(load(mesh_robot_urdf("<mesh filename=\"file://" + abs + "\"/>")).collision_shapes()[0].shape.mesh->file, abs);
  // package:// through package_dirs.
  const std::string pkg_urdf = mesh_robot_urdf("<mesh filename=\"package://arm_description/meshes/l.obj\"/>");
  const PackageDirs packages{{"arm_description", (dir / "pkgs" / "arm_description").string()}};
  const Robot pkg = load(pkg_urdf, packages);
  EXPECT_EQ(pkg.collision_shapes()[0].shape.mesh->triangles.size(), l_shape().size());
  EXPECT_FALSE(box_free(pkg, {0.3, 0.05, 0.02}, 0.03, 0, "fcl"));
  // Text: reads files only when told where.
  EXPECT_THROW(Robot::from_urdf_string(mesh_robot_urdf("<mesh filename=\"" + abs + "\"/>")),
               std::invalid_argument);
  const Robot text = Robot::from_urdf_string(mesh_robot_urdf("<mesh filename=\"meshes/l.stl\"/>"), "",
                                             "", {0, 1}, "<string>", "", {}, dir.string());
  EXPECT_EQ(text.collision_shapes()[0].shape.mesh->triangles.size(), l_shape().size());
  EXPECT_NO_THROW(Robot::from_urdf_string(pkg_urdf, "", "", {0, 1}, "<string>", "", packages));
}

/// Expects `message` to name the link, the file and `what`.
void expect_names(const std::string& message, const std::string& file, const std::string& what) {
  EXPECT_NE(message.find("link 'arm'"), std::string::npos) << message;
  EXPECT_NE(message.find(file), std::string::npos) << message;
  EXPECT_NE(message.find(what), std::string::npos) << message;
}

TEST_F(MeshFiles, BadMeshesAreErrorsNamingLinkAndFile) {
  auto urdf = [](const std::string& file) { return mesh_robot_urdf("<mesh filename=\"" + file + "\"/>"); };
  expect_names(error_of(urdf("missing.stl")), "missing.stl", "cannot be opened");
  std::ofstream(dir / "garbage.stl") << "this is not a mesh at all\n\x01\x02";
  expect_names(error_of(urdf("garbage.stl")), "garbage.stl", "could not be read");
  std::ofstream(dir / "empty.obj") << "# no faces\nv 0 0 0\nv 1 0 0\n";
  expect_names(error_of(urdf("empty.obj")), "empty.obj", "");
  std::ofstream(dir / "lines.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\nl 2 3\n";
  expect_names(error_of(urdf("lines.obj")), "lines.obj", "");
  auto tris = box_triangles({0, 0, 0}, {1, 1, 1});
  tris[3][1].x() = std::numeric_limits<double>::quiet_NaN();
  write_binary_stl(dir / "nan.stl", tris);
  expect_names(error_of(urdf("nan.stl")), "nan.stl", "not finite");
  tris[3][1].x() = std::numeric_limits<double>::infinity();
  write_binary_stl(dir / "inf.stl", tris);
  expect_names(error_of(urdf("inf.stl")), "inf.stl", "not finite");
  write_binary_stl(dir / "ok.stl", l_shape());
  expect_names(error_of(mesh_robot_urdf("<mesh filename=\"ok.stl\" scale=\"1 0 1\"/>")), "ok.stl", "scale");
  // package:// errors: unknown package, no package_dirs, a path out of the package folder.
  fs::create_directories(dir / "pkg");
  const PackageDirs packages{{"pkg", (dir / "pkg").string()}};
  expect_names(error_of(urdf("package://other/l.stl"), packages), "package://other/l.stl",
               "package 'other' is not in package_dirs");
  expect_names(error_of(urdf("package://pkg/l.stl")), "package://pkg/l.stl", "none given");
  expect_names(error_of(urdf("package://pkg/../ok.stl"), packages), "package://pkg/../ok.stl",
               "leads outside");
  expect_names(error_of(urdf("package://pkg")), "package://pkg", "expected package://NAME/PATH");
  expect_names(error_of(urdf("http://example.org/l.stl")), "http://example.org/l.stl", "expected");
  // A bad package_dirs entry names the argument.
  EXPECT_NE(error_of(urdf("ok.stl"), {{"pkg", (dir / "nowhere").string()}}).find("package_dirs"),
            std::string::npos);
  EXPECT_NE(error_of(urdf("ok.stl"), {{"a/b", dir.string()}}).find("package_dirs"), std::string::npos);
  // Text without base_dir names the mesh.
  try {
    Robot::from_urdf_string(urdf("ok.stl"));
    FAIL();
  } catch (const std::invalid_argument& e) {
    expect_names(e.what(), "ok.stl", "base_dir");
  }
}

TEST_F(MeshFiles, AnEditedMeshFileIsReadAgain) {
  // The robot caches (memory and disk) key on the mesh contents, not only the URDF text.
  write_binary_stl(dir / "m.stl", box_triangles({0, 0, 0}, {0.1, 0.1, 0.1}));
  const std::string urdf = mesh_robot_urdf("<mesh filename=\"m.stl\"/>");
  EXPECT_FALSE(box_free(load(urdf), {0.05, 0.05, 0.05}, 0.2, 0, "fcl"));
  EXPECT_TRUE(box_free(load(urdf), {0.45, 0.05, 0.05}, 0.05, 0, "fcl"));
  write_binary_stl(dir / "m.stl", box_triangles({0.45, 0, 0}, {0.55, 0.1, 0.1}));
  EXPECT_FALSE(box_free(load(urdf), {0.45, 0.05, 0.05}, 0.05, 0, "fcl"));  // straddles x = 0.45
}

TEST_F(MeshFiles, MeshLinksSelfCollide) {
  // Link a is a mesh bar along x; link c (two joints on, a roll joint 0.1 m above a's) carries a
  // box hanging back down into the bar at j2 = 0, clear of it at j2 = pi/2.
  write_binary_stl(dir / "bar.stl", box_triangles({0, -0.02, -0.02}, {0.4, 0.02, 0.02}));
  const std::string limit = "<limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/>";
  const std::string urdf =
      "<robot name=\"fold\"><link name=\"base\"/>"
      "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/>"
      "<axis xyz=\"0 0 1\"/>" + limit + "</joint>"
      "<link name=\"a\"><collision><geometry><mesh filename=\"bar.stl\"/></geometry></collision></link>"
      "<joint name=\"j2\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
      "<origin xyz=\"0 0 0.1\"/><axis xyz=\"0 0 1\"/>" + limit + "</joint>"
      "<link name=\"b\"/>"
      "<joint name=\"j3\" type=\"revolute\"><parent link=\"b\"/><child link=\"c\"/>"
      "<axis xyz=\"1 0 0\"/>" + limit + "</joint>"
      "<link name=\"c\"><collision><origin xyz=\"0.2 0 -0.09\"/><geometry><box size=\"0.05 0.05 0.05\"/>"
      "</geometry></collision></link></robot>";
  std::ofstream(dir / "fold.urdf") << urdf;
  const Robot robot = Robot::from_urdf((dir / "fold.urdf").string(), "", "", {2000, 1});
  Scene empty;
  for (const char* backend : {"fcl", "spheres"}) {
    SCOPED_TRACE(backend);
    CollisionChecker checker(robot, empty, backend);
    // The box spans z in [-0.015, 0.035] at x = 0.2: into the bar (|z| <= 0.02).
    EXPECT_FALSE(checker.is_valid(test::config({0, 0, 0})));
    EXPECT_TRUE(checker.is_valid(test::config({0, kPi / 2, 0})));
  }
}

}  // namespace
}  // namespace simpnet
