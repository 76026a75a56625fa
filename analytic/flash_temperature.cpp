#include "analytic/flash_temperature.hpp"

#include <array>
#include <cmath>

#include "analytic/detail/checks.hpp"

namespace bionicwear::analytic {

using namespace detail;

double flash_xi(double pe) {
  static constexpr std::array<double, 6> p{0.1, 0.2, 0.5, 1.0, 2.0, 5.0};
  static constexpr std::array<double, 6> xi{0.85, 0.83, 0.75, 0.66, 0.57, 0.44};
  require(pe >= p.front() && pe <= p.back(), "Pi", pe, "Table 4.2 covers 0.1 <= Pi <= 5");
  for (std::size_t i = 1; i < p.size(); ++i)
    if (pe <= p[i]) return xi[i - 1] + (xi[i] - xi[i - 1]) * (pe - p[i - 1]) / (p[i] - p[i - 1]);
  return xi.back();
}

FlashTemperatureResult flash_temperature(const FlashTemperatureInputs& in) {
  const auto body = [](const ThermalBody& b, const char* rho, const char* h, const char* k) {
    check_positive_finite(b.density_kg_m3, rho);
    check_positive_finite(b.specific_heat_j_kg_k, h);
    check_positive_finite(b.conductivity_w_m_k, k);
  };
  body(in.particle, "rho_p", "h_p", "k_p");
  body(in.disk, "rho_d", "h_d", "k_d");
  check_non_negative(in.friction, "mu_s");
  check_non_negative(in.normal_force_n, "F_n");
  check_positive_finite(in.sliding_speed_m_s, "v_s");
  check_positive_finite(in.contact_radius_m, "a1");
  require(in.xi >= 0.0 && in.xi <= 1.0, "xi", in.xi, "must lie in [0, 1] (0 = interpolate Table 4.2)");
  FlashTemperatureResult r{};
  const double a = in.contact_radius_m, v = in.sliding_speed_m_s;
  r.contact_area_m2 = kPi * a * a;
  r.heat_flux_w_m2 = in.friction * in.normal_force_n * v / r.contact_area_m2;
  const auto peclet = [&](const ThermalBody& b) {
    return v * a * b.density_kg_m3 * b.specific_heat_j_kg_k / (2.0 * b.conductivity_w_m_k);
  };
  const auto t0 = [&](const ThermalBody& b) {
    return kPi * r.heat_flux_w_m2 / (b.density_kg_m3 * b.specific_heat_j_kg_k * v);
  };
  r.peclet_particle = peclet(in.particle);
  r.t0_particle_k = t0(in.particle);
  r.rise_particle_k = 0.5 * r.peclet_particle * r.t0_particle_k;
  r.peclet_disk = peclet(in.disk);
  r.t0_disk_k = t0(in.disk);
  require(r.peclet_disk <= 5.0, "v_s", v,
          fmt::format("disk Peclet number Pi = {:.4g} > 5 lies outside Eq. 4.15 / Table 4.2", r.peclet_disk));
  if (r.peclet_disk < 0.1)
    r.xi_disk = 1.0;
  else
    r.xi_disk = in.xi > 0.0 ? in.xi : flash_xi(r.peclet_disk);
  r.rise_disk_k = 0.5 * r.xi_disk * r.peclet_disk * r.t0_disk_k;
  r.rise_contact_k = (r.rise_particle_k > 0.0 && r.rise_disk_k > 0.0)
                         ? 1.0 / (1.0 / r.rise_particle_k + 1.0 / r.rise_disk_k)
                         : 0.0;
  return r;
}

}  // namespace bionicwear::analytic
