#include "studies/operating.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analytic/impact_chute.hpp"
#include "util/error.hpp"
#include "util/toml_reader.hpp"

namespace bionicwear::studies {

std::string to_string(Inlet i) { return i == Inlet::on_bottom ? "on_bottom" : "ballistic"; }
Inlet inlet_from_string(const std::string& key, const std::string& v) {
  if (v == "ballistic") return Inlet::ballistic;
  if (v == "on_bottom") return Inlet::on_bottom;
  throw bad_value(key, "'" + v + "'",
                  "one of ballistic (the box upstream on the stream's flight path, the thesis's factory), "
                  "on_bottom (the box on the bottom ending at first contact, particles along its tangent: "
                  "Roberts' entry)");
}
OperatingPoint s3_operating_point() { return OperatingPoint{}; }

OperatingPoint s4_operating_point() {
  OperatingPoint op;
  op.scenario = ChuteScenario::s4_impact;
  // Direction: the thesis's factory velocity (4.92, 1.40) m/s read downwards,
  // 15.88 deg below horizontal, which gives beta = 8.71 deg on the hood.
  // Speed: the stream's speed at the hood, 6.28 m/s, from the head-pulley
  // trajectory (Eq. 2.49-2.52, reconstructed in analytic::ImpactChuteInputs)
  // that also gives the thesis's 37 N (Eq. 7.2).  |(4.92, 1.40)| = 5.12 m/s
  // read as the speed at the hood gives 20 N in our DEM (EDEM: 30 N) and a
  // stream with only 2 % speed margin to stay on the hood's underside; at
  // 6.28 m/s our smooth hood gives the thesis's EDEM 30 / 14 N (docs/studies.md
  // "S4 reading").
  const double speed = analytic::impact_chute_trajectory(analytic::ImpactChuteInputs{}).impact_speed_m_s;
  const double dir = std::hypot(4.92, 1.40);
  op.inlet_vx_m_s = 4.92 * speed / dir;
  op.inlet_vz_m_s = -1.40 * speed / dir;
  // beta = 8.71 deg between the stream (15.88 deg below horizontal) and the
  // hood tangent => tangent 24.59 deg below horizontal at impact.
  op.first_contact_deg = std::atan2(1.40, 4.92) * 180.0 / M_PI + 8.71;
  op.factory_height_m = 0.1;
  // 45 mm across the stream: 100 t/h through the 0.1 m hood at 6.3 m/s is a
  // 20 % solid stream (at 5.1 m/s and 30 mm, 37 %, random insertion could
  // not place the feed: it delivered 80 %).
  op.factory_depth_m = 0.045;
  return op;
}

namespace {
/// The particle size distribution: radii_mm and mass_fractions.
void read_sizes(TomlReader& k, OperatingPoint& op) {
  std::vector<double> radii_mm;
  for (double r : op.radii_m) radii_mm.push_back(r * 1e3);
  const auto radii = k.numbers("radii_mm", radii_mm);
  op.radii_m.clear();
  for (double r : radii) {
    require(r > 0, k.path("radii_mm"), r, "radii must be > 0 (mm)");
    op.radii_m.push_back(r * 1e-3);
  }
  require(!op.radii_m.empty(), k.path("radii_mm"), "[]", "needs at least one radius (mm)");
  {
    const double dmax_mm = 2e3 * *std::max_element(op.radii_m.begin(), op.radii_m.end());
    const std::string rule = fmt::format("the factory box must be wider than the largest particle ({:g} mm)", dmax_mm);
    require(op.factory_height_m * 1e3 > dmax_mm, k.path("factory_height_mm"), op.factory_height_m * 1e3, rule);
    require(op.factory_depth_m * 1e3 > dmax_mm, k.path("factory_depth_mm"), op.factory_depth_m * 1e3, rule);
  }
  op.mass_fractions = k.numbers("mass_fractions", op.mass_fractions);
  if (op.mass_fractions.size() != op.radii_m.size())
    throw bad_value(k.path("mass_fractions"), op.mass_fractions.size(),
                    fmt::format("needs one fraction per radius ({})", op.radii_m.size()));
  double fsum = 0;
  for (double f : op.mass_fractions) {
    require(f >= 0, k.path("mass_fractions"), f, "fractions must be >= 0");
    fsum += f;
  }
  require(std::abs(fsum - 1) < 1e-6, k.path("mass_fractions"), fsum, "must sum to 1");
}
}  // namespace

void read_operating_point(TomlReader& k, ChuteScenario scenario, OperatingPoint& op) {
  op.feed_kg_s = k.number("feed_kg_s", op.feed_kg_s);
  auto v = k.numbers("inlet_velocity_m_s", {op.inlet_vx_m_s, op.inlet_vz_m_s});
  if (v.size() != 2) throw bad_value(k.path("inlet_velocity_m_s"), v.size(), "needs [horizontal, vertical] in m/s");
  op.inlet_vx_m_s = v[0];
  op.inlet_vz_m_s = v[1];
  op.first_contact_deg = k.number("first_contact_deg", op.first_contact_deg);
  op.factory_height_m = k.number("factory_height_mm", op.factory_height_m * 1e3) * 1e-3;
  op.factory_depth_m = k.number("factory_depth_mm", op.factory_depth_m * 1e3) * 1e-3;
  op.inlet = inlet_from_string(k.path("inlet"), k.string("inlet", to_string(op.inlet)));
  if (op.inlet == Inlet::on_bottom && scenario != ChuteScenario::s3_loading)
    throw bad_value(k.path("inlet"), "'on_bottom'",
                    "is for S3 (Roberts' entry on the loading chute's arc); the S4 stream's impact is the case");
  read_sizes(k, op);
  op.alpha_m2_n = k.number("alpha_m2_N", op.alpha_m2_n);
  op.eps_c_j_kg = k.number("eps_c_J_kg", op.eps_c_j_kg);
  op.eps_d_j_kg = k.number("eps_d_J_kg", op.eps_d_j_kg);
  op.ore_density = k.number("ore_density_kg_m3", op.ore_density);
  op.ore_shear_pa = k.number("ore_shear_modulus_Pa", op.ore_shear_pa);
  op.ore_poisson = k.number("ore_poisson", op.ore_poisson);
  op.e_pp = k.number("restitution_pp", op.e_pp);
  op.mu_pp = k.number("friction_pp", op.mu_pp);
  op.mur_pp = k.number("rolling_friction_pp", op.mur_pp);
  op.e_pw = k.number("restitution_pw", op.e_pw);
  op.mu_pw = k.number("friction_pw", op.mu_pw);
  op.mur_pw = k.number("rolling_friction_pw", op.mur_pw);
  require(op.feed_kg_s > 0, k.path("feed_kg_s"), op.feed_kg_s, "must be > 0 (kg/s)");
  require(op.alpha_m2_n > 0, k.path("alpha_m2_N"), op.alpha_m2_n, "must be > 0 (m^2/N)");
  require(op.eps_c_j_kg > 0, k.path("eps_c_J_kg"), op.eps_c_j_kg, "must be > 0 (J/kg)");
  require(op.eps_d_j_kg > 0, k.path("eps_d_J_kg"), op.eps_d_j_kg, "must be > 0 (J/kg)");
  require(op.e_pp > 0 && op.e_pp <= 1, k.path("restitution_pp"), op.e_pp, "must be in (0, 1]");
  require(op.e_pw > 0 && op.e_pw <= 1, k.path("restitution_pw"), op.e_pw, "must be in (0, 1]");
}

nlohmann::json operating_point_to_json(const OperatingPoint& op) {
  return {{"feed_kg_s", op.feed_kg_s},
          {"inlet_velocity_m_s", {op.inlet_vx_m_s, op.inlet_vz_m_s}},
          {"first_contact_deg", op.first_contact_deg},
          {"factory_height_m", op.factory_height_m},
          {"factory_depth_m", op.factory_depth_m},
          {"inlet", to_string(op.inlet)},
          {"radii_m", op.radii_m},
          {"mass_fractions", op.mass_fractions},
          {"ore", {op.ore_density, op.ore_shear_pa, op.ore_poisson}},
          {"steel", {op.steel_density, op.steel_shear_pa, op.steel_poisson}},
          {"alpha_m2_N", op.alpha_m2_n},
          {"eps_c_J_kg", op.eps_c_j_kg},
          {"eps_d_J_kg", op.eps_d_j_kg},
          {"pp", {op.e_pp, op.mu_pp, op.mur_pp}},
          {"pw", {op.e_pw, op.mu_pw, op.mur_pw}}};
}

}  // namespace bionicwear::studies
