#pragma once
// Time-step helpers: the Rayleigh step (thesis Eq. 5.17) and the stable
// limit the thesis found (187 % t_R, section 5.2.4).
#include <cmath>
#include <string>

#include <fmt/format.h>

#include "util/error.hpp"
#include "analytic/contact_models.hpp"

namespace bionicwear::dem {

/// Rayleigh time step [s], Eq. 5.17: t_R = pi r sqrt(rho/G) / (0.1631 nu + 0.8766)
/// (the analytic library's implementation, validated inputs).
inline double rayleigh_step(double radius_m, double density_kg_m3, double shear_modulus_pa, double poisson) {
  return analytic::rayleigh_time_step(radius_m, density_kg_m3, shear_modulus_pa, poisson);
}

/// Largest step the thesis found stable: 1.87 t_R.
constexpr double kMaxRayleighFraction = 1.87;

/// Throws InputError naming `key` when dt > 1.87 t_R unless `force`.
inline void check_time_step(double dt, double t_rayleigh, bool force, const std::string& key = "time.dt") {
  require(dt > 0 && std::isfinite(dt), key, dt, "must be > 0 (s)");
  if (!force && dt > kMaxRayleighFraction * t_rayleigh * (1 + 1e-9))
    throw bad_value(key, dt,
                    fmt::format("above the stable limit 187 % of the Rayleigh step t_R = {:.4g} s ({:.0f} % t_R); "
                                "set time.force_dt = true to run anyway",
                                t_rayleigh, 100 * dt / t_rayleigh));
}

}  // namespace bionicwear::dem
