// Depth profiles of a layer flow (analysis/depth_profile.hpp) on a hand-built frame: a simple
// cubic lattice of beads (spacing d = 2r, 10 x 10 across, 12 layers) with the shear profile
// v_x = a y and, in a second frame, v_z = +-c alternating between neighbours:
//  * solid fraction in the bulk = pi/6 (the lattice's), to the coarse-graining's ripple over
//    the layers, 2 exp(-2 pi^2 w^2 / d^2) = 1.4 % at w = r;
//  * velocity u_x(y) = a y in the bulk, to the same ripple (2.5 % of a d between layers);
//  * without shear, temperature = c^2 / 3 (the v_z fluctuations) exactly;
//  * bulk numbers: U = a <y>, h = 2 (<y> - y_base) = the lattice's 12 d, Q = sum m v_x / L_x.
//  * coordination number: a lattice squeezed to 0.999 d has 6 in the bulk (4 of them across the
//    periodic faces for the beads at the edges), one stretched to 1.001 d none; without the
//    periods a corner bead touches 3.
#include <gtest/gtest.h>

#include <cmath>

#include "wetdem/analysis/depth_profile.hpp"
#include "wetdem/core/constants.hpp"

using namespace wetdem;

namespace {
constexpr double r = 1e-3, d = 2 * r, a = 50.0, c = 0.02, rho = 2500.0;

Frame lattice(double shear, bool fluctuate) {
  Frame f;
  std::uint32_t id = 0;
  for (int iy = 0; iy < 12; ++iy)
    for (int iz = 0; iz < 10; ++iz)
      for (int ix = 0; ix < 10; ++ix) {
        const double y = (iy + 0.5) * d;
        f.id.push_back(id++);
        f.position.push_back({(ix + 0.5) * d, y, (iz + 0.5) * d});
        const double vz = fluctuate ? ((ix + iz) % 2 == 0 ? c : -c) : 0.0;
        f.velocity.push_back({shear * y, 0.0, vz});
        f.radius.push_back(r);
        f.liquid.push_back(1e-12);
      }
  return f;
}
}  // namespace

TEST(DepthProfile, LatticeGivesItsSolidFractionShearProfileAndTemperature) {
  DepthProfileAccumulator acc(0.0, 12 * d, 0.25 * r, r, 3.0, 10 * d, 10 * d, rho, {});
  acc.add_frame(lattice(a, false));
  const DepthProfile p = acc.result();
  DepthProfileAccumulator still(0.0, 12 * d, 0.25 * r, r, 3.0, 10 * d, 10 * d, rho, {});
  still.add_frame(lattice(0.0, true));
  const DepthProfile q = still.result();
  int bulk = 0;
  for (std::size_t k = 0; k < p.solid_fraction.size(); ++k) {
    const double y = p.y(k);
    if (y < 3 * d || y > 9 * d) continue;  // the bulk: three widths clear of both ends
    ++bulk;
    EXPECT_NEAR(p.solid_fraction[k], pi / 6.0, 0.02 * pi / 6.0) << "y = " << y;
    EXPECT_NEAR(p.velocity_x[k], a * y, 0.03 * a * d) << "y = " << y;
    EXPECT_NEAR(q.temperature[k], c * c / 3.0, 1e-9 * c * c) << "y = " << y;
    EXPECT_NEAR(q.velocity_x[k], 0.0, 1e-15);
    EXPECT_NEAR(p.liquid_per_particle[k], 1e-12, 1e-18);
  }
  EXPECT_GT(bulk, 40);
}

TEST(DepthProfile, FixedParticlesCountInTheSolidFractionOnly) {
  Frame f = lattice(a, false);
  std::vector<bool> fixed(f.size(), false);
  for (std::size_t i = 0; i < 100; ++i) fixed[i] = true;  // the bottom layer
  DepthProfileAccumulator acc(0.0, 12 * d, 0.25 * r, r, 3.0, 10 * d, 10 * d, rho, fixed);
  acc.add_frame(f);
  const DepthProfile with = acc.result();
  DepthProfileAccumulator all(0.0, 12 * d, 0.25 * r, r, 3.0, 10 * d, 10 * d, rho, {});
  all.add_frame(f);
  const DepthProfile without = all.result();
  for (std::size_t k = 0; k < with.solid_fraction.size(); ++k) {
    EXPECT_EQ(with.solid_fraction[k], without.solid_fraction[k]);
    const double y = with.y(k);
    if (y > 4 * d && y < 9 * d) {
      EXPECT_NEAR(with.velocity_x[k], a * y, 0.03 * a * d);
    }
  }
}

TEST(DepthProfile, BulkNumbersOfTheLattice) {
  const Frame f = lattice(a, false);
  const double lx = 10 * d;
  const FlowNumbers n = flow_numbers(f, {}, rho, 0.0, lx);
  const double mean_y = 6 * d;  // layers at (0.5 ... 11.5) d
  EXPECT_NEAR(n.depth_averaged_velocity, a * mean_y, 1e-12);
  EXPECT_NEAR(n.flow_height, 12 * d, 1e-12);
  const double m = rho * 4.0 / 3.0 * pi * r * r * r;
  EXPECT_NEAR(n.mass_flow_rate, 1200 * m * a * mean_y / lx, 1e-12 * n.mass_flow_rate);
}

TEST(DepthProfile, CoordinationNumberCountsTouchingBeadsAcrossThePeriods) {
  for (const double spacing : {0.999 * d, 1.001 * d}) {
    Frame f;
    std::uint32_t id = 0;
    for (int iy = 0; iy < 12; ++iy)
      for (int iz = 0; iz < 10; ++iz)
        for (int ix = 0; ix < 10; ++ix) {
          f.id.push_back(id++);
          f.position.push_back({(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing});
          f.velocity.push_back({});
          f.radius.push_back(r);
          f.liquid.push_back(0.0);
        }
    const double touching = spacing < d ? 6.0 : 0.0;
    DepthProfileAccumulator acc(0.0, 12 * spacing, 0.25 * r, r, 3.0, 10 * spacing, 10 * spacing,
                                rho, {});
    acc.add_frame(f);
    const DepthProfile p = acc.result();
    int bulk = 0;
    for (std::size_t k = 0; k < p.coordination_number.size(); ++k) {
      const double y = p.y(k);
      if (y < 3 * d || y > 9 * d) continue;
      ++bulk;
      EXPECT_NEAR(p.coordination_number[k], touching, 1e-12) << "y = " << y;
    }
    EXPECT_GT(bulk, 40);
    // without the periods: the bead at the corner (0, 0, 0) touches 3, one inside an edge 4
    const std::vector<int> open = contact_numbers(f, 0.0, 0.0);
    EXPECT_EQ(open[0], spacing < d ? 3 : 0);
    EXPECT_EQ(open[5], spacing < d ? 4 : 0);  // ix = 5 on the edge iy = iz = 0
    const std::vector<int> wrapped = contact_numbers(f, 10 * spacing, 10 * spacing);
    EXPECT_EQ(wrapped[0], spacing < d ? 5 : 0);  // the bottom layer: 4 across, 1 above
  }
}
