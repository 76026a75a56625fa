#include "studies/operating.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/error.hpp"
#include "optimize/evaluator.hpp"

namespace bionicwear::studies {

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

void read_operating_point(TomlReader& k, Scenario scenario, OperatingPoint& op) {
  op.feed_kg_s = k.number("feed_kg_s", op.feed_kg_s);
  auto v = k.numbers("inlet_velocity_m_s", {op.inlet_vx_m_s, op.inlet_vz_m_s});
  if (v.size() != 2) throw bad_value(k.path("inlet_velocity_m_s"), v.size(), "needs [horizontal, vertical] in m/s");
  op.inlet_vx_m_s = v[0];
  op.inlet_vz_m_s = v[1];
  op.first_contact_deg = k.number("first_contact_deg", op.first_contact_deg);
  op.factory_height_m = k.number("factory_height_mm", op.factory_height_m * 1e3) * 1e-3;
  op.factory_depth_m = k.number("factory_depth_mm", op.factory_depth_m * 1e3) * 1e-3;
  op.inlet = inlet_from_string(k.path("inlet"), k.string("inlet", to_string(op.inlet)));
  if (op.inlet == Inlet::on_bottom && scenario != Scenario::s3_loading)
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

double holdup_growth(const ChuteCaseResult& r) {
  const auto& s = r.series;
  if (s.size() < 3) return 0.0;
  const double t_end = s.back().t, t0 = s.front().t;
  const double from = t_end - 0.25 * (t_end - t0);
  std::size_t first = s.size();
  while (first > 0 && s[first - 1].t >= from) --first;
  first = std::min(first, s.size() - 3);  // at least three samples
  const double n = static_cast<double>(s.size() - first);
  double mt = 0, mp = 0;
  for (std::size_t i = first; i < s.size(); ++i) {
    mt += s[i].t;
    mp += static_cast<double>(s[i].particles);
  }
  mt /= n;
  mp /= n;
  double stt = 0, stp = 0;
  for (std::size_t i = first; i < s.size(); ++i) {
    stt += (s[i].t - mt) * (s[i].t - mt);
    stp += (s[i].t - mt) * (static_cast<double>(s[i].particles) - mp);
  }
  if (stt <= 0 || mp <= 0) return 0.0;
  return stp / stt * (t_end - s[first].t) / mp;
}

BlockageCheck blockage_check(const ChuteCaseResult& r, double feed_kg_s, double tol) {
  BlockageCheck b;
  const double fraction = feed_kg_s > 0 ? r.outlet_rate_kg_s / feed_kg_s : 0.0;
  b.g = (1.0 - tol) - fraction;
  std::vector<std::string> why;
  if (!std::isfinite(fraction) || b.g > 0)
    why.push_back(fmt::format("outlet {:.4g} kg/s is {:.1f} % of the feed {:.4g} kg/s (below {:.1f} %)",
                              r.outlet_rate_kg_s, 100.0 * fraction, feed_kg_s, 100.0 * (1.0 - tol)));
  if (!std::isfinite(fraction)) b.g = 1.0;
  if (!r.steady) {
    const double growth = holdup_growth(r);
    b.g = std::max(b.g, growth - tol);
    if (growth > tol)
      why.push_back(fmt::format("not steady by the end of the cap and the hold-up still grows ({:+.1f} % over the "
                                "last quarter of the run, above {:.1f} %)",
                                100.0 * growth, 100.0 * tol));
  }
  if (!why.empty()) b.reason = fmt::format("{}", fmt::join(why, "; "));
  return b;
}

std::optional<std::string> blockage_reason(const ChuteCaseResult& r, double feed_kg_s, double tol) {
  return blockage_check(r, feed_kg_s, tol).reason;
}

}  // namespace bionicwear::studies
