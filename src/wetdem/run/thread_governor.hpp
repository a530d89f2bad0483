// ThreadGovernor: the thread count of a run's next steps, chosen from their measured times.
//
// The threads of a step meet at spinning barriers (core/spin_barrier.hpp) several times a step.
// When another busy process shares a core with one of them, that thread runs only in the time
// slices the scheduler leaves it (milliseconds each), and every barrier waits for it: a 2-thread
// run of the default drum took ten times as long as a 1-thread run on the free core. Since a run
// gives the same bits on any thread count (docs/architecture.md), the run loop may change the
// count between any two calls of System::advance_many. The governor times each call's steps per
// step on the count it ran, and now and then runs one call on the other count (one thread, or the
// run's full count) to compare: the next calls take the faster, with a margin so that noise does
// not flip it. Two calls in a row that take much longer than the recent ones on that count ask
// for a comparison at once. Calls of few steps (the last before an output) are not timed.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include <fmt/format.h>

namespace wetdem {

class ThreadGovernor {
 public:
  // most: the run's thread count (the most it may use); probe_every: seconds between
  // comparisons, the first after first_probe (a process that was busy before the run started
  // slows it from its first step: no call is "suddenly" slower then)
  explicit ThreadGovernor(int most, double probe_every = 20.0, double first_probe = 2.0)
      : most_(most < 1 ? 1 : most),
        current_(most_),
        settled_(most_),
        probe_every_(probe_every),
        next_probe_(first_probe < probe_every ? first_probe : probe_every) {}

  int threads() const { return current_; }

  // A call of `steps` steps took `seconds` on threads(); `now`: seconds since the run started.
  // Returns true when threads() changed, with why() saying so.
  bool record(std::uint64_t steps, double seconds, double now) {
    if (most_ == 1) return false;
    calls_[slot(current_)] += 1;
    if (steps < min_steps) return false;
    const double per_step = seconds / static_cast<double>(steps);
    const int k = slot(current_);
    last_[k] = per_step;
    if (probing_) {  // the comparison call ran on the other count: keep the faster
      probing_ = false;
      next_probe_ = now + probe_every_;
      const int other = slot(probe_from_);
      const bool better = per_step < margin * last_[other];
      if (!better) current_ = probe_from_;
      if (better && current_ != settled_) {
        why_ = fmt::format(
            "now on {} thread{}: {:.3g} ms per step on {}, {:.3g} ms on {}{}", current_,
            current_ == 1 ? "" : "s", 1e3 * per_step, current_, 1e3 * last_[other], probe_from_,
            current_ == 1 ? " (another process shares the cores; the same bits either way)" : "");
        settled_ = current_;
        return true;
      }
      return false;
    }
    // two calls in a row much slower than the recent ones on this count (an average that follows
    // the run's own changes of cost): someone else took a core; compare now
    const bool slow = std::isfinite(recent_[k]) && per_step > slowdown * recent_[k];
    slow_calls_ = slow ? slow_calls_ + 1 : 0;
    recent_[k] =
        std::isfinite(recent_[k]) ? (1.0 - follow) * recent_[k] + follow * per_step : per_step;
    if (now >= next_probe_ || slow_calls_ >= 2) {
      slow_calls_ = 0;
      ++comparisons_;
      probing_ = true;
      probe_from_ = current_;
      current_ = current_ == 1 ? most_ : 1;
    }
    return false;
  }

  const std::string& why() const { return why_; }
  // calls on one thread and on the full count, and comparisons made
  std::uint64_t calls(int threads) const { return calls_[slot(threads)]; }
  std::uint64_t comparisons() const { return comparisons_; }

  static constexpr std::uint64_t min_steps = 20;  // calls of fewer steps are not timed
  static constexpr double margin = 0.9;           // switch only for 10 % less time per step
  static constexpr double slowdown = 2.0;         // a call this much slower than the recent ones
  static constexpr double follow = 0.2;           // weight of a call in the recent average

 private:
  int slot(int threads) const { return threads == 1 ? 0 : 1; }
  int most_, current_, settled_, probe_from_ = 0;
  double probe_every_, next_probe_;
  bool probing_ = false;
  double last_[2] = {NAN, NAN}, recent_[2] = {NAN, NAN};  // seconds per step: 1 thread, most
  int slow_calls_ = 0;
  std::string why_;
  std::uint64_t calls_[2] = {0, 0}, comparisons_ = 0;
};

}  // namespace wetdem
