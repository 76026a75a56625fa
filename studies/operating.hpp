#pragma once
// The operating point of a chute case (the stream, the ore, the wall
// steel, the contact pairs): the thesis's S3 and S4 points and the reader
// of a chute study's [operating] table or an optimisation's
// [[objective.operating]] entries.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "studies/fidelity.hpp"

namespace bionicwear {
class TomlReader;
}

namespace bionicwear::studies {

/// Where the factory box sits and how its particles start.
enum class Inlet {
  /// Upstream of first contact on the ballistic path that reaches it with
  /// the inlet velocity (the thesis's factory; the stream meets the bottom
  /// at the angle between the two).
  ballistic,
  /// On the bottom, ending at first contact: the particles start along the
  /// bottom's tangent at the inlet speed |v| — Roberts' entry condition (v0
  /// at theta0, no impact), which no falling stream can meet on a concave
  /// arc (docs/studies.md "Roberts' entry").
  on_bottom,
};
std::string to_string(Inlet i);
Inlet inlet_from_string(const std::string& key, const std::string& v);

/// Operating point and materials (thesis Tables 6.8, 7.1; SPEC §3).
struct OperatingPoint {
  ChuteScenario scenario = ChuteScenario::s3_loading;
  double feed_kg_s = 27.78;                 ///< whole chute (100 t/h)
  double inlet_vx_m_s = 0.2;                ///< along +x (flow)
  double inlet_vz_m_s = -5.33;              ///< vertical (S4: -1.72)
  double first_contact_deg = 28.36;         ///< S3: tangent angle from vertical; S4: hood tangent below horizontal
  double factory_height_m = 0.1;            ///< factory box extent along the stream
  double factory_depth_m = 0.04;            ///< factory box extent across the stream (in the x-z plane)
  Inlet inlet = Inlet::ballistic;           ///< where the box sits (on_bottom: along the bottom, depth off it)
  // particles (iron ore, Sishen)
  std::vector<double> radii_m{0.0015, 0.0025, 0.004};
  std::vector<double> mass_fractions{0.25, 0.35, 0.40};
  double ore_density = 4865, ore_shear_pa = 65e9, ore_poisson = 0.24;
  // wall (mild steel)
  double steel_density = 7932, steel_shear_pa = 78e9, steel_poisson = 0.30;
  double alpha_m2_n = 3.0e-13;              ///< sliding-wear coefficient
  double eps_c_j_kg = 1.3e7, eps_d_j_kg = 2.8e7;
  // contact pairs
  double e_pp = 0.45, mu_pp = 0.41, mur_pp = 0.22;
  double e_pw = 0.40, mu_pw = 0.46, mur_pw = 0.30;
};
OperatingPoint s3_operating_point();
OperatingPoint s4_operating_point();


/// Reads the operating keys of one TOML table over `op` (feed_kg_s,
/// inlet_velocity_m_s = [horizontal, vertical], first_contact_deg,
/// factory_height_mm, factory_depth_mm, inlet, radii_mm, mass_fractions,
/// alpha_m2_N, eps_c_J_kg, eps_d_J_kg, ore_density_kg_m3,
/// ore_shear_modulus_Pa, ore_poisson, restitution_pp/pw, friction_pp/pw,
/// rolling_friction_pp/pw; docs/studies.md) and checks them.  Errors name
/// the key by the checker's prefix (operating.feed_kg_s,
/// objective.operating[1].feed_kg_s).  Does not call k.finish(): a caller
/// may read keys of its own from the same table.
void read_operating_point(TomlReader& k, ChuteScenario scenario, OperatingPoint& op);
/// Every field (provenance, cache keys).
nlohmann::json operating_point_to_json(const OperatingPoint& op);

}  // namespace bionicwear::studies
