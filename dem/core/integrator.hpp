#pragma once
// Integrator: velocity Verlet for translation and rotation (spheres,
// I = 2/5 m r^2).  A step is: half kick with the last forces and drift
// (kick_and_drift, which also wraps periodic positions and bounds the
// displacements for the lists), the force evaluation, and the second half
// kick fused into the force gather (half_kick, contact_forces.cpp).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "dem/core/particles.hpp"
#include "dem/core/sensors.hpp"
#include "dem/core/sim_params.hpp"
#include "dem/core/vec3.hpp"

namespace bionicwear::dem {

/// Half kick of particle i with force F and torque T over hdt = dt/2 (the
/// locked velocity components kept at zero); returns the new velocity.
/// v with the components that `flags` lock set to zero.
[[gnu::noinline]] inline Vec3 locked_velocity(Vec3 v, uint8_t flags) {
  if (flags & kLockX) v.x = 0;
  if (flags & kLockY) v.y = 0;
  if (flags & kLockZ) v.z = 0;
  return v;
}

inline Vec3 half_kick(Particles& P, size_t i, const Vec3& F, const Vec3& T, double hdt) {
  Vec3 v = P.v[i] + F * (P.inv_m[i] * hdt);
  // Locked components are rare (kinematic holders); kept off the common
  // path, whose vector then stays in registers.
  const uint8_t fl = P.flags[i];
  if (fl & (kLockX | kLockY | kLockZ)) [[unlikely]] v = locked_velocity(v, fl);
  P.v[i] = v;
  if (P.inv_i[i] > 0) P.w[i] += T * (P.inv_i[i] * hdt);
  return v;
}

/// Bounds of one step's displacements, for the list validity checks.
struct DriftBounds {
  double maxd2 = 0;  ///< max |x - x0 - u|^2 (pair list, relative to the common shift u)
  double maxw2 = 0;  ///< max |x - xw0|^2 (wall candidates)
  Vec3 lo, hi;       ///< box of the displacements x - x0 (its centre is the next shift estimate)
  bool bad = false;  ///< a non-finite position (flagged in P.blowup)
};

/// First half kick and drift of every particle: positions wrapped into the
/// periodic slice (the references x0, xw0 and the wraps follow), crossings
/// of the plane sensors counted.
/// `bounds` (nt + 1 particle indices, ContactForces::thread_bounds) give
/// each thread its particles, so that they stay on the core that holds
/// them; an even split when they do not fit.
DriftBounds kick_and_drift(Particles& P, std::vector<Vec3>& x0, std::vector<Vec3>& xw0, std::vector<int8_t>& wrap,
                           const Vec3& u, PlaneSensors& sensors, const SimParams& prm,
                           const std::vector<size_t>& bounds);

}  // namespace bionicwear::dem
