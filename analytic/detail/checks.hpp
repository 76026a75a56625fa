#pragma once
// Domain checks shared by the analytic models.  Each throws
// bionicwear::InputError "KEY = VALUE: RULE".
#include <cmath>
#include <string>

#include "util/error.hpp"

namespace bionicwear::analytic::detail {

inline void check_finite(double v, const std::string& key) {
  require(std::isfinite(v), key, v, "must be a finite number");
}
inline void check_positive(double v, const std::string& key) {
  require(v > 0.0 && !std::isnan(v), key, v, "must be > 0");
}
inline void check_positive_finite(double v, const std::string& key) {
  require(v > 0.0 && std::isfinite(v), key, v, "must be finite and > 0");
}
inline void check_non_negative(double v, const std::string& key) {
  require(v >= 0.0 && std::isfinite(v), key, v, "must be finite and >= 0");
}
/// lo < v < hi
inline void check_open_range(double v, double lo, double hi, const std::string& key) {
  require(v > lo && v < hi, key, v, fmt::format("must lie in ({}, {})", lo, hi));
}
/// lo <= v <= hi
inline void check_closed_range(double v, double lo, double hi, const std::string& key) {
  require(v >= lo && v <= hi, key, v, fmt::format("must lie in [{}, {}]", lo, hi));
}
/// lo < v <= hi
inline void check_half_open_range(double v, double lo, double hi, const std::string& key) {
  require(v > lo && v <= hi, key, v, fmt::format("must lie in ({}, {}]", lo, hi));
}
inline void check_poisson(double v, const std::string& key) {
  require(v > -1.0 && v < 0.5, key, v, "Poisson ratio must lie in (-1, 0.5)");
}
inline void check_restitution(double v, const std::string& key) {
  require(v > 0.0 && v <= 1.0, key, v, "coefficient of restitution must lie in (0, 1]");
}

constexpr double kPi = 3.14159265358979323846;
inline double deg2rad(double d) { return d * kPi / 180.0; }
inline double rad2deg(double r) { return r * 180.0 / kPi; }

}  // namespace bionicwear::analytic::detail
