// Angle of repose (thesis 2.7.1) on synthetic beds: tilted flat surfaces with +-r_p noise in the
// heights, an S-shaped surface, the mirror image, particles in flight.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis_beds.hpp"
#include "wetdem/analysis/repose.hpp"
#include "wetdem/core/constants.hpp"

using namespace wetdem;

namespace {
const double r_p = 1.25e-3, R = 0.0605, L = 0.022;
}

TEST(AnalysisRepose, TiltedBedsGiveTheirAngleWithinHalfADegree) {
  ReposeOptions o;  // defaults: 20 bins, fit 10 %..60 % from the upper end
  for (double deg : {10.0, 25.0, 40.0})
    for (unsigned seed = 1; seed <= 5; ++seed) {
      const double slope = std::tan(radians(deg));
      const auto bed =
          test_beds::bed_under([&](double u) { return slope * u - 0.012; }, r_p, R, L, r_p, seed);
      const ReposeResult r = angle_of_repose(bed, r_p, +1, o);
      EXPECT_NEAR(r.angle, deg, 0.5) << deg << " deg, seed " << seed;
      EXPECT_EQ(r.upper_side, 1);
    }
}

TEST(AnalysisRepose, MirroredBedTurningTheOtherWayGivesThePositiveAngle) {
  const double slope = std::tan(radians(30.0));
  const auto bed =
      test_beds::bed_under([&](double u) { return -slope * u - 0.012; }, r_p, R, L, r_p, 7);
  EXPECT_NEAR(angle_of_repose(bed, r_p, -1, ReposeOptions{}).angle, 30.0, 0.5);
  // with the side taken from the data
  const ReposeResult r = angle_of_repose(bed, r_p, 0, ReposeOptions{});
  EXPECT_EQ(r.upper_side, -1);
  EXPECT_NEAR(r.angle, 30.0, 0.5);
}

TEST(AnalysisRepose, SShapedSurfaceGivesTheSlopeOfItsUpperStraightPart) {
  // straight at 35 deg for -15 mm < u < 50 mm; the toe flattens to 0 over 30 mm below, the
  // shoulder flattens above 50 mm (an S).
  const double t = std::tan(radians(35.0));
  auto h = [&](double u) {
    const double a = -0.015, b = 0.050, toe = 0.030, shoulder = 0.015;
    if (u < a - toe) u = a - toe;
    if (u < a) return t * a - 0.010 + t * ((u - a) + (u - a) * (u - a) / (2 * toe));
    if (u <= b) return t * u - 0.010;
    const double s = std::min(u - b, shoulder);
    return t * b - 0.010 + t * (s - s * s / (2 * shoulder));
  };
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto bed = test_beds::bed_under(h, r_p, R, L, r_p, seed);
    const ReposeResult r = angle_of_repose(bed, r_p, +1, ReposeOptions{});
    EXPECT_NEAR(r.angle, 35.0, 0.5) << "seed " << seed;
    // a fit through all bins would be much flatter: the window matters
    ReposeOptions all;
    all.fit_from = 0.0;
    all.fit_to = 1.0;
    EXPECT_LT(angle_of_repose(bed, r_p, +1, all).angle, 33.0);
  }
}

TEST(AnalysisRepose, ParticlesInFlightOrOnTheWallAreNotSurface) {
  const double slope = std::tan(radians(25.0));
  auto bed = test_beds::bed_under([&](double u) { return slope * u - 0.012; }, r_p, R, L, 0.0, 1);
  const double clean = angle_of_repose(bed, r_p, +1, ReposeOptions{}).angle;
  // a few particles flying above the middle of the bed, and a row stuck at the drum top
  for (double u : {-0.01, 0.0, 0.012, 0.024}) bed.push_back({u, slope * u + 0.02, 0.01});
  for (double u = -0.02; u <= 0.02; u += 0.0025) bed.push_back({u, R - r_p, 0.005});
  EXPECT_NEAR(angle_of_repose(bed, r_p, +1, ReposeOptions{}).angle, clean, 1e-9);
}

TEST(AnalysisRepose, TooFewPointsGiveNaN) {
  std::vector<Vec3> one{{0.0, 0.0, 0.0}};
  EXPECT_TRUE(std::isnan(angle_of_repose(one, r_p, +1, ReposeOptions{}).angle));
  EXPECT_TRUE(std::isnan(angle_of_repose({}, r_p, +1, ReposeOptions{}).angle));
}

TEST(AnalysisRepose, CentralWindowSeesTheSlopeBelowARoundedShoulder) {
  // a cohesive bed's surface (docs/validation.md, finding 8): straight at 40 deg below
  // u = 36 mm, then rounded over a shoulder that is level at the upper wall. The thesis' upper
  // window (10-60 % from the upper end) takes part of the shoulder; the central one (20-80 %)
  // sees the straight slope.
  const double t = std::tan(radians(40.0)), b = 0.036, shoulder = 0.024;
  auto h = [&](double u) {
    if (u <= b) return t * u - 0.010;
    const double s = std::min(u - b, shoulder);
    return t * b - 0.010 + t * (s - s * s / (2 * shoulder));
  };
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const auto bed = test_beds::bed_under(h, r_p, R, L, r_p, seed);
    const ReposeResult r = angle_of_repose(bed, r_p, +1, ReposeOptions{});
    EXPECT_LT(r.angle, 39.2) << "seed " << seed << ": the upper window should see the shoulder";
    EXPECT_NEAR(angle_in_window(r, 20, 0.2, 0.8), 40.0, 0.5) << "seed " << seed;
    // the same windows as the default fit give the default angle
    EXPECT_DOUBLE_EQ(angle_in_window(r, 20, 0.1, 0.6), r.angle);
  }
}
