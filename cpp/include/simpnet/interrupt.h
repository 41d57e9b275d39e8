#pragma once
// Cooperative stopping of long calls: the deadline of the plan call in progress and the
// caller's interrupt check (Python: a pending Ctrl-C), both per thread, polled inside the long
// loops (planner iterations, the states of a motion check) so neither waits for a loop to end.
#include <chrono>
#include <functional>
#include <stdexcept>

namespace simpnet {

class Deadline;

/// Ends a whole plan call rather than report an outcome: the caller was interrupted (an
/// InterruptScope fired, or the Python sampler saw KeyboardInterrupt, SystemExit or another
/// BaseException that is not an Exception, so Ctrl-C is never swallowed as "failed"). Planners
/// release what they hold and let it propagate.
class PlanInterrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Throws PlanInterrupted when interrupt_requested().
void throw_if_interrupted();

/// Installs `check` as the calling thread's interrupt check for the scope's life (scopes nest:
/// the inner one is asked first). The check runs at most every kInterruptPollSeconds; when it
/// returns true the scope is `fired()` and stays so. The Python bindings install one around
/// every call that may run long; C++ apps may install their own.
class InterruptScope {
 public:
  explicit InterruptScope(std::function<bool()> check);
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  bool fired() const { return fired_; }

 private:
  friend bool interrupt_requested();
  std::function<bool()> check_;
  InterruptScope* previous_;
  bool fired_ = false;
  std::chrono::steady_clock::time_point next_poll_;
};

/// Seconds between two runs of an interrupt check.
constexpr double kInterruptPollSeconds = 0.05;

/// True when an InterruptScope of this thread has fired (polling the innermost one when due).
bool interrupt_requested();

/// Makes `deadline` the calling thread's current plan deadline for the scope's life (PlanCall
/// does this), so motion checks inside the plan stop when it expires.
class DeadlineScope {
 public:
  /// nullptr: no deadline inside the scope (work that must finish, e.g. a final validation).
  explicit DeadlineScope(const Deadline* deadline);
  ~DeadlineScope();
  DeadlineScope(const DeadlineScope&) = delete;
  DeadlineScope& operator=(const DeadlineScope&) = delete;

 private:
  const Deadline* previous_;
};

/// States (or batches of states) a motion loop tests between two polls of stop_requested().
constexpr int kStopPollStates = 64;

/// True when the current plan's deadline has passed or an interrupt was requested: long loops
/// stop then. A motion check that stops this way reports the motion as not valid (never a false
/// "valid"), and the planner ends with Timeout or throws PlanInterrupted.
bool stop_requested();

}  // namespace simpnet
