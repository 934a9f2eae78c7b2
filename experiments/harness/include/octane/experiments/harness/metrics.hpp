#pragma once
/// @file
/// Summary statistics of recorded signals: RMS, peak, and order statistics of compute times.

#include <vector>

#include "octane/core/types.hpp"

namespace octane::experiments {

/// sqrt(mean(v_i^2)); 0 for an empty signal.
double rms(const VectorCRef& v);
/// max |v_i|; 0 for an empty signal.
double peak(const VectorCRef& v);

/// Median, 99th percentile and maximum of a sample (e.g. compute times per control step).
struct OrderStatistics {
  double median = 0.0;
  double p99 = 0.0;
  double max = 0.0;
};
/// Percentiles by linear interpolation between order statistics (type 7 of Hyndman-Fan).
OrderStatistics orderStatistics(std::vector<double> sample);
/// The q-quantile (0 <= q <= 1) of a sample by linear interpolation.
double quantile(std::vector<double> sample, double q);

}  // namespace octane::experiments
