#include "octane/experiments/harness/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "octane/core/error.hpp"

namespace octane::experiments {

double rms(const VectorCRef& v) {
  if (v.size() == 0) return 0.0;
  return std::sqrt(v.squaredNorm() / static_cast<double>(v.size()));
}

double peak(const VectorCRef& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); }

double quantile(std::vector<double> sample, double q) {
  if (!(q >= 0.0 && q <= 1.0)) {
    throw Error("quantile: q must lie in [0, 1], got " + formatNumber(q));
  }
  if (sample.empty()) return 0.0;
  std::sort(sample.begin(), sample.end());
  const double pos = q * static_cast<double>(sample.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const auto hi = std::min(lo + 1, sample.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sample[lo] + frac * (sample[hi] - sample[lo]);
}

OrderStatistics orderStatistics(std::vector<double> sample) {
  OrderStatistics s;
  if (sample.empty()) return s;
  s.median = quantile(sample, 0.5);
  s.p99 = quantile(sample, 0.99);
  s.max = *std::max_element(sample.begin(), sample.end());
  return s;
}

}  // namespace octane::experiments
