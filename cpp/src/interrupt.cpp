#include "simpnet/interrupt.h"

#include <chrono>

#include "simpnet/plan_result.h"

namespace simpnet {
namespace {
thread_local InterruptScope* current_scope = nullptr;
thread_local const Deadline* current_deadline = nullptr;
}  // namespace

InterruptScope::InterruptScope(std::function<bool()> check)
    : check_(std::move(check)), previous_(current_scope), next_poll_(std::chrono::steady_clock::now()) {
  current_scope = this;
}

InterruptScope::~InterruptScope() { current_scope = previous_; }

bool interrupt_requested() {
  for (InterruptScope* scope = current_scope; scope; scope = scope->previous_) {
    if (scope->fired_) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now < scope->next_poll_) continue;
    scope->next_poll_ = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                  std::chrono::duration<double>(kInterruptPollSeconds));
    if (scope->check_ && scope->check_()) return scope->fired_ = true;
  }
  return false;
}

DeadlineScope::DeadlineScope(const Deadline* deadline) : previous_(current_deadline) {
  current_deadline = deadline;
}

void throw_if_interrupted() {
  if (interrupt_requested()) throw PlanInterrupted("interrupted");
}

DeadlineScope::~DeadlineScope() { current_deadline = previous_; }

bool stop_requested() {
  return (current_deadline && current_deadline->expired()) || interrupt_requested();
}

}  // namespace simpnet
