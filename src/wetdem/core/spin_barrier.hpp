// SpinBarrier: a barrier for the threads of one OpenMP parallel region that waits by spinning.
// libgomp's `#pragma omp barrier` wakes its waiters with a futex system call, and a system call
// costs about 1 us on the AMD machine (a virtual machine): measured there, 2 threads, an omp
// barrier took 3,100-3,300 TSC cycles (1.5 us) and this one 450 (0.2 us). A step of
// System::team_steps meets two, and two more for each group of bridge events that thread 0
// applies alone (0.3 a step in the flowing drum). A waiter that has spun for long (its partner
// was preempted: another process shares the cores, or there are more threads than cores) sleeps
// until it is woken (std::atomic wait / notify: a futex on Linux). It used to yield its core
// instead, and a yield hands the core to whatever else is runnable there for a whole time slice:
// a test of 600 two-thread steps took 145 s beside two busy processes, against 0.9 s alone.
// The one who releases the waiters calls notify_all, which costs no system call while nobody
// sleeps.
#pragma once

#include <atomic>
#include <cstdint>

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
    for (unsigned spins = 0; generation_.load(std::memory_order_acquire) == generation; ++spins) {
      if (spins < spins_before_sleep)
        pause();
      else
        generation_.wait(generation, std::memory_order_acquire);
    }
  }

  static constexpr unsigned spins_before_sleep = 1u << 12;  // (a pause: about 20 ns here)
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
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
  // (waits by spinning, then sleeping, as SpinBarrier::wait)
  void wait_for(std::uint64_t value) const {
    for (unsigned spins = 0;; ++spins) {
      const std::uint64_t now = value_.load(std::memory_order_acquire);
      if (now == value) return;
      if (spins < SpinBarrier::spins_before_sleep)
        SpinBarrier::pause();
      else
        value_.wait(now, std::memory_order_acquire);
    }
  }

 private:
  std::atomic<std::uint64_t> value_{0};
};

}  // namespace wetdem
