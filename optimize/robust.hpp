#pragma once
// Robust objectives: a design evaluated at several operating points, its
// numbers aggregated over them (docs/optimize.md "Robust objectives").
#include <string>
#include <vector>

namespace bionicwear::opt {

/// How the per-point values of one quantity become the design's value.
enum class Aggregate {
  mean,   ///< the mean over the points
  worst,  ///< the worst point: max of a minimised quantity, min of a maximised one
};
std::string to_string(Aggregate a);
/// "mean" | "worst"; InputError naming `key` otherwise.
Aggregate aggregate_from_string(const std::string& key, const std::string& value);
/// The aggregate of `values` (NaN when empty or when any value is NaN);
/// `maximise`: the quantity is maximised (its worst is its minimum).
double aggregate_values(const std::vector<double>& values, Aggregate a, bool maximise);

}  // namespace bionicwear::opt
