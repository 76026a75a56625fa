#include "analytic/contact_models.hpp"

#include <cmath>

#include "analytic/detail/checks.hpp"

namespace bionicwear::analytic {

using namespace detail;

double youngs_modulus_from_shear(double shear_modulus_pa, double nu) {
  check_positive_finite(shear_modulus_pa, "shear_modulus_pa");
  check_poisson(nu, "poisson");
  return 2.0 * shear_modulus_pa * (1.0 + nu);
}

double effective_modulus(double e1, double nu1, double e2, double nu2) {
  check_positive(e1, "youngs1_pa");
  check_positive(e2, "youngs2_pa");
  check_poisson(nu1, "poisson1");
  check_poisson(nu2, "poisson2");
  const double c1 = std::isinf(e1) ? 0.0 : (1.0 - nu1 * nu1) / e1;
  const double c2 = std::isinf(e2) ? 0.0 : (1.0 - nu2 * nu2) / e2;
  require(c1 + c2 > 0.0, "youngs1_pa", e1, "at least one body must be elastic (finite modulus)");
  return 1.0 / (c1 + c2);
}

double effective_modulus_from_shear(double g1, double nu1, double g2, double nu2) {
  check_positive(g1, "shear1_pa");
  check_positive(g2, "shear2_pa");
  check_poisson(nu1, "poisson1");
  check_poisson(nu2, "poisson2");
  const double c1 = std::isinf(g1) ? 0.0 : (1.0 - nu1) / (2.0 * g1);
  const double c2 = std::isinf(g2) ? 0.0 : (1.0 - nu2) / (2.0 * g2);
  require(c1 + c2 > 0.0, "shear1_pa", g1, "at least one body must be elastic (finite modulus)");
  return 1.0 / (c1 + c2);
}

double effective_shear_modulus(double g1, double nu1, double g2, double nu2) {
  check_positive(g1, "shear1_pa");
  check_positive(g2, "shear2_pa");
  check_poisson(nu1, "poisson1");
  check_poisson(nu2, "poisson2");
  const double c1 = std::isinf(g1) ? 0.0 : (2.0 - nu1) / g1;
  const double c2 = std::isinf(g2) ? 0.0 : (2.0 - nu2) / g2;
  require(c1 + c2 > 0.0, "shear1_pa", g1, "at least one body must be elastic (finite modulus)");
  return 1.0 / (c1 + c2);
}

double effective_radius(double r1, double r2) {
  check_positive(r1, "radius1_m");
  check_positive(r2, "radius2_m");
  const double c = (std::isinf(r1) ? 0.0 : 1.0 / r1) + (std::isinf(r2) ? 0.0 : 1.0 / r2);
  require(c > 0.0, "radius1_m", r1, "two flat bodies have no Hertz contact radius");
  return 1.0 / c;
}

double effective_mass(double m1, double m2) {
  check_positive(m1, "mass1_kg");
  check_positive(m2, "mass2_kg");
  const double c = (std::isinf(m1) ? 0.0 : 1.0 / m1) + (std::isinf(m2) ? 0.0 : 1.0 / m2);
  require(c > 0.0, "mass1_kg", m1, "at least one body must have finite mass");
  return 1.0 / c;
}

double sphere_mass(double radius_m, double density) {
  check_positive_finite(radius_m, "radius_m");
  check_positive_finite(density, "density_kg_m3");
  return density * 4.0 / 3.0 * kPi * radius_m * radius_m * radius_m;
}

double rayleigh_time_step(double radius_m, double density, double shear_modulus_pa, double nu) {
  check_positive_finite(radius_m, "radius_m");
  check_positive_finite(density, "density_kg_m3");
  check_positive_finite(shear_modulus_pa, "shear_modulus_pa");
  check_poisson(nu, "poisson");
  return kPi * radius_m * std::sqrt(density / shear_modulus_pa) / (0.1631 * nu + 0.8766);
}

namespace {
void check_hertz(double m, double r, double e, double v) {
  check_positive_finite(m, "effective_mass_kg");
  check_positive_finite(r, "effective_radius_m");
  check_positive_finite(e, "effective_modulus_pa");
  check_positive_finite(v, "normal_speed_m_s");
}
}  // namespace

double hertz_contact_time(double m, double r, double e, double v) {
  check_hertz(m, r, e, v);
  return 2.87 * std::pow(m * m / (r * e * e * v), 0.2);
}

double hertz_max_overlap(double m, double r, double e, double v) {
  check_hertz(m, r, e, v);
  return std::pow(15.0 * m * v * v / (16.0 * e * std::sqrt(r)), 0.4);
}

HertzImpact hertz_impact(double m, double r, double e, double v) {
  HertzImpact h{};
  h.contact_time_s = hertz_contact_time(m, r, e, v);
  h.max_overlap_m = hertz_max_overlap(m, r, e, v);
  h.max_force_n = 4.0 / 3.0 * e * std::sqrt(r) * std::pow(h.max_overlap_m, 1.5);
  return h;
}

ImpactForces impulse_momentum_forces(double mass_kg, double speed, double beta, double e,
                                     double mu, double tc) {
  check_positive_finite(mass_kg, "mass_kg");
  check_non_negative(speed, "speed_m_s");
  check_half_open_range(beta, 0.0, kPi / 2.0, "impact_angle_rad");
  check_restitution(e, "restitution");
  check_non_negative(mu, "friction");
  check_positive_finite(tc, "contact_time_s");
  ImpactForces f{};
  f.normal_speed_in_m_s = speed * std::sin(beta);
  f.normal_speed_out_m_s = e * f.normal_speed_in_m_s;
  f.normal_impulse_n_s = mass_kg * (f.normal_speed_in_m_s + f.normal_speed_out_m_s);
  f.normal_force_n = f.normal_impulse_n_s / tc;
  f.tangential_force_n = mu * f.normal_force_n;
  return f;
}

StreamForces stream_impact_forces(double q, double speed, double beta, double e, double mu) {
  check_non_negative(q, "mass_flow_kg_s");
  check_non_negative(speed, "speed_m_s");
  check_half_open_range(beta, 0.0, kPi / 2.0, "impact_angle_rad");
  check_restitution(e, "restitution");
  check_non_negative(mu, "friction");
  StreamForces f{};
  f.normal_force_n = q * speed * std::sin(beta) * (1.0 + e);
  f.tangential_force_n = mu * f.normal_force_n;
  return f;
}

}  // namespace bionicwear::analytic
