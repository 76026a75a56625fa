#include "dem/core/sensors.hpp"

#include "util/error.hpp"

namespace bionicwear::dem {

int PlaneSensors::add(const Vec3& p, const Vec3& n) {
  require(norm2(n) > 0, "sensors.normal", "(0,0,0)", "must be non-zero");
  require(point.size() < static_cast<size_t>(kMax), "sensors", point.size() + 1, "at most 8 plane sensors");
  point.push_back(p);
  normal.push_back(normalized(n));
  fixed.push_back(0);
  count.push_back(0);
  return static_cast<int>(point.size() - 1);
}

}  // namespace bionicwear::dem
