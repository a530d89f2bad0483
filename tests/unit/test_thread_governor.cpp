// The run loop's thread governor (run/thread_governor.hpp), on made-up call times: it keeps the
// faster thread count, compares the other every probe period or at once when a call is much
// slower than the best seen, leaves short calls untimed, and never changes a 1-thread run.
#include <gtest/gtest.h>

#include "wetdem/run/thread_governor.hpp"

using namespace wetdem;

namespace {
// one call of 100 steps taking `ms_per_step` on the governor's count at time `now`
bool call(ThreadGovernor& g, double ms_per_step, double now) {
  return g.record(100, 100 * ms_per_step * 1e-3, now);
}
}  // namespace

TEST(ThreadGovernor, KeepsTwoThreadsWhileFasterAndFallsBackWhenACoreIsTaken) {
  ThreadGovernor g(2, 20.0, 20.0);
  EXPECT_EQ(g.threads(), 2);
  // a quiet machine: 2 threads 1.0 ms per step, 1 thread 1.9
  double t = 0.0;
  for (; t < 20.0; t += 1.0) EXPECT_FALSE(call(g, 1.0, t));
  EXPECT_FALSE(call(g, 1.0, t));  // the probe period is over: the next call compares
  EXPECT_EQ(g.threads(), 1);
  EXPECT_FALSE(call(g, 1.9, t + 0.1));  // slower: back to 2, nothing to report
  EXPECT_EQ(g.threads(), 2);
  // another process takes a core: 2 threads now 10 ms per step, more than twice the recent
  t = 25.0;
  EXPECT_FALSE(call(g, 10.0, t));
  EXPECT_EQ(g.threads(), 2) << "one slow call is not enough";
  EXPECT_FALSE(call(g, 10.0, t + 0.5));
  EXPECT_EQ(g.threads(), 1) << "two slow calls in a row compare at once";
  EXPECT_TRUE(call(g, 1.9, t + 1.0));
  EXPECT_EQ(g.threads(), 1);
  EXPECT_NE(g.why().find("now on 1 thread"), std::string::npos) << g.why();
  // it stays there until the next comparison, 20 s later
  for (t = 27.0; t < 46.0; t += 1.0) EXPECT_FALSE(call(g, 1.9, t));
  EXPECT_EQ(g.threads(), 1);
  EXPECT_FALSE(call(g, 1.9, 46.5));  // the comparison: one call on 2 threads
  EXPECT_EQ(g.threads(), 2);
  // the other process has gone: 2 threads are fast again, and stay
  EXPECT_TRUE(call(g, 1.0, 47.0));
  EXPECT_EQ(g.threads(), 2);
  EXPECT_NE(g.why().find("now on 2 threads"), std::string::npos) << g.why();
}

TEST(ThreadGovernor, ABusyCoreFromTheStartIsFoundAtTheFirstComparison) {
  // 2 threads slow from the first call (10 ms per step), 1 thread 1.9: the first comparison,
  // after 2 s, moves the run to 1 thread
  ThreadGovernor g(2, 20.0, 2.0);
  for (double t = 0.0; t < 2.0; t += 0.5) EXPECT_FALSE(call(g, 10.0, t));
  EXPECT_FALSE(call(g, 10.0, 2.0));
  EXPECT_EQ(g.threads(), 1);
  EXPECT_TRUE(call(g, 1.9, 2.2));
  EXPECT_EQ(g.threads(), 1);
}

TEST(ThreadGovernor, ASmallGainDoesNotSwitchAndShortCallsAreNotTimed) {
  ThreadGovernor g(2, 20.0, 20.0);
  EXPECT_FALSE(call(g, 1.0, 0.0));
  EXPECT_FALSE(call(g, 1.0, 21.0));
  EXPECT_EQ(g.threads(), 1);
  EXPECT_FALSE(call(g, 0.95, 21.1));  // 5 % faster on 1 thread: within the margin, back to 2
  EXPECT_EQ(g.threads(), 2);
  // a call of a few steps (the last before an output) says nothing, however slow
  EXPECT_FALSE(g.record(ThreadGovernor::min_steps - 1, 1.0, 22.0));
  EXPECT_EQ(g.threads(), 2);
}

TEST(ThreadGovernor, ARunWhoseStepsGrowCostlierSlowlyIsNotCompared) {
  // the drum's start: contacts and bridges form, and a step costs ever more (here 1.0 to 4.0
  // ms over 15 s): the recent average follows, no comparison before the period ends
  ThreadGovernor g(2, 20.0, 20.0);
  for (double t = 0.0; t < 15.0; t += 0.1) {
    EXPECT_FALSE(call(g, 1.0 + 3.0 * t / 15.0, t));
    ASSERT_EQ(g.threads(), 2) << "t = " << t;
  }
  EXPECT_EQ(g.comparisons(), 0u);
}

TEST(ThreadGovernor, AOneThreadRunStaysOnOneThread) {
  ThreadGovernor g(1, 20.0);
  for (double t = 0.0; t < 100.0; t += 5.0) EXPECT_FALSE(call(g, t < 50 ? 1.0 : 30.0, t));
  EXPECT_EQ(g.threads(), 1);
}
