#pragma once
// Private: the order in which a batching backend's motion check tests the states of a window
// (CollisionChecker's range_valid): which undecided states go into the next batch.
#include <cstdint>

namespace simpnet::detail {

/// Most states one batch of the schedule takes.
inline constexpr int kMaxBatchLanes = 64;
/// Most states of one window (CollisionChecker's windows have 65,536 at most).
inline constexpr int kMaxScheduleStates = 1 << 24;

/// The next batch of a window of states 0..last whose decided states (tested, or covered by a
/// certificate) are the set bits of `decided` (bit k of word k / 64). Each of the (at most
/// `lanes`) longest runs of undecided states gets a state at its middle; the lanes left over go,
/// one at a time, to the run whose parts are then longest, which is split in equal parts. So a
/// batch is full while `lanes` states are open, and a run no longer than the lanes it gets is
/// taken whole. Writes the states into `states` and, per state, the length of the part of its run
/// it stands for into `part` (a certificate of half that, plus one state, covers the part);
/// returns how many (0: every state is decided). `lanes`: 1..kMaxBatchLanes; `last` below
/// kMaxScheduleStates. No allocation.
int next_batch(const std::uint64_t* decided, int last, int lanes, int* states, double* part);

}  // namespace simpnet::detail
