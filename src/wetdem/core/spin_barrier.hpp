// SpinBarrier: a barrier for the threads of one OpenMP parallel region that waits by spinning.
// libgomp's `#pragma omp barrier` wakes its waiters with a futex system call, and a system call
// costs about 1 us on the AMD machine (a virtual machine): measured there, 2 threads, an omp
// barrier took 3,100-3,300 TSC cycles (1.5 us) and this one 450 (0.2 us). A step of
// System::team_steps meets two, and two more for each group of bridge events that thread 0
// applies alone (0.3 a step in the flowing drum).
// A waiter that has spun for long (its partner was preempted: another process shares the cores,
// or there are more threads than cores) yields its core while yields return at once (nothing
// else waits for that core: the waiter stays awake and sees the release at once), and sleeps
// until it is woken (std::atomic wait / notify: a futex on Linux) from the first yield that took
// longer (another process runs there, and a yield would hand it the core for a whole time slice
// at every wait: a test of 600 two-thread steps took 145 s beside two busy processes that way,
// against 0.9 s alone). Sleeping only, the waiter on a free core paid a wake-up at every barrier
// (docs/performance.md, "the threads of a step"). The one who releases the waiters calls
// notify_all, which costs no system call while nobody sleeps.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>

namespace wetdem {

class SpinBarrier {
 public:
  SpinBarrier() = default;
  // A barrier is in use only inside a parallel region: a copy (of an object that holds one)
  // starts unused.
  SpinBarrier(const SpinBarrier&) : SpinBarrier() {}
  SpinBarrier& operator=(const SpinBarrier&) { return *this; }
  // Returns when all `threads` threads of the region have called it (each passes the same
  // count: omp_get_num_threads()). The writes of every thread before the call are seen by every
  // thread after it.
  void wait(int threads) {
    if (threads <= 1) return;
    const unsigned generation = generation_.load(std::memory_order_acquire);
    if (arrived_.fetch_add(1, std::memory_order_acq_rel) + 1 == threads) {
      arrived_.store(0, std::memory_order_relaxed);  // (before the release below)
      generation_.store(generation + 1, std::memory_order_release);
      generation_.notify_all();
      return;
    }
    Waiter waiter;
    while (generation_.load(std::memory_order_acquire) == generation)
      if (waiter.should_sleep()) generation_.wait(generation, std::memory_order_acquire);
  }

  // One wait's way of waiting: spins first, then yields while they return at once, then sleeps.
  class Waiter {
   public:
    // Called once per look at the awaited value; true: sleep until woken now.
    bool should_sleep() {
      if (spins_ < spins_before_yield) {
        ++spins_;
        pause();
        return false;
      }
      if (sleeping_) return true;
      const auto before = std::chrono::steady_clock::now();
      std::this_thread::yield();
      sleeping_ = std::chrono::steady_clock::now() - before > slow_yield;
      return false;
    }

   private:
    unsigned spins_ = 0;
    bool sleeping_ = false;
  };

  static constexpr unsigned spins_before_yield = 1u << 12;  // (a pause: about 20 ns here)
  // a yield that returns at once takes a system call (about 1 us here); one that handed the core
  // to another thread, a time slice (milliseconds)
  static constexpr std::chrono::microseconds slow_yield{50};
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#elif defined(__aarch64__)
    __asm__ __volatile__("yield");
#endif
  }

 private:
  alignas(64) std::atomic<int> arrived_{0};
  alignas(64) std::atomic<unsigned> generation_{0};
};

// SpinFlag: one thread says "done with pass `value`" (signal), others wait for it by spinning
// (wait_for). The writes of the signalling thread before signal() are seen by a waiter after
// wait_for(). A copy starts unsignalled.
class alignas(64) SpinFlag {
 public:
  SpinFlag() = default;
  SpinFlag(const SpinFlag&) : SpinFlag() {}
  SpinFlag& operator=(const SpinFlag&) { return *this; }
  void signal(std::uint64_t value) {
    value_.store(value, std::memory_order_release);
    value_.notify_all();
  }
  // (waits by spinning, yielding, then sleeping, as SpinBarrier::wait)
  void wait_for(std::uint64_t value) const {
    SpinBarrier::Waiter waiter;
    for (;;) {
      const std::uint64_t now = value_.load(std::memory_order_acquire);
      if (now == value) return;
      if (waiter.should_sleep()) value_.wait(now, std::memory_order_acquire);
    }
  }

 private:
  std::atomic<std::uint64_t> value_{0};
};

}  // namespace wetdem
