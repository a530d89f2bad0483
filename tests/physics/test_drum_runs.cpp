// Long runs of wet drums: the tests here cost most of the suite's time.
//  * Liquid conservation (SPEC.md section 3 "Conservation"): sum V_f + sum V_b stays at its
//    initial value to 1e-12 relative at every output (0.01 s) and every 100 steps in between,
//    over 0.25 s (0.12 s under the sanitizers) of a wet drum whose rotation starts at 0.05 s:
//    the default liquid (beta = 0.6, C_D = 0.5), beta = 0.03 with C_D = 1, and beta = 2 with
//    C_D = 0. The drum is smaller than the thesis' (D = 50 mm, 1200 beads, same film per bead as
//    Table 1) to keep the suite's time down; the liquid model is the same. These runs use one
//    OpenMP thread: they test conservation, not threading, and on a loaded machine spinning OpenMP
//    threads made them 50x slower (see the determinism test for threads).
//  * Determinism: the same wet case run twice, and on 1, 2 and 3 OpenMP threads, gives bitwise
//    identical state (positions, velocities, spins, films, every contact record) after 3000 steps
//    of a wet drum bed that has fallen and started to settle (1500 beads, so that the loops run
//    in parallel: the engine runs loops under 1024 items on one thread); and after 1000 steps of
//    that bed with most bridges rupturing in one step between list rebuilds, where every thread
//    applies its own particles' bridge events.
// Expected values: exact invariants (no numbers from the code).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <functional>
#include <iostream>

#include "same_state.hpp"
#include "scene.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/core/simd.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

// Under the sanitizers (CI's second pass, some ten times slower) and in a cross build, whose tests
// run under emulation (scripts/check_arm64.sh: qemu-user, slower still), the long runs are
// shorter: the compared runs of the vector-target tests a fifth as long, the conservation runs
// 0.12 s instead of 0.25 s. The normal build runs them at full length.
#if defined(WETDEM_SANITIZED) || defined(WETDEM_EMULATED)
constexpr int length_divisor = 5;
constexpr double conservation_end = 0.12;        // [s]
constexpr std::size_t least_plate_entries = 40;  // (62 at 0.12 s)
#else
constexpr int length_divisor = 1;
constexpr double conservation_end = 0.25;  // [s]
constexpr std::size_t least_plate_entries = 100;
#endif

constexpr int small_drum_particles = 1200;
constexpr double small_drum_diameter = 0.05;  // [m], the bed fills about 40 %

Config small_wet_drum(int particles, const std::vector<std::string>& sets, double diameter = 0.05) {
  Config c;
  c.set(fmt::format("drum.diameter={}", diameter));
  c.set(fmt::format("particles.count={}", particles));
  // the film per bead of Table 1: 4 ml / 6112
  c.set(fmt::format("liquid.total_volume={:.17g}", 4e-6 * particles / 6112.0));
  for (const auto& s : sets) c.set(s);
  return c;
}

void check_conservation(const std::vector<std::string>& sets) {
  const auto start = std::chrono::steady_clock::now();
  struct OneThread {
    int before = omp_get_max_threads();
    OneThread() { omp_set_num_threads(1); }
    ~OneThread() { omp_set_num_threads(before); }
  } one_thread;
  std::vector<std::string> all = sets;
  all.push_back("drum.rotation_start=0.05");
  System s = build_system(small_wet_drum(small_drum_particles, all, small_drum_diameter));
  s.initialize();
  const double v0 = s.liquid_total();
  ASSERT_GT(v0, 0.0);
  const auto steps_per_output = static_cast<std::uint64_t>(std::llround(0.01 / s.model.dt));
  const auto end = static_cast<std::uint64_t>(std::llround(conservation_end / s.model.dt));
  double worst = 0.0;
  std::int64_t most_bridges = 0;
  // films only grow through ruptures (formation only draws on them): watch every bead's film
  std::vector<double> last_film(s.particles.size() + 1, INFINITY);
  bool film_rose = false;
  while (s.step < end) {
    s.advance();
    if (s.step % 100 == 0) {
      const double err = std::fabs(s.liquid_total() - v0) / v0;
      worst = std::max(worst, err);
      ASSERT_LE(err, 1e-12) << "liquid drifted at t = " << s.time << " s";
      for (std::size_t p = 0; p < s.particles.size(); ++p) {
        const std::uint32_t id = s.particles.id[p];
        if (id >= last_film.size()) last_film.resize(id + 1, INFINITY);
        film_rose = film_rose || s.particles.film_volume[p] > last_film[id];
        last_film[id] = s.particles.film_volume[p];
      }
    }
    if (s.step % steps_per_output == 0) {
      const Diagnostics d = s.diagnostics();
      ASSERT_LE(std::fabs(d.liquid_error), 1e-12) << "t = " << s.time;
      most_bridges = std::max(most_bridges, d.bridges);
    }
  }
  const Diagnostics d = s.diagnostics();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "[ drum run ] " << small_drum_particles << " beads, " << s.step << " steps, "
            << seconds << " s wall, worst liquid drift " << worst << ", bridges " << d.bridges
            << ", empty contacts " << d.empty_contacts << ", film " << d.film_volume / v0
            << " of the liquid\n";
  // the test means something: bridges formed, and liquid went back to films (ruptures)
  EXPECT_GT(most_bridges, small_drum_particles);
  EXPECT_GT(d.bridge_volume, 0.0);
  EXPECT_TRUE(film_rose)
      << "no rupture gave liquid back to a bead's film (checked every 100 steps)";
  // the drum turned from 0.05 s at 25 RPM
  EXPECT_NEAR(s.model.drum.angle(s.time), (conservation_end - 0.05) * 25 * 2 * pi / 60, 1e-9);
  // end plates (bridges = false) never hold liquid
  const std::size_t nw = s.model.walls.size();
  ASSERT_EQ(nw, 3u);
  std::size_t plate_entries = 0;
  for (std::size_t e = 0; e < s.wall_table.size(); ++e) {
    if (s.wall_table.wall[e] == 0) continue;
    ++plate_entries;
    ASSERT_EQ(s.wall_table.record[e].bridge_volume, 0.0);
    ASSERT_FALSE(s.wall_table.record[e].was_in_contact);
  }
  EXPECT_GT(plate_entries, least_plate_entries) << "few beads near the end plates: a weak test";
}

// The bed of a small wet drum after it has fallen and started to settle (t = 0.08 s).
const System& settling_bed() {
  static const System bed = [] {
    System s = build_system(small_wet_drum(1500, {"drum.rotation_start=0.0"}));
    s.initialize();
    while (s.time < 0.08) s.advance();
    return s;
  }();
  return bed;
}

// `steps` more steps of the settling bed on `threads` threads, with or without the vector kernels.
// fused: every step but the last takes the next step's first half kick and drift in its force
// pass (System::advance(true), as wetdem run does between outputs)
// many: the steps by System::advance_many, `many` at a time (the last call fewer): on more than
// one thread its runs of steps between list rebuilds share one parallel region
// block: particles per block of the force pass (any size gives the same bits)
System determinism_run(int threads, bool simd = true, bool fused = false, std::size_t block = 2048,
                       std::uint64_t many = 0, std::uint64_t steps = 3000) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  System s = settling_bed();
  s.use_simd = simd;
  s.force_block = block;
  s.bridge_parallel_from = 0;  // the bridge stage's events found by all threads, merged
  if (many > 0) {
    for (std::uint64_t done = 0; done < steps;) {
      const std::uint64_t count = std::min(many, steps - done);
      EXPECT_EQ(s.advance_many(count), count);
      EXPECT_FALSE(s.drifted()) << "after advance_many";
      done += count;
    }
  } else {
    for (std::uint64_t step = 0; step < steps; ++step) s.advance(fused && step + 1 < steps);
  }
  EXPECT_FALSE(s.drifted());
  omp_set_num_threads(before);
  return s;
}

}  // namespace

TEST(DrumRuns, LiquidConservedDefaultBetaAndDistribution) {
  check_conservation({});
}

TEST(DrumRuns, LiquidConservedSmallBetaFullDistribution) {
  check_conservation({"liquid.beta=0.03", "liquid.distribution_coefficient=1.0"});
}

TEST(DrumRuns, LiquidConservedLargeBetaNoDistribution) {
  check_conservation({"liquid.beta=2.0", "liquid.distribution_coefficient=0.0"});
}

TEST(DrumRuns, DeterministicRepeatAndThreadCounts) {
  const System one = determinism_run(1);
  const Diagnostics d = settling_bed().diagnostics();
  std::cout << "[ determinism ] at t = " << d.time << " s: contacts " << d.contacts << ", bridges "
            << d.bridges << ", empty contacts " << d.empty_contacts << ", pairs " << d.pairs
            << "\n";
  ASSERT_GT(d.contacts, 300) << "the bed has not started to settle: a weak test";
  ASSERT_GT(d.bridges, 1000);
  ASSERT_GT(d.pairs, 1024) << "the pair loop would run on one thread";
  EXPECT_GT(one.rebuilds, settling_bed().rebuilds) << "no list rebuild in the compared steps";
  expect_identical(one, determinism_run(1), "1 thread, run twice");
  expect_identical(one, determinism_run(2), "1 vs 2 threads");
  expect_identical(one, determinism_run(3), "1 vs 3 threads");
  expect_identical(one, determinism_run(1, true, true), "1 thread: single vs fused steps");
  expect_identical(one, determinism_run(3, true, true), "1 vs 3 threads with fused steps");
  expect_identical(one, determinism_run(2, true, true, 37), "1 vs 2 threads, blocks of 37");
  expect_identical(one, determinism_run(2, true, false, 2048, 3000),
                   "1 vs 2 threads, advance_many of all steps");
  expect_identical(one, determinism_run(3, true, false, 2048, 137),
                   "1 vs 3 threads, advance_many of 137 steps");
  expect_identical(one, determinism_run(2, false, false, 37, 1000),
                   "1 vs 2 threads, advance_many, portable kernel, blocks of 37");
}

// The bridge stage on several threads (System::team_steps): each thread applies the events
// whose data lie in its particles' range, thread 0 the others at their place in the order.
// Here every bridge of a settling bed (with a wall too) keeps 1e-12 of its liquid (S_c 1e-4 of
// its own), so that all bridges between bodies apart rupture in the same step, each sharing its
// liquid over the beads' other bridges, many of them where the threads' ranges meet; then the bed,
// every bead given a velocity of up to 2 m/s, is blown apart and its bridges rupture and form anew.
// The state must be that of one thread, to the bit.
TEST(DrumRuns, BridgeEventsOnThreadsMatchOneThread) {
  // (a fused step first: the runs below then start in team_steps, whose first pass finds the
  // ruptures)
  System burst = settling_bed();
  burst.advance(true);
  ASSERT_TRUE(burst.drifted());
  const auto& rad = burst.particles.radius;
  std::size_t apart = 0;
  for (std::size_t k = 0; k < burst.pairs.size(); ++k) {
    const double vb = burst.pairs.bridge_volume[k];
    if (vb <= 0.0) continue;
    burst.pairs.set_bridge_volume(
        k, 1e-12 * vb, burst.model.liquid.pair_law,
        bridge_pair_radius(rad[burst.pairs.first[k]], rad[burst.pairs.second[k]]));
    apart += burst.pairs.gap[k] > 0.0;
  }
  for (std::size_t w = 0; w < burst.wall_table.size(); ++w) {
    const ContactRecord& r = burst.wall_table.record[w];
    if (r.bridge_volume <= 0.0) continue;
    burst.wall_table.set_bridge_volume(w, 1e-12 * r.bridge_volume,
                                       burst.model.walls[burst.wall_table.wall[w]].bridge_law,
                                       2.0 * rad[burst.wall_table.particle[w]]);
  }
  for (std::size_t i = 0; i < burst.particles.size(); ++i) {
    // a velocity from the bead's id (splitmix64), components in [-2, 2) m/s
    std::uint64_t h = burst.particles.id[i] + 0x9E3779B97F4A7C15ull;
    auto next = [&h] {
      h += 0x9E3779B97F4A7C15ull;
      std::uint64_t z = h;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      return 2.0 * (static_cast<double>(z >> 11) / 4503599627370496.0 - 1.0);  // (2^52)
    };
    burst.particles.velocity[i] = {next(), next(), next()};
  }
  auto run = [&](int threads, std::uint64_t steps) {
    const int was = omp_get_max_threads();
    omp_set_num_threads(threads);
    System s = burst;
    s.bridge_parallel_from = 0;
    for (std::uint64_t done = 0; done < steps; done += 100)
      EXPECT_EQ(s.advance_many(std::min<std::uint64_t>(100, steps - done)),
                std::min<std::uint64_t>(100, steps - done));
    omp_set_num_threads(was);
    return s;
  };
  // (the flags of a pass: the events its bridge stage found)
  const System first = run(1, 1);
  ASSERT_EQ(first.rebuilds, burst.rebuilds) << "the pairs were renumbered: count them otherwise";
  std::size_t ruptures = 0;
  for (std::size_t k = 0; k < first.pairs.size(); ++k)
    ruptures += first.pairs.event[k] != 0 && burst.pairs.was_in_contact[k] != 0 &&
                burst.pairs.bridge_volume[k] > 0.0;
  std::cout << "[ burst ] " << apart << " bridges between beads apart, " << ruptures
            << " of them rupture in the first step\n";
  ASSERT_GT(ruptures, 300u) << "few bridges rupture at once: a weak test";
  const System one = run(1, 1000);
  expect_identical(one, run(2, 1000), "burst: 1 vs 2 threads");
  expect_identical(one, run(3, 1000), "burst: 1 vs 3 threads");
  expect_identical(one, run(4, 1000), "burst: 1 vs 4 threads");
}

// advance_many takes `count` steps, ends early after one unfused step when asked to stop, and
// passes a blow-up found inside its parallel region on as the RunError advance() throws.
TEST(DrumRuns, AdvanceManyStopsAndReportsBlowUps) {
  const int before = omp_get_max_threads();
  omp_set_num_threads(2);
  // (a fresh bed, falling: enough beads for the parallel region, and no settling to wait for)
  System s = build_system(small_wet_drum(1500, {"drum.rotation_start=0.0"}));
  s.initialize();
  volatile std::sig_atomic_t stop = 0;
  EXPECT_EQ(s.advance_many(250, &stop), 250u);
  EXPECT_FALSE(s.drifted());
  stop = 1;
  const std::uint64_t at = s.step;
  EXPECT_EQ(s.advance_many(250, &stop), 1u);
  EXPECT_EQ(s.step, at + 1);
  EXPECT_FALSE(s.drifted());
  // A bed at rest, apart, falls freely: after the kick of step k every bead moves at g k dt.
  // With simulation.max_speed at 5.5 g dt, step 6 is the first too fast (the team's fifth).
  System fall = build_system(small_wet_drum(1500, {"drum.rotation_start=0.0"}));
  fall.initialize();
  ASSERT_EQ(fall.diagnostics().contacts, 0) << "the beads must start apart";
  ASSERT_EQ(fall.diagnostics().max_speed, 0.0) << "the beads must start at rest";
  const double g = norm(fall.model.gravity);
  fall.model.max_speed = 5.5 * g * fall.model.dt;
  try {
    fall.advance_many(20);
    ADD_FAILURE() << "no blow-up reported";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("numeric blow-up"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(step 6)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(fall.step, 6u);
  omp_set_num_threads(before);
}

// The run loop may change the thread count between calls of advance_many (a run falls back to
// one thread while another process shares the cores, run/thread_governor.hpp): a run that
// switches between 1 and 2 threads every call ends in the state of one that never does.
TEST(DrumRuns, SwitchingTheThreadCountBetweenCallsKeepsTheBits) {
  const int before = omp_get_max_threads();
  System steady = settling_bed(), switching = settling_bed();
  omp_set_num_threads(2);
  for (int call = 0; call < 6; ++call) EXPECT_EQ(steady.advance_many(100), 100u);
  for (int call = 0; call < 6; ++call) {
    omp_set_num_threads(call % 3 == 1 ? 1 : 2);
    EXPECT_EQ(switching.advance_many(100), 100u);
  }
  omp_set_num_threads(before);
  expect_identical(switching, steady, "1 and 2 threads in turn vs 2 threads");
}

// A fused step (advance(true)) leaves the state between steps, but its records and films are
// those of the step: they must match the single steps' after every step, not only at the end
// (where a non-fused step would hide an event applied late, such as an empty contact formed a
// few steps after the pair touched).
TEST(DrumRuns, FusedStepsKeepRecordsAndFilmsOfEveryStep) {
  for (const bool simd : {true, false}) {
    System single = settling_bed(), fused = settling_bed();
    single.use_simd = fused.use_simd = simd;
    std::size_t events = 0;
    for (int step = 0; step < 600; ++step) {
      single.advance(false);
      fused.advance(step + 1 < 600);
      ASSERT_TRUE(single.pairs.first == fused.pairs.first &&
                  single.pairs.second == fused.pairs.second)
          << "step " << step << ": pair list";
      ASSERT_TRUE(same_records(single.pairs, fused.pairs))
          << "step " << step << (simd ? " (vector)" : " (portable)") << ": pair records";
      ASSERT_TRUE(same_records(single.wall_table.record, fused.wall_table.record))
          << "step " << step << ": wall records";
      ASSERT_TRUE(same_bits(single.particles.film_volume, fused.particles.film_volume))
          << "step " << step << ": films";
      for (const std::uint8_t e : single.pairs.event) events += e;
    }
    EXPECT_GT(events, 100u) << "few bridge events: a weak test";
  }
}

// The vector kernels (engine/pair_kernel_simd.cpp) on every Highway target this processor has,
// and the portable ones, compute the same law with the same operations: the runs must agree to
// the bit, wet (contacts, bridges, ruptures) and dry, with one radius and with a distribution of
// radii, with rolling resistance (between the beads and with the walls) and with lubrication. One
// test per scene, every target in each; 3000 wet steps, 2000 of the others (a fifth under the
// sanitizers: length_divisor).

std::vector<SimdTarget> vector_targets_here() {
  std::vector<SimdTarget> targets;
  for (const SimdTarget t : simd_targets())
    if (t != 0) targets.push_back(t);
  return targets;
}

// `start` run for `steps` steps on the portable kernels by advance() (`after_step` sees each
// step's state), then on every vector target, each compared with the portable run: by advance(),
// or (many) by one advance_many() call, whose steps share one parallel region on more threads.
// Returns the portable run, for the test's checks.
System expect_every_target_matches(const System& start, std::uint64_t steps, bool many,
                                   const std::string& scene,
                                   const std::function<void(const System&)>& after_step = {}) {
  const SimdTarget before = simd_target();
  System portable = start;
  portable.use_simd = false;
  for (std::uint64_t step = 0; step < steps; ++step) {
    portable.advance();
    if (after_step) after_step(portable);
  }
  for (const SimdTarget target : vector_targets_here()) {
    set_simd_target(target);
    System s = start;
    EXPECT_NE(s.kernels().find("vector"), std::string::npos) << s.kernels();
    if (many) {
      EXPECT_EQ(s.advance_many(steps), steps);
    } else {
      for (std::uint64_t step = 0; step < steps; ++step) s.advance();
    }
    expect_identical(s, portable, simd_target_name(target) + " vs portable, " + scene);
  }
  set_simd_target(before);
  return portable;
}

// a drum bed fallen for `settle` seconds, the drum at rest
System fallen_bed(const std::vector<std::string>& sets, double settle, double diameter = 0.05) {
  std::vector<std::string> all = sets;
  all.push_back("drum.rotation_start=0.0");
  System s = build_system(small_wet_drum(1500, all, diameter));
  s.initialize();
  while (s.time < settle) s.advance();
  return s;
}

TEST(VectorTargets, WetSettlingBedOnTwoThreadsMatchesThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  const SimdTarget before = simd_target();
  const std::uint64_t steps = 3000 / length_divisor;
  const System portable = determinism_run(2, false, false, 2048, 0, steps);
  System wet = settling_bed();
  std::uint64_t ruptures = 0;
  for (int step = 0; step < 300; ++step) {
    wet.advance();
    for (std::size_t k = 0; k < wet.pairs.size(); ++k) ruptures += wet.pairs.event[k];
  }
  EXPECT_GT(ruptures, 0u) << "no bridge events in the compared steps: a weak test";
  for (const SimdTarget target : vector_targets_here()) {
    set_simd_target(target);
    expect_identical(determinism_run(2, true, false, 2048, 0, steps), portable,
                     simd_target_name(target) + " vs portable, wet");
  }
  set_simd_target(before);
}

TEST(VectorTargets, DryDrumMatchesThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  const System dry = expect_every_target_matches(fallen_bed({"liquid.enabled=false"}, 0.07),
                                                 2000 / length_divisor, false, "dry");
  EXPECT_GT(dry.diagnostics().contacts, 300);
}

TEST(VectorTargets, NormalRadiiMatchThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  const System start = fallen_bed(
      {"particles.radius_distribution=normal", "particles.radius_std=1.5e-4"}, 0.12, 0.09);
  ASSERT_NE(*std::min_element(start.particles.radius.begin(), start.particles.radius.end()),
            *std::max_element(start.particles.radius.begin(), start.particles.radius.end()));
  std::uint64_t events = 0;
  const System poly = expect_every_target_matches(start, 2000 / length_divisor, true,
                                                  "normal radii, wet", [&](const System& s) {
                                                    for (const std::uint8_t e : s.pairs.event)
                                                      events += e;
                                                  });
  EXPECT_GT(events, 0u) << "no bridge events in the compared steps: a weak test";
  EXPECT_GT(poly.diagnostics().contacts, 300);
}

TEST(VectorTargets, RollingResistanceMatchesThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  const System start = fallen_bed(
      {"particle_particle.rolling_friction=0.1", "particle_wall.rolling_friction=0.1"}, 0.07);
  ASSERT_TRUE(start.model.particle_particle.rolling && start.model.particle_wall.rolling);
  std::size_t wall_contacts = 0;
  for (const double gap : start.wall_table.gap) wall_contacts += gap < 0.0;
  EXPECT_GT(wall_contacts, 50u) << "few wall contacts: a weak test";
  const System rolling =
      expect_every_target_matches(start, 2000 / length_divisor, true, "wet, rolling resistance");
  EXPECT_GT(rolling.diagnostics().contacts, 300);
}

// Lubrication (SPEC 3): the viscous force of the bridges apart, between beads and with the
// drum's wall (its bridges, alpha = 0.25). The run must differ from one without lubrication (the
// force acts), and every target must match the portable kernel.
TEST(VectorTargets, LubricationMatchesThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  const System start = fallen_bed({"liquid.lubrication=true", "liquid.viscosity=1e-3"}, 0.07);
  ASSERT_TRUE(start.model.liquid.lubrication);
  std::size_t pairs_apart = 0, wall_bridges_apart = 0;
  for (std::size_t k = 0; k < start.pairs.size(); ++k)
    pairs_apart += start.pairs.bridge_volume[k] > 0.0 && start.pairs.gap[k] > 0.0;
  for (std::size_t e = 0; e < start.wall_table.record.size(); ++e)
    wall_bridges_apart +=
        start.wall_table.record[e].bridge_volume > 0.0 && start.wall_table.gap[e] > 0.0;
  EXPECT_GT(pairs_apart, 300u) << "few bridges apart: a weak test";
  EXPECT_GT(wall_bridges_apart, 5u) << "few wall bridges apart: a weak test";
  const System lubricated =
      expect_every_target_matches(start, 2000 / length_divisor, true, "wet, lubrication");
  System without = start;
  without.model.liquid.lubrication = false;
  without.use_simd = false;
  for (int step = 0; step < 2000 / length_divisor; ++step) without.advance();
  EXPECT_FALSE(same_bits(without.particles.velocity, lubricated.particles.velocity))
      << "lubrication changed nothing";
}

// The Hertz-Mindlin law (contact/hertz_mindlin.hpp) for both contact types, in a wet bed with
// rolling resistance and in a dry one: every target must match the portable kernel (delta^(3/2)
// and the dampings by correctly rounded square roots). The wet run must differ from the linear
// law's (the law acts).
TEST(VectorTargets, HertzMindlinBedMatchesThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  const std::vector<std::string> hertz = {"particle_particle.law=\"hertz_mindlin\"",
                                          "particle_wall.law=\"hertz_mindlin\""};
  std::vector<std::string> wet = hertz;
  wet.push_back("particle_particle.rolling_friction=0.1");
  wet.push_back("particle_wall.rolling_friction=0.1");
  const System start = fallen_bed(wet, 0.07);
  ASSERT_EQ(start.model.particle_particle.law, contact_law_index<HertzMindlin>());
  ASSERT_EQ(start.model.particle_wall.law, contact_law_index<HertzMindlin>());
  std::size_t wall_contacts = 0;
  for (const double gap : start.wall_table.gap) wall_contacts += gap < 0.0;
  EXPECT_GT(wall_contacts, 50u) << "few wall contacts: a weak test";
  const System wet_run = expect_every_target_matches(start, 2000 / length_divisor, true,
                                                     "wet, Hertz-Mindlin, rolling resistance");
  EXPECT_GT(wet_run.diagnostics().contacts, 300);
  std::vector<std::string> dry = hertz;
  dry.push_back("liquid.enabled=false");
  const System dry_run = expect_every_target_matches(fallen_bed(dry, 0.07), 2000 / length_divisor,
                                                     false, "dry, Hertz-Mindlin");
  EXPECT_GT(dry_run.diagnostics().contacts, 300);
  System linear = fallen_bed(
      {"particle_particle.rolling_friction=0.1", "particle_wall.rolling_friction=0.1"}, 0.07);
  EXPECT_FALSE(same_bits(linear.particles.position, start.particles.position))
      << "the Hertz-Mindlin bed fell as the linear one";
}

// Two species (scene/species.hpp): glass and steel of one radius, wet with rolling resistance,
// and a bidisperse bed (radius ratio 2), dry. Every target must match the portable kernel (the
// numbers of each pair gathered by its type), and the mixed run must differ from one species.
TEST(VectorTargets, TwoSpeciesBedsMatchThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  auto bed = [](const std::string& species, const std::vector<std::string>& sets,
                double settle = 0.07) {
    Config c = Config::from_string(species, "<two species>");
    c.set("drum.diameter=0.05");
    c.set("particles.count=1500");
    c.set(fmt::format("liquid.total_volume={:.17g}", 4e-6 * 1500 / 6112.0));
    c.set("drum.rotation_start=0.0");
    for (const auto& x : sets) c.set(x);
    System s = build_system(c);
    s.initialize();
    while (s.time < settle) s.advance();
    return s;
  };
  const std::string steel =
      "[[species]]\nname = \"glass\"\n[[species]]\nname = \"steel\"\ndensity = 7800.0\n"
      "youngs_modulus = 2.1e11\npoisson_ratio = 0.3\nrestitution = 0.8\nfriction_static = 0.25\n"
      "friction_dynamic = 0.2\nrolling_friction = 0.02\n";
  const System wet = bed(steel, {"particle_wall.rolling_friction=0.1"});
  ASSERT_EQ(wet.model.species.size(), 2u);
  expect_every_target_matches(wet, 2000 / length_divisor, true, "two species, wet, rolling");
  const std::string bidisperse =
      "[[species]]\nname = \"small\"\n[[species]]\nname = \"large\"\nradius = 0.0025\n"
      "fraction = 0.2\n";
  // (the grid's spacing follows the largest radius: a wider drum, fewer beads)
  const System wet2 = bed(bidisperse, {"drum.diameter=0.08", "particles.count=400"}, 0.15);
  EXPECT_EQ(*std::max_element(wet2.particles.radius.begin(), wet2.particles.radius.end()), 0.0025);
  const System wet2_run =
      expect_every_target_matches(wet2, 2000 / length_divisor, false, "bidisperse, wet");
  EXPECT_GT(wet2_run.diagnostics().bridges, 300);
  const System one = bed("", {"particle_wall.rolling_friction=0.1"});
  EXPECT_FALSE(same_bits(one.particles.position, wet.particles.position))
      << "the glass-steel bed fell as the glass one";
}

// The bridge laws other than Willett's (liquid/bridge_laws.hpp), beads and the drum's wall
// bridges: every target must match the portable kernel, with bridges apart (the force of stage A)
// and bridge events in the compared steps.
TEST(VectorTargets, BridgeLawsMatchThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  for (const std::string law : {"rabinovich", "lian_seville"}) {
    const System start = fallen_bed({"liquid.bridge_law=\"" + law + "\""}, 0.07);
    std::size_t pairs_apart = 0, wall_bridges = 0;
    for (std::size_t k = 0; k < start.pairs.size(); ++k)
      pairs_apart += start.pairs.bridge_volume[k] > 0.0 && start.pairs.gap[k] > 0.0;
    for (const ContactRecord& r : start.wall_table.record) wall_bridges += r.bridge_volume > 0.0;
    EXPECT_GT(pairs_apart, 300u) << law << ": few bridges apart, a weak test";
    EXPECT_GT(wall_bridges, 20u) << law << ": few wall bridges, a weak test";
    std::uint64_t events = 0;
    expect_every_target_matches(start, 2000 / length_divisor, true, "wet, " + law,
                                [&](const System& s) {
                                  for (const std::uint8_t e : s.pairs.event) events += e;
                                });
    EXPECT_GT(events, 0u) << law << ": no bridge events in the compared steps: a weak test";
  }
}

// The walls other than planes and cylinders, whose gaps the vector wall kernel takes lane by lane
// (Wall::gap): beads fallen into a hopper (cases/validation/hopper_walls.toml: a cone, half-angle
// 35 deg, its outlet of 3 mm radius closed below by an orifice plate with a 1 mm hole) around a
// box obstacle, wet with wall bridges and with rolling resistance at the walls. Every target must
// match the portable kernel, with contacts on each of the three shapes.
TEST(VectorTargets, OrificeConeAndBoxWallsMatchThePortableKernel) {
  if (vector_targets_here().empty()) GTEST_SKIP() << "no vector target on this processor";
  const Config c =
      Config::from_file(std::string(WETDEM_SOURCE_DIR) + "/cases/validation/hopper_walls.toml");
  System start = build_system(c);
  start.initialize();
  while (start.time < 0.25) start.advance();
  int touching[3] = {0, 0, 0};
  for (std::size_t e = 0; e < start.wall_table.gap.size(); ++e)
    if (start.wall_table.gap[e] < 0.0) ++touching[start.wall_table.wall[e]];
  EXPECT_GT(touching[0], 20) << "few beads on the cone: a weak test";
  EXPECT_GT(touching[1], 0) << "no bead on the orifice plate: a weak test";
  EXPECT_GT(touching[2], 3) << "few beads on the box: a weak test";
  EXPECT_NE(start.kernels().find("lane by lane"), std::string::npos) << start.kernels();
  const System hopper =
      expect_every_target_matches(start, 2000 / length_divisor, true, "hopper, orifice, box");
  EXPECT_GT(hopper.diagnostics().contacts, 300);
}
