// The threads' shares of the DEM loops: any contiguous split gives the
// same result, so the split points may follow costs and measured times.
#include <gtest/gtest.h>
#include <omp.h>

#include <vector>

#include "dem/core/integrator.hpp"
#include "dem/core/threading.hpp"

using namespace bionicwear::dem;

// Split points from fractions cover 0 .. n once, in thread order, and sit
// where the cost reaches each fraction of the total.
TEST(Threading, FractionsSplitTheCostWhereTheySay) {
  const size_t n = 1000;
  const double fr[] = {0.0, 0.1, 0.65, 1.0};
  auto cum = [](size_t i) { return static_cast<double>(i); };
  size_t next = 0;
  for (int t = 0; t < 3; ++t) {
    const auto [lo, hi] = thread_range(n, t, 3, cum, fr);
    EXPECT_EQ(lo, next) << t;
    EXPECT_LE(lo, hi) << t;
    next = hi;
  }
  EXPECT_EQ(next, n);
  EXPECT_EQ(thread_range(n, 0, 3, cum, fr).second, 100u);
  EXPECT_EQ(thread_range(n, 1, 3, cum, fr).second, 650u);
  // without fractions: even shares of the cost
  EXPECT_EQ(thread_range(n, 0, 2, cum).second, 500u);
}

namespace {
Particles drifting(size_t n) {
  Particles P;
  for (size_t i = 0; i < n; ++i) {
    ParticleInit p;
    p.radius = 1e-3;
    p.position = {1e-3 * static_cast<double>(i), 0.5e-3 * static_cast<double>(i % 7), 0};
    p.velocity = {0.1 * static_cast<double>(i % 5), -0.2, 0.05 * static_cast<double>(i % 3)};
    P.add(p, 1e-5, Vec3{0, 0, -1e-4}, i);
  }
  return P;
}
}  // namespace

// kick_and_drift on two threads: bounds that fit (however uneven), bounds
// that do not fit (a stale particle count) and none give the same state
// and the same displacement bounds to the last bit.
TEST(Threading, TheDriftsThreadBoundsNeverChangeTheState) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  SimParams prm;
  prm.dt = 1e-5;
  prm.parallel_min = 1;
  const size_t n = 101;
  const std::vector<std::vector<size_t>> cases = {{}, {0, 3, n}, {0, 90, n}, {0, 50, n + 5}, {0, n}};
  std::vector<Particles> out;
  std::vector<DriftBounds> bounds;
  for (const auto& b : cases) {
    Particles P = drifting(n);
    std::vector<Vec3> x0 = P.x, xw0 = P.x;
    std::vector<int8_t> wrap(n, 0);
    PlaneSensors sensors;
    DriftBounds d{};
    for (int s = 0; s < 20; ++s) d = kick_and_drift(P, x0, xw0, wrap, Vec3{}, sensors, prm, b);
    out.push_back(P);
    bounds.push_back(d);
  }
  omp_set_num_threads(saved);
  for (size_t c = 1; c < cases.size(); ++c) {
    EXPECT_EQ(bounds[c].maxd2, bounds[0].maxd2) << c;
    EXPECT_EQ(bounds[c].maxw2, bounds[0].maxw2) << c;
    for (size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        ASSERT_EQ(out[c].x[i][k], out[0].x[i][k]) << c << " " << i;
        ASSERT_EQ(out[c].v[i][k], out[0].v[i][k]) << c << " " << i;
      }
  }
  // the drift moved them (the test is not of a frozen state)
  EXPECT_GT(bounds[0].maxw2, 0.0);
}
