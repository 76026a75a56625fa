#include "dem/core/blowup.hpp"

#include <string>

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::dem {

void check_blowup(const Particles& P, const SimParams& prm, double time, int64_t step) {
  const size_t n = P.size();
  for (size_t i = 0; i < n; ++i) {
    if (!P.blowup[i]) continue;
    const int code = P.blowup[i];
    std::string cause;
    if (code == kBlowupNonFinite)
      cause = "non-finite position, velocity or force (numerical blow-up: time step too large for the "
              "stiffness, or particles inserted overlapping)";
    else if (code == kBlowupOverlap)
      cause = fmt::format("overlap above {} of the radius (time step too large, particles inserted "
                          "overlapping, or a wall moving into particles)",
                          prm.max_overlap_fraction);
    else
      cause = fmt::format("speed {:.4g} m/s above the bound {} m/s (blow-up: time step too large, "
                          "overlapping insertion, or a too strong body force)",
                          norm(P.v[i]), prm.max_speed);
    throw SimulationError(fmt::format("particle id {} (index {}) at t = {:.6g} s, step {}, position ({:.6g}, "
                                      "{:.6g}, {:.6g}) m: {}",
                                      P.id[i], i, time, step, P.x[i].x, P.x[i].y, P.x[i].z, cause));
  }
}

}  // namespace bionicwear::dem
