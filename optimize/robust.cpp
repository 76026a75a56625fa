#include "optimize/robust.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "util/error.hpp"

namespace bionicwear::opt {

std::string to_string(Aggregate a) { return a == Aggregate::mean ? "mean" : "worst"; }

Aggregate aggregate_from_string(const std::string& key, const std::string& value) {
  if (value == "mean") return Aggregate::mean;
  if (value == "worst") return Aggregate::worst;
  throw bad_value(key, "'" + value + "'", "one of mean, worst");
}

double aggregate_values(const std::vector<double>& values, Aggregate a, bool maximise) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (values.empty()) return nan;
  for (double v : values)
    if (std::isnan(v)) return nan;
  if (a == Aggregate::mean) return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  return maximise ? *std::min_element(values.begin(), values.end()) : *std::max_element(values.begin(), values.end());
}

}  // namespace bionicwear::opt
