#pragma once
// PlaneSensors: planes counting the mass that crosses them along their
// normal, in integer units of 1e-15 kg so that the sums do not depend on
// the order of the crossings (any thread count).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/core/vec3.hpp"

namespace bionicwear::dem {

struct PlaneSensors {
  static constexpr int kMax = 8;
  std::vector<Vec3> point, normal;     ///< a point of each plane [m], its unit normal
  std::vector<int64_t> fixed, count;  ///< net mass crossed [1e-15 kg], net crossings

  /// Adds a plane; returns its index.  Throws InputError on a zero normal or a ninth plane.
  int add(const Vec3& p, const Vec3& n);
  int size() const { return static_cast<int>(point.size()); }
  double mass(int k) const { return static_cast<double>(fixed[static_cast<size_t>(k)]) * 1e-15; }
  int64_t crossings(int k) const { return count[static_cast<size_t>(k)]; }
  /// Counts a particle of mass m moving from xold to x into the step's sums
  /// sfix, scnt (kMax entries; atomic, inside a parallel loop).
  void count_crossing(const Vec3& xold, const Vec3& x, double m, int64_t* sfix, int64_t* scnt) const {
    const int nsens = size();
    for (int k = 0; k < nsens; ++k) {
      const double s0 = dot(xold - point[static_cast<size_t>(k)], normal[static_cast<size_t>(k)]);
      const double s1 = dot(x - point[static_cast<size_t>(k)], normal[static_cast<size_t>(k)]);
      if ((s0 < 0) != (s1 < 0)) {
        const int64_t mf = std::llround(m * 1e15);
        const int sign = s1 >= 0 ? 1 : -1;
#pragma omp atomic
        sfix[k] += sign * mf;
#pragma omp atomic
        scnt[k] += sign;
      }
    }
  }
  /// Adds a step's sums.
  void add_counts(const int64_t* sfix, const int64_t* scnt) {
    for (int k = 0; k < size(); ++k) {
      fixed[static_cast<size_t>(k)] += sfix[k];
      count[static_cast<size_t>(k)] += scnt[k];
    }
  }
};

}  // namespace bionicwear::dem
