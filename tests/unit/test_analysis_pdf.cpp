// Density-normalised bridge-volume histograms integrate to 1.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "wetdem/analysis/pdf.hpp"

using namespace wetdem;

TEST(AnalysisPdf, LinearAndLogPdfsIntegrateToOne) {
  std::mt19937 rng(42);
  std::lognormal_distribution<double> d(std::log(2e-10), 1.0);
  const double v_max = 1.172e-9;
  for (int n : {1, 7, 1000, 100000}) {
    std::vector<double> v;
    for (int k = 0; k < n; ++k) v.push_back(std::min(d(rng), v_max));
    v.push_back(v_max);  // capped bridges sit on the last edge
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    for (int bins : {1, 13, 50, 400}) {
      const Histogram lin = density_histogram(v, linear_edges(0.0, v_max, bins));
      EXPECT_EQ(lin.outside, 0u);
      EXPECT_NEAR(lin.integral(), 1.0, 1e-9);
      const Histogram lg =
          density_histogram(v, log_edges(*lo * (1 - 1e-9), *hi * (1 + 1e-9), bins));
      EXPECT_EQ(lg.outside, 0u);
      EXPECT_NEAR(lg.integral(), 1.0, 1e-9);
    }
  }
}

TEST(AnalysisPdf, CountsLandInTheirBins) {
  const std::vector<double> v{0.0, 0.1, 0.25, 0.5, 0.5, 1.0, 2.0};
  const Histogram h = density_histogram(v, linear_edges(0.0, 1.0, 4));
  EXPECT_EQ(h.counts, (std::vector<std::size_t>{2, 1, 2, 1}));
  EXPECT_EQ(h.outside, 1u);
  EXPECT_NEAR(h.density[0], 2.0 / (6 * 0.25), 1e-15);
}
