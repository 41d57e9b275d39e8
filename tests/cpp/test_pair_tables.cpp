// The spheres backend's certified-free tables of self-collision pairs (cpp/src/pair_tables.h):
// which UR5e pairs get one and over which joints, and that a state a table certifies is one in
// which FCL finds the pair's primitives apart.
#include <gtest/gtest.h>

#include <fcl/fcl.h>

#include <cstdlib>
#include <limits>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "fcl_shapes.h"
#include "pair_tables.h"
#include "robot_impl.h"
#include "skip_cache.h"
#include "test_support.h"

namespace simpnet {
namespace {

using spheres_table = detail::spheres::FreeTable;

struct Pairs {
  std::vector<int> a, b;
};

/// Every link pair the robot checks (not skipped), as the spheres backend lists them.
Pairs checked_pairs(const Robot& robot) {
  Pairs p;
  const auto& skip = robot.self_collision_skip();
  const int n = static_cast<int>(robot.links().size());
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (!robot.links()[a].shapes.empty() && !robot.links()[b].shapes.empty() &&
          !std::binary_search(skip.begin(), skip.end(), std::make_pair(a, b))) {
        p.a.push_back(a);
        p.b.push_back(b);
      }
  return p;
}

/// Whether links a and b of `robot` touch in state q, by FCL on every primitive pair.
bool links_touch(const Robot& robot, const Config& q, int a, int b) {
  std::vector<Eigen::Isometry3d> frames(robot.links().size());
  robot.link_frames(q.data(), frames.data());
  for (const auto& x : robot.links()[a].shapes)
    for (const auto& y : robot.links()[b].shapes) {
      fcl::CollisionObjectd ox(detail::make_geometry(x)), oy(detail::make_geometry(y));
      const Eigen::Isometry3d px = frames[a] * x.pose(), py = frames[b] * y.pose();
      ox.setTransform(px.linear(), px.translation());
      oy.setTransform(py.linear(), py.translation());
      ox.computeAABB(), oy.computeAABB();
      if (detail::objects_touch_either(ox, oy)) return true;
    }
  return false;
}

TEST(FreeTables, Ur5ePairsGetTablesOverTheJointsThatMatter) {
  const Robot robot = Robot::ur5e();
  const Pairs p = checked_pairs(robot);
  const auto tables = detail::free_tables(robot, p.a, p.b);
  std::map<std::pair<int, int>, std::vector<int>> joints;
  for (const auto& t : *tables) joints[{p.a[t.pair], p.b[t.pair]}] = std::vector<int>(t.joint, t.joint + t.dims);
  // wrist_3 turns about its own cylinder's axis, wrist_1 and wrist_2 too, and the base's cylinder
  // is symmetric about the shoulder pan axis: those joints are set aside.
  const std::map<std::pair<int, int>, std::vector<int>> expected = {
      {{0, 3}, {1, 2}}, {{0, 4}, {1, 2}}, {{1, 3}, {1, 2}}, {{1, 4}, {1, 2}}, {{2, 4}, {2}},
      {{2, 5}, {2, 3}}, {{3, 6}, {3, 4}}, {{4, 6}, {4}}};
  EXPECT_EQ(joints, expected);
  for (const auto& t : *tables) {
    std::size_t set = 0;
    for (auto word : t.bits) set += static_cast<std::size_t>(__builtin_popcountll(word));
    // Most of each grid is certified: these pairs touch only near a few joint values.
    EXPECT_GT(set, t.bits.size() * 64 / 2) << "pair " << p.a[t.pair] << "-" << p.b[t.pair];
  }
  // The same robot again: the cached tables.
  EXPECT_EQ(detail::free_tables(robot, p.a, p.b), tables);
}

TEST(FreeTables, ACertifiedStateIsApartUnderFcl) {
  const Robot robot = Robot::ur5e();
  const Pairs p = checked_pairs(robot);
  const auto tables = detail::free_tables(robot, p.a, p.b);
  std::mt19937 rng(11);
  int certified = 0, touching = 0;
  for (int n = 0; n < 20000; ++n) {
    Config q = test::random_config(rng, robot);
    // Near every table's undecided cells too: the wrist folded onto the forearm.
    if (n % 2) q[4] = std::normal_distribution<double>(0, 0.3)(rng) + (n % 4 == 1 ? 0.0 : 3.14159);
    for (const auto& t : *tables) {
      const bool touch = links_touch(robot, q, p.a[t.pair], p.b[t.pair]);
      touching += touch;
      if (t.free_at(q.data())) {
        ++certified;
        ASSERT_FALSE(touch) << "pair " << p.a[t.pair] << "-" << p.b[t.pair] << " at " << q.transpose();
      }
    }
  }
  EXPECT_GT(certified, 20000 * static_cast<int>(tables->size()) / 2);
  EXPECT_GT(touching, 0);  // the sample reaches contacts
}

TEST(FreeTables, AngleBeyondTheLookupRangeIsNotCertified) {
  const Robot robot = Robot::ur5e();
  const Pairs p = checked_pairs(robot);
  const auto tables = detail::free_tables(robot, p.a, p.b);
  ASSERT_FALSE(tables->empty());
  Config q = Config::Zero(robot.dof());
  for (const auto& t : *tables)
    for (int d = 0; d < t.dims; ++d) {  // each axis of the grid (UBSan: no shift of a negative cell)
      for (const double bad : {1e7, -1e7, std::nan(""), std::numeric_limits<double>::infinity()}) {
        q[t.joint[d]] = bad;
        EXPECT_FALSE(t.free_at(q.data())) << "axis " << d << " at " << bad;
      }
      q[t.joint[d]] = 0;
    }
}

bool same(const std::vector<spheres_table>& x, const std::vector<spheres_table>& y) {
  if (x.size() != y.size()) return false;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (x[i].pair != y[i].pair || x[i].dims != y[i].dims || x[i].joint[0] != y[i].joint[0] ||
        x[i].joint[1] != y[i].joint[1] || x[i].cells[0] != y[i].cells[0] || x[i].cells[1] != y[i].cells[1] ||
        x[i].bits != y[i].bits)
      return false;
  return true;
}

std::string read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

TEST(FreeTables, DiskCacheRoundTripsAndABadFileIsRebuilt) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("simpnet_free_tables_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::remove_all(dir);
  ASSERT_EQ(setenv("SIMPNET_CACHE_DIR", dir.c_str(), 1), 0);
  const Robot robot = Robot::ur5e();
  const Pairs p = checked_pairs(robot);
  const auto built = detail::load_or_build_free_tables(robot, p.a, p.b);
  const std::string path = detail::free_tables_path(robot, p.a, p.b);
  ASSERT_TRUE(std::filesystem::exists(path));
  const std::string good = read(path);
  EXPECT_TRUE(same(detail::load_or_build_free_tables(robot, p.a, p.b), built));  // from the file
  // One bit flipped in the body (the checksum no longer matches), a truncated file, a file
  // whose checksum matches an edited body: each is rebuilt to the same tables and rewritten.
  std::string flipped = good;
  flipped[flipped.find("\n", flipped.find("table ")) + 5] ^= 1;
  std::string edited = good.substr(0, good.rfind("checksum "));
  const auto header = edited.find("table ");
  edited.replace(edited.find(' ', header + 6) + 1, 1, "3");  // dims 3: no such grid
  edited += "checksum " + detail::hex64(detail::fnv1a64(edited)) + "\n";
  int n = 0;
  for (const std::string& bad : {flipped, good.substr(0, good.size() / 2), edited, std::string()}) {
    SCOPED_TRACE("bad file " + std::to_string(n++));
    write(path, bad);
    EXPECT_TRUE(same(detail::load_or_build_free_tables(robot, p.a, p.b), built));
    EXPECT_EQ(read(path), good);
  }
  // Another pair list is another file.
  Pairs fewer = p;
  fewer.a.pop_back(), fewer.b.pop_back();
  EXPECT_NE(detail::free_tables_path(robot, fewer.a, fewer.b), path);
  unsetenv("SIMPNET_CACHE_DIR");
  std::filesystem::remove_all(dir);
}


TEST(FreeTables, RunsAndMarginsMatchTheirCells) {
  // index_runs (free_tables() applies it): a one-joint table's runs are the certified cells on
  // either side without a gap; a two-joint table's margin r is the largest block of (2r+1)^2
  // certified cells around a cell, turning round both axes. Brute force over every cell.
  const Robot robot = Robot::ur5e();
  const Pairs p = checked_pairs(robot);
  const auto tables = detail::free_tables(robot, p.a, p.b);
  int checked1 = 0, checked2 = 0;
  for (const spheres_table& t : *tables) {
    if (t.dims == 1) {
      const int n = t.cells[0];
      ASSERT_EQ(static_cast<int>(t.ahead.size()), n);
      for (int c = 0; c < n; c += 7) {
        if (!t.bit(c)) continue;
        int up = 0, down = 0;
        while (up < n - 1 && t.bit((c + up + 1) % n)) ++up;
        while (down < n - 1 && t.bit(((c - down - 1) % n + n) % n)) ++down;
        EXPECT_EQ(t.ahead[c], up) << c;
        EXPECT_EQ(t.behind[c], down) << c;
        ++checked1;
      }
    } else if (t.dims == 2) {
      const int n0 = t.cells[0], n1 = t.cells[1];
      ASSERT_EQ(static_cast<int>(t.margin.size()), n0 * n1);
      const auto block_free = [&](int i, int j, int r) {
        for (int dj = -r; dj <= r; ++dj)
          for (int di = -r; di <= r; ++di)
            if (!t.bit(((i + di) % n0 + n0) % n0 + n0 * (((j + dj) % n1 + n1) % n1))) return false;
        return true;
      };
      for (int c = 0; c < n0 * n1; c += 97) {
        const int i = c % n0, j = c / n0, r = t.margin[c];
        if (!t.bit(c)) {
          EXPECT_EQ(r, 0);
          continue;
        }
        EXPECT_TRUE(block_free(i, j, r)) << c;
        if (r < 255) {
          EXPECT_FALSE(block_free(i, j, r + 1)) << c;
        }
        ++checked2;
      }
    }
  }
  EXPECT_GT(checked1, 100);
  EXPECT_GT(checked2, 100);
}

}  // namespace
}  // namespace simpnet
