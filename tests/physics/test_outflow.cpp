// Removal through an outlet and reinsertion (outflow.*, System::apply_outflow):
//  * hand-worked liquid: bead A (film 100 nl) leaves with half of its 400 nl bridge to B (film
//    50 nl): 300 nl leave, B keeps 250 nl; the audit initial = now + removed holds exactly;
//  * a discharging box: every particle that reached the outlet is gone, removed mass and liquid
//    balance the audit to 1e-12, the events sum to them, and the run is bitwise the same on one
//    and two threads and after a checkpoint;
//  * reinsertion keeps the count and all the liquid (audit 1e-12 with nothing removed) and puts
//    the particle in its box, clear of every other.
#include <gtest/gtest.h>
#include <omp.h>

#include "scene.hpp"
#include "wetdem/io/checkpoint.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {
constexpr double tol = 1e-12 * 1e-9;

// A box 30 x 60 x 30 mm over an orifice plate (hole 5 mm) at y = 0, the outlet box below it;
// 1100 wet beads filled in at random, moving down at 1 m/s.
Config discharge(std::vector<std::string> more = {}) {
  std::string walls;
  walls += plane_wall("x0", {-0.015, 0, 0}, {1, 0, 0}, false);
  walls += plane_wall("x1", {0.015, 0, 0}, {-1, 0, 0}, false);
  walls += plane_wall("z0", {0, 0, -0.015}, {0, 0, 1}, false);
  walls += plane_wall("z1", {0, 0, 0.015}, {0, 0, -1}, false);
  walls +=
      "[[wall]]\nname = \"outlet\"\ntype = \"orifice\"\npoint = [0.0, 0.0, 0.0]\n"
      "normal = [0.0, 1.0, 0.0]\nradius = 0.005\n";
  Config c = Config::from_string(walls, "<discharge>");
  for (const char* s : {"drum.enabled=false", "particles.source=\"fill\"", "particles.count=1100",
                        "fill.lower=[-0.015, 0.0015, -0.015]", "fill.upper=[0.015, 0.06, 0.015]",
                        "fill.velocity=[0.0, -1.0, 0.0]", "simulation.gravity=[0.0, -9.81, 0.0]",
                        "liquid.total_volume=5.5e-7", "outflow.enabled=true",
                        "outflow.lower=[-0.1, -0.1, -0.1]", "outflow.upper=[0.1, -0.003, 0.1]"})
    c.set(s);
  for (const auto& s : more) c.set(s);
  return c;
}

std::vector<double> state_by_id(const System& s) {
  std::vector<double> out(1100 * 7, -1.0);
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    double* o = out.data() + 7 * s.particles.id[i];
    const Vec3 x = s.particles.position[i], v = s.particles.velocity[i];
    const double q[7] = {x.x, x.y, x.z, v.x, v.y, v.z, s.particles.film_volume[i]};
    std::copy(q, q + 7, o);
  }
  return out;
}
}  // namespace

TEST(Outflow, ALeavingBeadTakesItsFilmAndHalfOfItsBridge) {
  const Config c = scene_config("", {"outflow.enabled=true", "outflow.lower=[-1.0, -1.0, -1.0]",
                                     "outflow.upper=[1.0, -0.01, 1.0]"});
  const double t = 2 * r_p - 1e-8;
  System s = make_scene(c, {{0, {0, 0, 0}, {}, {}, r_p, 500 * nl},  // A: 400 to the bridge
                            {1, {t, 0, 0}, {}, {}, r_p, 50 * nl}});
  // the bridge: 400 nl from A's film (B's 50 nl stay with B: V_b = min(V_max, ...) of the films)
  s.bridge_stage();
  const double vb = bridge_volume(s, 0, 1);
  ASSERT_GT(vb, 0.0);
  const double film_a = film(s, 0), film_b = film(s, 1);
  const double initial = s.initial_liquid;
  position(s, 0).y = -0.02;  // A into the outlet
  s.rebuild_neighbors(false);
  ASSERT_EQ(s.particles.size(), 1u);
  EXPECT_EQ(s.particles.id[0], 1u);
  EXPECT_EQ(s.removed_count, 1u);
  ASSERT_EQ(s.outflow_events.size(), 1u);
  EXPECT_EQ(s.outflow_events[0].id, 0u);
  EXPECT_NEAR(s.outflow_events[0].liquid, film_a + 0.5 * vb, tol);
  EXPECT_NEAR(film(s, 1), film_b + 0.5 * vb, tol);
  EXPECT_EQ(s.removed_liquid, s.outflow_events[0].liquid);
  EXPECT_NEAR(s.liquid_total() + s.removed_liquid, initial, tol);
  EXPECT_NEAR(s.removed_mass, 1.0 / s.particles.inv_mass[0], 1e-18);
  EXPECT_LE(std::fabs(s.diagnostics().liquid_error), 1e-12);
}

TEST(Outflow, DischargeBalancesTheAuditAndGivesTheSameBitsOnAnyThreadCount) {
  std::vector<double> one, two, resumed;
  std::uint64_t removed = 0;
  {
    ThreadCount tc(1);
    System s = build_system(discharge());
    s.initialize();
    const double initial = s.initial_liquid, mass0 = [&] {
      double m = 0;
      for (std::size_t i = 0; i < s.particles.size(); ++i) m += 1.0 / s.particles.inv_mass[i];
      return m;
    }();
    s.advance_many(16000);  // 40 ms
    removed = s.removed_count;
    EXPECT_GT(removed, 20u) << "too few left: the test tests little";
    EXPECT_EQ(s.particles.size() + removed, 1100u);
    double events_liquid = 0.0, events_mass = 0.0;
    for (const auto& e : s.outflow_events) {
      events_liquid += e.liquid;
      events_mass += e.mass;
      EXPECT_LE(e.position.y, -0.003);
    }
    EXPECT_EQ(events_liquid, s.removed_liquid);
    EXPECT_EQ(events_mass, s.removed_mass);
    EXPECT_LE(rel(s.liquid_total() + s.removed_liquid, initial), 1e-12);
    double mass = 0;
    for (std::size_t i = 0; i < s.particles.size(); ++i) mass += 1.0 / s.particles.inv_mass[i];
    EXPECT_LE(rel(mass + s.removed_mass, mass0), 1e-12);
    for (const Vec3& x : s.particles.position) EXPECT_GT(x.y, -0.003 - 0.5 * s.model.skin);
    one = state_by_id(s);
  }
  {
    ThreadCount tc(2);
    System s = build_system(discharge());
    s.initialize();
    s.advance_many(8000);
    const std::string bytes = encode_checkpoint(s, {});
    System r = build_system(discharge());
    CheckpointMeta meta;
    decode_checkpoint(bytes, "<memory>", r, meta);
    r.restore();
    s.advance_many(8000);
    r.advance_many(8000);
    EXPECT_EQ(s.removed_count, removed);
    EXPECT_EQ(r.removed_count, removed);
    EXPECT_EQ(r.removed_liquid, s.removed_liquid);
    two = state_by_id(s);
    resumed = state_by_id(r);
  }
  EXPECT_TRUE(one == two) << "1 and 2 threads differ";
  EXPECT_TRUE(two == resumed) << "the resumed run differs";
}

TEST(Outflow, ReinsertionKeepsEveryParticleAndAllTheLiquid) {
  System s = build_system(
      discharge({"outflow.reinsert=true", "outflow.reinsert_lower=[-0.014, 0.05, -0.014]",
                 "outflow.reinsert_upper=[0.014, 0.06, 0.014]",
                 "outflow.reinsert_velocity=[0.0, -0.5, 0.0]"}));
  s.initialize();
  const double initial = s.initial_liquid;
  s.advance_many(16000);
  EXPECT_EQ(s.particles.size(), 1100u);
  EXPECT_EQ(s.removed_count, 0u);
  EXPECT_EQ(s.removed_liquid, 0.0);
  EXPECT_GT(s.reinserted_count, 20u);
  EXPECT_LE(rel(s.liquid_total(), initial), 1e-12);
  std::size_t reinserted = 0;
  for (const auto& e : s.outflow_events) reinserted += e.reinserted;
  EXPECT_EQ(reinserted, s.reinserted_count);
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    for (std::size_t j = i + 1; j < s.particles.size(); ++j)
      EXPECT_GT(norm(s.particles.position[i] - s.particles.position[j]),
                0.9 * (s.particles.radius[i] + s.particles.radius[j]));
}
