// A deadline as a value (the run's cut-off, planner.cutoff_s): what the MCTS's iteration loop and
// the MuJoCo plant's waits check, so that a run ends when it passes however long a step is.
#pragma once

#include <algorithm>
#include <chrono>
#include <stdexcept>

namespace knuckle {

// When a search must end whatever its budget: a point on the steady clock, or none (the default).
// A termination condition passed by value, as OMPL's PlannerTerminationCondition is: the search
// reads the clock every 16 iterations, as it does for its time budget, so it ends within 16
// iterations (a fraction of a millisecond) of the deadline. A search the deadline ended is cut off
// (mcts.h SearchStats::cut_off): what it chose depends on the machine's speed, so a caller whose results
// must not (the same seed, the same plan) ends its run there instead of acting on it.
class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  Deadline() = default;
  static Deadline at(Clock::time_point t) {
    Deadline d;
    d.at_ = t;
    return d;
  }
  // `seconds` after `from`; none if that is beyond what the clock can hold (or not a number).
  static Deadline after(double seconds, Clock::time_point from = Clock::now()) {
    constexpr double kForever_s = 1e9;  // some 30 years: no run waits for it
    if (!(seconds < kForever_s)) return {};
    return at(from + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(std::max(seconds, -kForever_s))));
  }
  bool none() const { return at_ == Clock::time_point::max(); }
  bool passed() const { return !none() && Clock::now() >= at_; }
  Clock::time_point time() const { return at_; }
  // The earlier of two deadlines.
  Deadline min(const Deadline& o) const { return o.at_ < at_ ? o : *this; }

 private:
  Clock::time_point at_ = Clock::time_point::max();
};

// Thrown by what cannot return early (the plant's simulation of one step) when its deadline passes;
// the loop that set the deadline ends its run as cut off.
class DeadlinePassed : public std::runtime_error {
 public:
  DeadlinePassed() : std::runtime_error("the deadline passed") {}
};

}  // namespace knuckle
