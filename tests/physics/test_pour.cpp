// Pouring during a run (pour.*, System::apply_pour):
//  * the count poured follows the rate (floor(rate t) + 1 by time t, up to pour.count), with ids
//    after the setup's, each new particle clear of every other and inside its box when it
//    appears; the liquid they bring enters the audit (initial + poured = now);
//  * a pour onto a rough base gives the same bits on one and two threads and after a checkpoint.
#include <gtest/gtest.h>
#include <omp.h>

#include "scene.hpp"
#include "wetdem/io/checkpoint.hpp"

using namespace wetdem;
using namespace wetdem::test;

namespace {

Config heap(std::vector<std::string> more = {}) {
  Config c = Config::from_string(plane_wall("floor", {0, 0, 0}, {0, 1, 0}, true), "<heap>");
  for (const char* s :
       {"drum.enabled=false", "particles.source=\"none\"", "simulation.gravity=[0.0, -9.81, 0.0]",
        "pour.enabled=true", "pour.lower=[-0.005, 0.03, -0.005]", "pour.upper=[0.005, 0.04, 0.005]",
        "pour.rate=2000.0", "pour.count=60", "pour.velocity=[0.0, -0.5, 0.0]",
        "liquid.total_volume=3e-8"})
    c.set(s);
  for (const auto& s : more) c.set(s);
  return c;
}
}  // namespace

TEST(Pour, TheCountFollowsTheRateAndEveryNewParticleIsClear) {
  System s = build_system(heap());
  s.initialize();
  EXPECT_EQ(s.poured_count, 1u);  // the one due at t = 0
  std::size_t seen = s.particles.size();
  double max_y_new = 0.0;
  for (int k = 0; k < 16000; ++k) {  // 40 ms: floor(2000 * 0.04) + 1 = 81 due, 60 poured
    s.advance();
    const double due = std::min(60.0, std::floor(2000.0 * s.time) + 1.0);
    ASSERT_LE(static_cast<double>(s.poured_count), due);
    if (s.particles.size() > seen) {  // (just poured: check where they appeared)
      for (std::size_t i = 0; i < s.particles.size(); ++i)
        if (s.particles.id[i] >= seen) {
          const Vec3 x = s.particles.position[i];
          max_y_new = std::max(max_y_new, x.y);
          EXPECT_GE(x.y, 0.03);  // (moved by at most one step since)
          for (std::size_t j = 0; j < s.particles.size(); ++j) {
            if (j == i) continue;
            EXPECT_GT(norm(x - s.particles.position[j]),
                      0.99 * (s.particles.radius[i] + s.particles.radius[j]));
          }
        }
      seen = s.particles.size();
    }
  }
  EXPECT_EQ(s.poured_count, 60u);
  EXPECT_EQ(s.particles.size(), 60u);
  std::vector<std::uint32_t> ids = s.particles.id;
  std::sort(ids.begin(), ids.end());
  for (std::uint32_t k = 0; k < 60; ++k) EXPECT_EQ(ids[k], k);
  EXPECT_LE(max_y_new, 0.04);
  EXPECT_LE(rel(s.liquid_total(), 3e-8), 1e-12);
  EXPECT_LE(rel(s.initial_liquid, 3e-8), 1e-12);
}

TEST(Pour, OntoARoughBaseTheSameBitsOnAnyThreadCountAndAfterACheckpoint) {
  auto config = [] {
    return heap({"domain.lower=[-0.03, 0.0, -0.03]", "domain.upper=[0.03, 0.0, 0.03]",
                 "base.enabled=true", "base.height=0.0", "pour.lower=[-0.02, 0.005, -0.02]",
                 "pour.upper=[0.02, 0.05, 0.02]", "pour.rate=1.0e6", "pour.count=1300",
                 "liquid.total_volume=6.5e-7"});
  };
  auto state = [](const System& s) {
    std::vector<double> out;
    std::vector<std::size_t> by_id(s.particles.size());
    for (std::size_t i = 0; i < s.particles.size(); ++i) by_id[s.particles.id[i]] = i;
    for (const std::size_t i : by_id) {
      const Vec3 x = s.particles.position[i], v = s.particles.velocity[i];
      out.insert(out.end(), {x.x, x.y, x.z, v.x, v.y, v.z, s.particles.film_volume[i]});
    }
    return out;
  };
  std::vector<double> one, two, resumed;
  {
    ThreadCount tc(1);
    System s = build_system(config());
    s.initialize();
    s.advance_many(4000);
    EXPECT_EQ(s.poured_count, 1300u);
    one = state(s);
  }
  {
    ThreadCount tc(2);
    System s = build_system(config());
    s.initialize();
    s.advance_many(2000);
    const std::string bytes = encode_checkpoint(s, {});
    System r = build_system(config());
    CheckpointMeta meta;
    decode_checkpoint(bytes, "<memory>", r, meta);
    r.restore();
    s.advance_many(2000);
    r.advance_many(2000);
    two = state(s);
    resumed = state(r);
  }
  EXPECT_TRUE(one == two) << "1 and 2 threads differ";
  EXPECT_TRUE(two == resumed) << "the resumed run differs";
}
