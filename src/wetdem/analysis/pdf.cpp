// Density-normalised histograms (the bridge-volume PDF); see pdf.hpp.
#include "wetdem/analysis/pdf.hpp"

#include <algorithm>
#include <cmath>

namespace wetdem {

double Histogram::integral() const {
  double s = 0.0;
  for (std::size_t k = 0; k < density.size(); ++k) s += density[k] * (edges[k + 1] - edges[k]);
  return s;
}

std::vector<double> linear_edges(double lo, double hi, int bins) {
  const int n = std::max(1, bins);
  std::vector<double> e(static_cast<std::size_t>(n) + 1);
  for (int k = 0; k <= n; ++k) e[static_cast<std::size_t>(k)] = lo + (hi - lo) * k / n;
  e.back() = hi;
  return e;
}

std::vector<double> log_edges(double lo, double hi, int bins) {
  const int n = std::max(1, bins);
  std::vector<double> e(static_cast<std::size_t>(n) + 1);
  const double a = std::log(lo), b = std::log(hi);
  for (int k = 0; k <= n; ++k) e[static_cast<std::size_t>(k)] = std::exp(a + (b - a) * k / n);
  e.front() = lo;
  e.back() = hi;
  return e;
}

Histogram density_histogram(std::span<const double> values, std::vector<double> edges) {
  Histogram h;
  h.edges = std::move(edges);
  const std::size_t nb = h.edges.size() > 1 ? h.edges.size() - 1 : 0;
  h.counts.assign(nb, 0);
  h.density.assign(nb, 0.0);
  if (nb == 0) {
    h.outside = values.size();
    return h;
  }
  for (const double v : values) {
    if (!(v >= h.edges.front() && v <= h.edges.back())) {
      ++h.outside;
      continue;
    }
    auto it = std::upper_bound(h.edges.begin(), h.edges.end(), v);
    std::size_t k = static_cast<std::size_t>(it - h.edges.begin());
    k = k == 0 ? 0 : std::min(k - 1, nb - 1);
    ++h.counts[k];
    ++h.inside;
  }
  if (h.inside == 0) return h;
  for (std::size_t k = 0; k < nb; ++k) {
    const double width = h.edges[k + 1] - h.edges[k];
    h.density[k] = width > 0
                       ? static_cast<double>(h.counts[k]) / (static_cast<double>(h.inside) * width)
                       : 0.0;
  }
  return h;
}

}  // namespace wetdem
