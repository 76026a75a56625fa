#pragma once
// Blow-up detection: the force loop and the drift flag a particle
// (Particles::blowup) on a non-finite state, an overlap above
// max_overlap_fraction of its radius or a speed above max_speed; the
// first flagged particle is reported in a SimulationError naming it, the
// time and the likely cause.
#include <cstdint>

#include "dem/core/particles.hpp"
#include "dem/core/sim_params.hpp"

namespace bionicwear::dem {

/// Throws SimulationError for the first flagged particle; returns when none is.
void check_blowup(const Particles& P, const SimParams& prm, double time, int64_t step);

}  // namespace bionicwear::dem
