#include "motion_schedule.h"

#include <algorithm>
#include <stdexcept>

namespace simpnet::detail {

int next_batch(const std::uint64_t* decided, int last, int lanes, int* states, double* part) {
  if (lanes < 1 || lanes > kMaxBatchLanes) throw std::invalid_argument("lanes: expected 1..64");
  // (2 j + 1) * length below stays under 2^31 (32-bit division: a 64-bit one costs twice as long).
  if (last < -1 || last >= kMaxScheduleStates) throw std::invalid_argument("last: expected -1..2^24 - 1");
  int count = 0, starts[kMaxBatchLanes], lengths[kMaxBatchLanes];
  int k = 0;
  while (k <= last) {
    // Skip decided states a word at a time.
    const std::uint64_t open = ~decided[static_cast<unsigned>(k) >> 6] >> (k & 63);
    if (open == 0) {
      k = (k | 63) + 1;
      continue;
    }
    k += __builtin_ctzll(open);
    if (k > last) break;
    int end = k;  // one past the run
    for (;;) {
      const std::uint64_t done = decided[static_cast<unsigned>(end) >> 6] >> (end & 63);
      if (done != 0) {
        end += __builtin_ctzll(done);
        break;
      }
      end = (end | 63) + 1;
      if (end > last) break;
    }
    end = std::min(end, last + 1);
    const int length = end - k;
    // Keep the `lanes` longest runs: replace the shortest kept when this one is longer.
    int slot = count < lanes ? count++ : -1;
    if (slot < 0) {
      int shortest = 0;
      for (int i = 1; i < count; ++i)
        if (lengths[i] < lengths[shortest]) shortest = i;
      if (lengths[shortest] < length) slot = shortest;
    }
    if (slot >= 0) {
      starts[slot] = k;
      lengths[slot] = length;
    }
    k = end;
  }
  int picks[kMaxBatchLanes];
  std::fill(picks, picks + count, 1);
  for (int spare = lanes - count; spare > 0; --spare) {
    int best = -1;  // the run with the longest parts that has a state left to give
    for (int r = 0; r < count; ++r)
      if (picks[r] < lengths[r] && (best < 0 || lengths[r] * picks[best] > lengths[best] * picks[r])) best = r;
    if (best < 0) break;  // every open state is in the batch
    ++picks[best];
  }
  int out = 0;
  for (int r = 0; r < count; ++r)
    for (int j = 0; j < picks[r]; ++j) {
      // The middle of part j of the run's picks[r] equal parts.
      states[out] = starts[r] + (2 * j + 1) * lengths[r] / (2 * picks[r]);
      part[out++] = static_cast<double>(lengths[r]) / picks[r];
    }
  return out;
}

}  // namespace simpnet::detail
