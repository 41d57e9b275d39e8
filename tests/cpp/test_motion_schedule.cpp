// The motion check's schedule (detail::next_batch): which undecided states of a window the next
// batch tests. A batch is full while enough states are open, a run short enough is taken whole,
// the longest runs come first, and no state is picked twice or picked when decided.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <vector>

#include "motion_schedule.h"

namespace simpnet::detail {
namespace {

/// A window of states 0..last, `decided` the decided ones.
struct Window {
  int last;
  std::vector<std::uint64_t> bits;
  Window(int last, const std::vector<int>& decided) : last(last), bits(last / 64 + 1, 0) {
    for (int k : decided) bits[k / 64] |= std::uint64_t{1} << (k % 64);
  }
  bool is_decided(int k) const { return bits[k / 64] >> (k % 64) & 1u; }
  /// The next batch's states (sorted) and their parts.
  std::pair<std::vector<int>, std::vector<double>> next(int lanes) const {
    int states[kMaxBatchLanes];
    double part[kMaxBatchLanes];
    const int count = next_batch(bits.data(), last, lanes, states, part);
    std::vector<std::pair<int, double>> picked;
    for (int i = 0; i < count; ++i) picked.emplace_back(states[i], part[i]);
    std::sort(picked.begin(), picked.end());
    std::pair<std::vector<int>, std::vector<double>> out;
    for (const auto& [k, p] : picked) out.first.push_back(k), out.second.push_back(p);
    return out;
  }
};

TEST(MotionSchedule, AFewOpenStatesAreTestedInOneBatch) {
  // 0..100 decided but for a run of five (40..44) and two single states: seven open, eight lanes.
  std::vector<int> decided;
  for (int k = 0; k <= 100; ++k)
    if (!(k >= 40 && k <= 44) && k != 7 && k != 93) decided.push_back(k);
  const auto [states, parts] = Window(100, decided).next(8);
  EXPECT_EQ(states, (std::vector<int>{7, 40, 41, 42, 43, 44, 93}));
  for (double p : parts) EXPECT_EQ(p, 1.0);
}

TEST(MotionSchedule, OneLongRunIsSplitInEqualPartsAcrossTheLanes) {
  // Only the ends decided: the 99 interior states are one run, split in 8 parts.
  const auto [states, parts] = Window(100, {0, 100}).next(8);
  ASSERT_EQ(states.size(), 8u);
  EXPECT_EQ(states.front(), 1 + 99 / 16);  // the middle of the first eighth
  for (std::size_t i = 1; i < states.size(); ++i) {
    const int gap = states[i] - states[i - 1];
    EXPECT_TRUE(gap == 12 || gap == 13) << gap;  // 99 / 8 states apart
  }
  for (double p : parts) EXPECT_DOUBLE_EQ(p, 99.0 / 8);
}

TEST(MotionSchedule, SpareLanesGoToTheRunWithTheLongestParts) {
  // Runs of 30 (1..30), 10 (41..50) and 1 (60) states: a lane each, then the five spare ones one
  // at a time to the run whose parts are longest (ties to the earlier run): parts 30 -> 15 -> 10
  // -> 7.5 of the first, 10 -> 5 of the second, 7.5 -> 6 of the first. So 5, 2 and 1 lanes.
  std::vector<int> decided;
  for (int k = 0; k <= 70; ++k)
    if (!((k >= 1 && k <= 30) || (k >= 41 && k <= 50) || k == 60)) decided.push_back(k);
  const auto [states, parts] = Window(70, decided).next(8);
  EXPECT_EQ(states, (std::vector<int>{4, 10, 16, 22, 28, 43, 48, 60}));
  EXPECT_EQ(parts, (std::vector<double>{6, 6, 6, 6, 6, 5, 5, 1}));
}

TEST(MotionSchedule, MoreRunsThanLanesTakesTheMiddlesOfTheLongest) {
  // Ten runs, lengths 1..10, separated by decided states; 4 lanes: the middles of 7, 8, 9, 10.
  std::vector<int> decided;
  std::vector<std::pair<int, int>> runs;  // first, length
  int k = 0;
  decided.push_back(k++);
  for (int length = 1; length <= 10; ++length) {
    runs.emplace_back(k, length);
    k += length;
    decided.push_back(k++);
  }
  const Window w(k - 1, decided);
  const auto [states, parts] = w.next(4);
  std::vector<int> expected;
  for (const auto& [first, length] : runs)
    if (length >= 7) expected.push_back(first + length / 2);
  EXPECT_EQ(states, expected);
  EXPECT_EQ(parts, (std::vector<double>{7, 8, 9, 10}));
}

TEST(MotionSchedule, PicksOnlyOpenStatesEachOnceAndStopsWhenAllAreDecided) {
  // Random windows, some longer than one 64-bit word: every pick is open and distinct, and the
  // batch is full when enough states are open.
  std::uint64_t seed = 12345;
  const auto next = [&seed] { return (seed = seed * 6364136223846793005ULL + 1442695040888963407ULL) >> 33; };
  for (int trial = 0; trial < 500; ++trial) {
    const int last = static_cast<int>(next() % 300);
    std::vector<int> decided;
    int open = 0;
    for (int s = 0; s <= last; ++s)
      if (next() % 4 != 0) decided.push_back(s);
      else ++open;
    const Window w(last, decided);
    const int lanes = 1 + static_cast<int>(next() % 16);
    const auto [states, parts] = w.next(lanes);
    EXPECT_EQ(static_cast<int>(states.size()), std::min(open, lanes));
    EXPECT_EQ(std::set<int>(states.begin(), states.end()).size(), states.size());
    for (int s : states) {
      EXPECT_GE(s, 0);
      EXPECT_LE(s, last);
      EXPECT_FALSE(w.is_decided(s)) << s;
    }
  }
  std::vector<int> all(130);
  for (int s = 0; s < 130; ++s) all[s] = s;
  EXPECT_TRUE(Window(129, all).next(8).first.empty());
}

TEST(MotionSchedule, RefusesALaneCountOrAWindowOutsideItsRange) {
  const Window w(10, {});
  int states[kMaxBatchLanes];
  double part[kMaxBatchLanes];
  EXPECT_THROW(next_batch(w.bits.data(), 10, 0, states, part), std::invalid_argument);
  EXPECT_THROW(next_batch(w.bits.data(), 10, kMaxBatchLanes + 1, states, part), std::invalid_argument);
  EXPECT_THROW(next_batch(w.bits.data(), kMaxScheduleStates, 8, states, part), std::invalid_argument);
}

}  // namespace
}  // namespace simpnet::detail
