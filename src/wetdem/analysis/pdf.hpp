// Probability density of bridge volumes (SPEC section 5, thesis 3.2.1 Figures 16-18):
//   p_k = n_k / (N (e_{k+1} - e_k)),  so  sum_k p_k (e_{k+1} - e_k) = 1,
// with n_k the values in [e_k, e_{k+1}) (the last bin closed), N the values inside the edges.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

namespace wetdem {

struct Histogram {
  std::vector<double> edges;    // size bins + 1
  std::vector<double> density;  // size bins [1/unit of the values]
  std::vector<std::size_t> counts;
  std::size_t inside = 0, outside = 0;
  double integral() const;  // sum density * width (1 when inside > 0)
};

std::vector<double> linear_edges(double lo, double hi, int bins);
std::vector<double> log_edges(double lo, double hi, int bins);  // lo > 0
Histogram density_histogram(std::span<const double> values, std::vector<double> edges);

}  // namespace wetdem
