#pragma once
// Operating points read from TOML (a chute study's [operating] table, an
// optimisation's [[objective.operating]] entries) and the blockage rule of
// a chute case (docs/optimize.md "Robust objectives").
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "studies/chute_case.hpp"

namespace bionicwear::studies {

/// Reads the operating keys of one TOML table over `op` (feed_kg_s,
/// inlet_velocity_m_s = [horizontal, vertical], first_contact_deg,
/// factory_height_mm, factory_depth_mm, inlet, radii_mm, mass_fractions,
/// alpha_m2_N, eps_c_J_kg, eps_d_J_kg, ore_density_kg_m3,
/// ore_shear_modulus_Pa, ore_poisson, restitution_pp/pw, friction_pp/pw,
/// rolling_friction_pp/pw; docs/studies.md) and checks them.  Errors name
/// the key by the checker's prefix (operating.feed_kg_s,
/// objective.operating[1].feed_kg_s).  Does not call k.finish(): a caller
/// may read keys of its own from the same table.
void read_operating_point(TomlReader& k, Scenario scenario, OperatingPoint& op);
/// Every field (provenance, cache keys).
nlohmann::json operating_point_to_json(const OperatingPoint& op);

/// The blockage rule's value g (> 0: blocked) and, when blocked, why.
struct BlockageCheck {
  double g = 0;
  std::optional<std::string> reason;
};
/// A chute case is blocked when
///  * its outlet carried less than (1 - tol) x `feed_kg_s` over the window
///    (the outlet and the feed in the case's units: the slice's), or
///  * it never became steady and its hold-up (particles in the chute) still
///    grows over the last quarter of the series by more than tol of its mean
///    (least-squares trend over that stretch).
/// g = the larger of (1 - tol) - outlet / feed and, unsteady, growth - tol.
BlockageCheck blockage_check(const ChuteCaseResult& r, double feed_kg_s, double tol);
/// The reason a case is blocked, or nothing when it flows.
std::optional<std::string> blockage_reason(const ChuteCaseResult& r, double feed_kg_s, double tol);
/// Relative growth of the hold-up over the last quarter of the series (at
/// least three samples; 0 with fewer): trend x span / mean particles.
double holdup_growth(const ChuteCaseResult& r);

}  // namespace bionicwear::studies
