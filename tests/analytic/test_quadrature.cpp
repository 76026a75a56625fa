// Adaptive Gauss-Kronrod quadrature used by roberts-chute.
#include <cmath>

#include <gtest/gtest.h>

#include "analytic/detail/quadrature.hpp"

namespace q = bionicwear::analytic::detail;

TEST(Quadrature, KnownIntegrals) {
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(q::integrate_adaptive([](double x) { return std::exp(x); }, 0.0, 1.0).value, std::exp(1.0) - 1.0, 1e-14);
  EXPECT_NEAR(q::integrate_adaptive([](double x) { return 1.0 / (1.0 + x * x); }, 0.0, 1.0).value, pi / 4, 1e-14);
  // Oscillatory: forces bisection.
  const auto r = q::integrate_adaptive([](double x) { return std::sin(50.0 * x); }, 0.0, pi / 2, 1e-12, 1e-14);
  EXPECT_NEAR(r.value, (1.0 - std::cos(25.0 * pi)) / 50.0, 1e-12);
  EXPECT_GT(r.evaluations, 15);
  // Peaked integrand (needs local refinement).
  const auto p = q::integrate_adaptive([](double x) { return 1.0 / (1e-4 + x * x); }, -1.0, 1.0, 1e-12, 0.0);
  EXPECT_NEAR(p.value, 2.0 / 1e-2 * std::atan(1.0 / 1e-2), 1e-9 * p.value);
  // Reversed limits give the negative.
  EXPECT_NEAR(q::integrate_adaptive([](double x) { return x * x; }, 1.0, 0.0).value, -1.0 / 3.0, 1e-15);
}
