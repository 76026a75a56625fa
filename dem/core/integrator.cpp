#include "dem/core/integrator.hpp"

#include <omp.h>

#include <algorithm>

#include "dem/core/threading.hpp"

namespace bionicwear::dem {

DriftBounds kick_and_drift(Particles& P, std::vector<Vec3>& x0, std::vector<Vec3>& xw0, std::vector<int8_t>& wrap,
                           const Vec3& u, PlaneSensors& sensors, const SimParams& prm,
                           const std::vector<size_t>& bounds) {
  const size_t n = P.size();
  const double dt = prm.dt;
  const double hdt = 0.5 * dt;
  const int pa = prm.periodic_axis;
  const double plo = prm.periodic_lo, phi = prm.periodic_hi, L = phi - plo;
  // maxd2: displacement relative to the common shift (pair list);
  // maxw2: absolute displacement (wall candidates); lo/hi: the box of
  // the displacements, whose centre is the next step's shift estimate.
  double maxd2 = 0, maxw2 = 0;
  double lx = 1e300, ly = 1e300, lz = 1e300, hx = -1e300, hy = -1e300, hz = -1e300;
  int bad = 0;
  int64_t sfix[PlaneSensors::kMax] = {0, 0, 0, 0, 0, 0, 0, 0};
  int64_t scnt[PlaneSensors::kMax] = {0, 0, 0, 0, 0, 0, 0, 0};
#pragma omp parallel reduction(max : maxd2, maxw2, bad, hx, hy, hz) reduction(min : lx, ly, lz) \
    if (n >= prm.parallel_min)
  {
    const size_t nth = static_cast<size_t>(omp_get_num_threads()), tid = static_cast<size_t>(thread_id());
    const bool fit = bounds.size() == nth + 1 && bounds[nth] == n;
    const size_t lo = fit ? bounds[tid] : n * tid / nth, hi = fit ? bounds[tid + 1] : n * (tid + 1) / nth;
    for (size_t i = lo; i < hi; ++i) {
      const Vec3 v = half_kick(P, i, P.f[i], P.t[i], hdt);
      const Vec3 xold = P.x[i];
      Vec3 x = xold + v * dt;
      sensors.count_crossing(xold, x, P.m[i], sfix, scnt);
      if (pa >= 0) {
        if (x[pa] < plo) {
          x[pa] += L;
          x0[i][pa] += L;
          xw0[i][pa] += L;
          if (i < wrap.size()) --wrap[i];
        } else if (x[pa] >= phi) {
          x[pa] -= L;
          x0[i][pa] -= L;
          xw0[i][pa] -= L;
          if (i < wrap.size()) ++wrap[i];
        }
      }
      P.x[i] = x;
      const Vec3 dx = x - x0[i];
      const double d2 = norm2(dx - u);
      if (d2 > maxd2) maxd2 = d2;
      lx = std::min(lx, dx.x);
      ly = std::min(ly, dx.y);
      lz = std::min(lz, dx.z);
      hx = std::max(hx, dx.x);
      hy = std::max(hy, dx.y);
      hz = std::max(hz, dx.z);
      const double w2 = norm2(x - xw0[i]);
      if (w2 > maxw2) maxw2 = w2;
      if (!(w2 < 1e300) || !(d2 < 1e300)) {  // NaN
        P.blowup[i] = kBlowupNonFinite;
        bad = 1;
      }
    }
  }
  sensors.add_counts(sfix, scnt);
  DriftBounds b;
  b.maxd2 = maxd2;
  b.maxw2 = maxw2;
  b.lo = Vec3{lx, ly, lz};
  b.hi = Vec3{hx, hy, hz};
  b.bad = bad != 0;
  return b;
}

}  // namespace bionicwear::dem
