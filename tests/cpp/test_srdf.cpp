// Self-collision pairs from a MoveIt SRDF, and the disk cache of the computed ones.
#include <gtest/gtest.h>

#include <simpnet/collision_checker.h>
#include <simpnet/robot.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>

#include "skip_cache.h"
#include "test_support.h"

namespace simpnet {
namespace {

using namespace simpnet::test;
using Pairs = std::vector<std::pair<int, int>>;

std::string urdf() { return test_data("urdf/ur5_robotiq.urdf"); }

/// An SRDF with `body` inside its <robot>.
std::string srdf_text(const std::string& body) {
  return "<?xml version=\"1.0\"?>\n<robot name=\"ur5_robotiq\">" + body + "</robot>";
}

std::string what(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Srdf, DisableCollisionsMapMergedLinksOntoTheirMovingLink) {
  const std::string path = std::string(SIMPNET_TEST_DATA_DIR) + "/urdf/ur5_robotiq.srdf";
  const Robot robot = Robot::from_urdf_string(urdf(), "", "", {}, "<string>", path);
  EXPECT_EQ(robot.self_collision_source(), "srdf");
  // links: 0 world (+ base_link, base), 1 shoulder ... 6 wrist_3 (+ ee_link, tool0, gripper).
  // (base, upper_arm) is (0, 2); (wrist_1, tool0) is (4, 6); the gripper base / wrist_2 pair is
  // (5, 6) again; the two finger tips ride on one link (nothing to skip).
  const Pairs expected = {{0, 1}, {0, 2}, {1, 2}, {2, 3}, {3, 4}, {3, 5}, {4, 5}, {4, 6}, {5, 6}};
  EXPECT_EQ(robot.self_collision_skip(), expected);
  // The same from the text, and from a file path via from_urdf.
  const Robot from_text = Robot::from_urdf_string(urdf(), "", "", {}, "<string>", test_data("urdf/ur5_robotiq.srdf"));
  EXPECT_EQ(from_text.self_collision_skip(), expected);
  const Robot from_file = Robot::from_urdf(std::string(SIMPNET_TEST_DATA_DIR) + "/urdf/ur5_robotiq.urdf",
                                           "", "", {}, path);
  EXPECT_EQ(from_file.self_collision_skip(), expected);
}

TEST(Srdf, EnableAndDefaultCollisions) {
  const std::string adjacent =
      "<disable_collisions link1='world' link2='shoulder_link'/>"
      "<disable_collisions link1='shoulder_link' link2='upper_arm_link'/>";
  const Robot a = Robot::from_urdf_string(
      urdf(), "", "", {}, "<string>",
      srdf_text(adjacent + "<enable_collisions link1='upper_arm_link' link2='shoulder_link'/>"));
  EXPECT_EQ(a.self_collision_skip(), (Pairs{{0, 1}}));
  // disable_default_collisions: every pair with the link (the gripper's tip: its wrist link).
  const Robot b = Robot::from_urdf_string(
      urdf(), "", "", {}, "<string>",
      srdf_text("<disable_default_collisions link='left_finger_tip'/>"
                "<enable_collisions link1='upper_arm_link' link2='tool0'/>"));
  EXPECT_EQ(b.self_collision_skip(), (Pairs{{0, 6}, {1, 6}, {3, 6}, {4, 6}, {5, 6}}));
}

TEST(Srdf, LinksAboveTheBaseAreIgnored) {
  // Loaded from base_link, "world" is not part of the robot: its pairs say nothing.
  const Robot robot = Robot::from_urdf_string(
      urdf(), "base_link", "", {}, "<string>",
      srdf_text("<disable_collisions link1='world' link2='upper_arm_link'/>"
                "<disable_collisions link1='base' link2='upper_arm_link'/>"));
  EXPECT_EQ(robot.self_collision_skip(), (Pairs{{0, 2}}));
}

TEST(Srdf, IsExactlyWhatItDisables) {
  // Strict, as MoveIt: a pair it does not disable is checked, adjacent ones included. With the
  // fixture's pairs, plus every pair with the gripper's link, states become valid that fold the
  // gripper onto the arm; none becomes invalid.
  std::string fixture = test_data("urdf/ur5_robotiq.srdf");
  const Robot strict = Robot::from_urdf_string(urdf(), "", "", {}, "<string>", fixture);
  fixture.insert(fixture.rfind("</robot>"), "<disable_default_collisions link='tool0'/>");
  const Robot loose = Robot::from_urdf_string(urdf(), "", "", {}, "<string>", fixture);
  const CollisionChecker strict_checker(strict, Scene()), loose_checker(loose, Scene());
  std::mt19937 rng(7);
  int only_loose = 0;
  for (int i = 0; i < 3000; ++i) {
    const Config q = random_config(rng, strict);
    const bool s = strict_checker.is_valid(q), l = loose_checker.is_valid(q);
    EXPECT_TRUE(l || !s) << "a pair more disabled made a state invalid";
    only_loose += l && !s;
  }
  EXPECT_GT(only_loose, 0) << "no sampled state folds the gripper onto the arm";
  // Nothing disabled: the adjacent links' shapes meet at their joints, every state collides.
  const Robot none = Robot::from_urdf_string(urdf(), "", "", {}, "<string>", srdf_text(""));
  EXPECT_TRUE(none.self_collision_skip().empty());
  EXPECT_FALSE(CollisionChecker(none, Scene()).is_valid(arm(0.0)));
  EXPECT_TRUE(strict_checker.is_valid(arm(0.0)));
}

TEST(Srdf, BadSrdfIsRefusedNamingIt) {
  auto load = [](const std::string& srdf) {
    return what([&] { Robot::from_urdf_string(urdf(), "", "", {}, "<string>", srdf); });
  };
  EXPECT_NE(load(srdf_text("<disable_collisions link1='wrist_1_link' link2='no_such_link'/>"))
                .find("'no_such_link'"),
            std::string::npos);
  EXPECT_NE(load(srdf_text("<disable_collisions link1='wrist_1_link'/>")).find("'link2'"),
            std::string::npos);
  EXPECT_NE(load("<robot><disable_collisions").find("srdf"), std::string::npos);
  EXPECT_NE(load("<launch/>").find("<robot>"), std::string::npos);
  EXPECT_THROW(Robot::from_urdf_string(urdf(), "", "", {}, "<string>", srdf_text("<x link1='a'")),
               std::invalid_argument);
  EXPECT_THROW(Robot::from_urdf_string(urdf(), "", "", {}, "<string>", "/no/such/file.srdf"),
               FileNotFoundError);
}

// --- the disk cache of computed pairs -------------------------------------------------------

class SkipCache : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("simpnet_skip_cache_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
  const std::vector<std::string> names_ = {"base", "a", "b", "c"};
  const Pairs pairs_ = {{0, 1}, {0, 3}, {2, 3}};
};

TEST_F(SkipCache, RoundTripAndAtomicFile) {
  ASSERT_TRUE(detail::store_skip_cache(dir_.string(), 42, names_, pairs_));
  EXPECT_EQ(detail::load_skip_cache(dir_.string(), 42, names_), pairs_);
  // One file, no temporary left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) {
    ++files;
    EXPECT_EQ(e.path().string(), detail::skip_cache_path(dir_.string(), 42));
  }
  EXPECT_EQ(files, 1);
  // Another key or other link names: not this file's pairs.
  EXPECT_FALSE(detail::load_skip_cache(dir_.string(), 43, names_));
  EXPECT_FALSE(detail::load_skip_cache(dir_.string(), 42, {"base", "a", "b", "d"}));
  EXPECT_FALSE(detail::load_skip_cache(dir_.string(), 42, {"base", "a", "b"}));
}

TEST_F(SkipCache, CorruptFilesAreNotTrusted) {
  ASSERT_TRUE(detail::store_skip_cache(dir_.string(), 7, names_, pairs_));
  const std::string path = detail::skip_cache_path(dir_.string(), 7);
  std::string good;
  {
    std::ifstream in(path);
    std::ostringstream ss;
    ss << in.rdbuf();
    good = ss.str();
  }
  auto write = [&](const std::string& text) { std::ofstream(path, std::ios::trunc) << text; };
  const auto at = good.find("2 3\n");
  ASSERT_NE(at, std::string::npos);
  std::string edited = good;
  edited[at] = '1';  // "1 3": a valid-looking pair, but the checksum no longer matches
  for (const std::string& bad : {std::string(), good.substr(0, good.size() / 2), edited,
                                 std::string("garbage\n"), good + "extra\n"}) {
    write(bad);
    EXPECT_FALSE(detail::load_skip_cache(dir_.string(), 7, names_)) << bad;
  }
  write(good);
  EXPECT_EQ(detail::load_skip_cache(dir_.string(), 7, names_), pairs_);
}

TEST_F(SkipCache, FolderIsBounded) {
  for (std::uint64_t key = 0; key < detail::kMaxSkipCacheEntries + 5; ++key)
    ASSERT_TRUE(detail::store_skip_cache(dir_.string(), key, names_, pairs_));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, detail::kMaxSkipCacheEntries);
  // The newest entry is kept.
  EXPECT_TRUE(detail::load_skip_cache(dir_.string(), detail::kMaxSkipCacheEntries + 4, names_));
}

TEST_F(SkipCache, UnwritableFolderIsNotAnError) {
  std::filesystem::create_directories(dir_);
  std::ofstream(dir_ / "file") << "x";
  EXPECT_FALSE(detail::store_skip_cache((dir_ / "file").string(), 1, names_, pairs_));
  EXPECT_FALSE(detail::store_skip_cache("", 1, names_, pairs_));
}

TEST_F(SkipCache, RobotLoadsWriteThenReadTheCache) {
  // A URDF no other test loads (the in-process robot cache would answer first).
  std::string xml = seven_dof_urdf();
  xml.insert(xml.find("<robot"), "<!-- " + dir_.string() + " -->\n");
  ASSERT_EQ(setenv("SIMPNET_CACHE_DIR", dir_.c_str(), 1), 0);
  const Robot computed = Robot::from_urdf_string(xml);
  EXPECT_EQ(computed.self_collision_source(), "computed");
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1);
  // Other sampling options are another key: another file.
  const Robot other = Robot::from_urdf_string(xml, "", "", {500, 1});
  EXPECT_EQ(other.self_collision_source(), "computed");
  files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 2);
  unsetenv("SIMPNET_CACHE_DIR");
}

}  // namespace
}  // namespace simpnet
