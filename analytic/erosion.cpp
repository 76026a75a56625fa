#include "analytic/erosion.hpp"

#include <algorithm>
#include <cmath>

#include "analytic/detail/checks.hpp"

namespace bionicwear::analytic {

using namespace detail;

namespace {
void check_beta(double beta) {
  require(std::isfinite(beta) && beta > 0.0 && beta <= kPi / 2.0 + 1e-12, "beta_deg", rad2deg(beta),
          "impact angle must lie in (0, 90] deg");
}
void check_impact(double m, double v, double beta) {
  check_positive_finite(m, "m_p");
  check_non_negative(v, "v_p");
  check_beta(beta);
}
double compliance(double ep, double nup, double ee, double nue) {
  check_positive(ep, "E_p");
  check_positive(ee, "E_e");
  check_poisson(nup, "nu_p");
  check_poisson(nue, "nu_e");
  const double k = (std::isinf(ep) ? 0.0 : (1 - nup * nup) / ep) + (std::isinf(ee) ? 0.0 : (1 - nue * nue) / ee);
  require(k > 0.0, "E_p", ep, "at least one body must be elastic");
  return k;
}
double sq_pos(double x) { return x > 0.0 ? x * x : 0.0; }
}  // namespace

double finnie_contact_pressure(double rho, double ep, double nup, double ee, double nue, double v,
                               double beta) {
  check_positive_finite(rho, "rho_p");
  check_non_negative(v, "v_p");
  check_beta(beta);
  const double k = compliance(ep, nup, ee, nue);
  const double pi4 = kPi * kPi * kPi * kPi;
  return 2.0 / 3.0 * std::pow(40.0 * rho / pi4, 0.2) * std::pow(k, -0.8) *
         std::pow(std::max(0.0, v * std::cos(beta)), 0.4);
}

FinnieResult finnie_cutting(double m, double v, double beta, double c0, double psi, double ph) {
  check_impact(m, v, beta);
  check_positive_finite(c0, "C0");
  check_positive_finite(psi, "psi");
  check_non_negative(ph, "P_h");
  // P_h of Eq. 2.21 vanishes at normal incidence, where cutting vanishes too.
  require(ph > 0.0 || std::cos(beta) < 1e-9, "P_h", ph, "must be > 0 below 90 deg");
  FinnieResult r{};
  if (!(ph > 0.0)) {
    r.beta0_rad = std::atan(c0 / 6.0);
    return r;
  }
  r.beta0_rad = std::atan(c0 / 6.0);
  const double s = std::sin(beta), c = std::cos(beta);
  if (beta <= r.beta0_rad)
    r.zeta_per_pa = 2.0 / (ph * psi * c0) * (std::sin(2.0 * beta) - 6.0 / c0 * s * s);
  else
    r.zeta_per_pa = c * c / (3.0 * ph * psi);
  r.zeta_per_pa = std::max(0.0, r.zeta_per_pa);
  r.volume_m3 = 0.5 * m * v * v * r.zeta_per_pa;
  return r;
}

FinnieResult finnie_inertia_cutting(double m, double v, double beta, double c0, double c1, double ratio,
                                    double ph) {
  check_impact(m, v, beta);
  check_positive_finite(c0, "C0");
  check_non_negative(c1, "C1");
  check_non_negative(ratio, "inertia_ratio");
  check_non_negative(ph, "P_h");
  require(ph > 0.0 || std::cos(beta) < 1e-9, "P_h", ph, "must be > 0 below 90 deg");
  const double k = 1.0 + ratio;
  FinnieResult r{};
  r.beta0_rad = std::atan(c0 / (2.0 * k));
  if (!(ph > 0.0)) return r;
  const double s = std::sin(beta), c = std::cos(beta);
  if (beta <= r.beta0_rad)
    r.zeta_per_pa = c1 / (ph * c0) * (std::sin(2.0 * beta) - 2.0 * k / c0 * s * s);
  else
    r.zeta_per_pa = c1 * c * c / (2.0 * ph * k);
  r.zeta_per_pa = std::max(0.0, r.zeta_per_pa);
  r.volume_m3 = 0.5 * m * v * v * r.zeta_per_pa;
  return r;
}

BitterConstants bitter_constants(double rho, double y, double ep, double nup, double ee, double nue,
                                 double g) {
  check_positive_finite(rho, "rho_p");
  check_positive_finite(y, "Y_e");
  check_positive_finite(g, "g");
  const double k = compliance(ep, nup, ee, nue);
  BitterConstants b{};
  b.c2 = 0.288 / (g * y) * std::pow(rho / y, 0.25);
  b.c3 = 0.82 * g * y * y * std::pow(y / rho, 0.25) * k;
  b.elastic_speed_m_s = kPi * kPi / (200.0 * std::sqrt(10.0)) * std::pow(1.59 * y, 2.5) *
                        std::sqrt(1.0 / rho) * k * k;
  return b;
}

double bitter_deformation(double m, double v, double beta, double ve, double eps_d) {
  check_impact(m, v, beta);
  check_non_negative(ve, "v_e");
  check_positive_finite(eps_d, "eps_d");
  return m * sq_pos(v * std::sin(beta) - ve) / (2.0 * eps_d);
}

namespace {
double bitter_low(double m, double v, double beta, const BitterConstants& c, double eps_c) {
  const double vs = v * std::sin(beta);
  if (vs <= c.elastic_speed_m_s) return 0.0;
  const double a = c.c2 * sq_pos(vs - c.elastic_speed_m_s) / std::sqrt(vs);
  return std::max(0.0, 2.0 * m * a * (v * std::cos(beta) - a * eps_c));
}
double bitter_high(double m, double v, double beta, const BitterConstants& c, double eps_c) {
  const double vs = v * std::sin(beta), cb = std::cos(beta);
  const double d = std::max(0.0, vs - c.elastic_speed_m_s);
  return std::max(0.0, m * (v * v * cb * cb - c.c3 * std::pow(d, 1.5)) / (2.0 * eps_c));
}
}  // namespace

BitterResult bitter_wear(double m, double v, double beta, const BitterConstants& c, double eps_c,
                         double eps_d, double beta0) {
  check_impact(m, v, beta);
  check_positive_finite(eps_c, "eps_c");
  check_positive_finite(eps_d, "eps_d");
  BitterResult r{};
  if (beta0 > 0.0) {
    check_beta(beta0);
    r.beta0_rad = beta0;
  } else {
    // Auto: Bitter's transition, where the particle's horizontal speed is used
    // up, v cos b0 = 2 eps_c C2 (v sin b0 - v_e)^2/sqrt(v sin b0).  There
    // 2.24a and 2.24b meet tangentially up to the elastic term of 2.24b,
    // m C3 (v sin b0 - v_e)^1.5/(2 eps_c).  h decreases from v (b = 0) to
    // -2 eps_c a(90 deg) < 0, so the root is unique; with v <= v_e there is
    // no plastic contact and b0 = 90 deg.
    const auto h = [&](double b) {
      const double vs = v * std::sin(b);
      const double a = vs > c.elastic_speed_m_s ? c.c2 * sq_pos(vs - c.elastic_speed_m_s) / std::sqrt(vs) : 0.0;
      return v * std::cos(b) - 2.0 * eps_c * a;
    };
    if (!(v > c.elastic_speed_m_s) || h(kPi / 2.0) >= 0.0) {
      r.beta0_rad = kPi / 2.0;
    } else {
      double lo = 0.0, hi = kPi / 2.0;
      for (int it = 0; it < 200; ++it) {
        const double mid = 0.5 * (lo + hi);
        (h(mid) > 0.0 ? lo : hi) = mid;
      }
      r.beta0_rad = 0.5 * (lo + hi);
    }
  }
  r.cutting_low_m3 = bitter_low(m, v, beta, c, eps_c);
  r.cutting_high_m3 = bitter_high(m, v, beta, c, eps_c);
  r.cutting_m3 = beta <= r.beta0_rad ? r.cutting_low_m3 : r.cutting_high_m3;
  r.deformation_m3 = bitter_deformation(m, v, beta, c.elastic_speed_m_s, eps_d);
  r.total_m3 = r.cutting_m3 + r.deformation_m3;
  return r;
}

NeilsonGilchristResult neilson_gilchrist(double m, double v, double beta, double k0, double eps_c,
                                         double eps_d, double ve) {
  check_non_negative(m, "m_p");
  check_non_negative(v, "v_p");
  check_beta(beta);
  require(k0 >= 1.0 && std::isfinite(k0), "k0", k0, "must be >= 1 (beta0 = 90 deg/k0 <= 90 deg)");
  check_positive_finite(eps_c, "eps_c");
  check_positive_finite(eps_d, "eps_d");
  check_non_negative(ve, "v_e");
  NeilsonGilchristResult r{};
  r.beta0_rad = kPi / 2.0 / k0;
  const double c = std::cos(beta);
  const double base = m * v * v * c * c / (2.0 * eps_c);
  r.cutting = beta <= r.beta0_rad ? base * std::sin(k0 * beta) : base;
  r.deformation = m * sq_pos(v * std::sin(beta) - ve) / (2.0 * eps_d);
  r.total = r.cutting + r.deformation;
  return r;
}

double oflynn_wear(double m, double v, double beta, double eta1, double eps_d, double kc, double kd) {
  check_impact(m, v, beta);
  check_positive_finite(eta1, "eta1");
  check_positive_finite(eps_d, "eps_d");
  check_non_negative(kc, "kappa_c");
  check_non_negative(kd, "kappa_d");
  const double c = std::cos(beta), s = std::sin(beta);
  return m * v * v / (eta1 * eps_d) * (kc * c * c * c * c + kd * s * s);
}

double mbabazi_wear(double m, double v, double beta, double eta2, double rho, double h) {
  check_impact(m, v, beta);
  check_non_negative(eta2, "eta2");
  check_positive_finite(rho, "rho_p");
  check_positive_finite(h, "H_e");
  const double s = std::sin(beta);
  return eta2 * m * std::sqrt(rho) * v * v * v * s * s * s / std::pow(h, 1.5);
}

double fatigue90_wear(double m, double v, double eta3, double rho, double eps_crit, double h) {
  check_positive_finite(m, "m_p");
  check_non_negative(v, "v_p");
  check_non_negative(eta3, "eta3");
  check_positive_finite(rho, "rho_p");
  check_positive_finite(eps_crit, "eps_C");
  check_positive_finite(h, "H_e");
  return eta3 * m * std::sqrt(rho) * v * v * v / (eps_crit * eps_crit * std::pow(h, 1.5));
}

ConveyorLoadingFactor conveyor_loading_factor(double mu, double rho, double v, double beta) {
  check_non_negative(mu, "mu_b");
  check_positive_finite(rho, "rho_b");
  check_non_negative(v, "v_p");
  check_beta(beta);
  ConveyorLoadingFactor f{};
  f.vx_m_s = v * std::cos(beta);
  f.vy_m_s = v * std::sin(beta);
  f.factor = mu * f.vx_m_s * rho * f.vy_m_s * f.vy_m_s;
  f.factor_printed = rho * v * v * v * mu * std::sin(beta) * std::cos(beta) * std::cos(beta);
  return f;
}

BrittleImpactExponents brittle_impact_exponents(int row) {
  switch (row) {
    case 1: return {4.0 / 5.0, 6.0 / 5.0, 12.0 / 5.0, 1.0 / 2.0, 3.0 / 2.0, 2.0 / 5.0, 0.0};
    case 2: return {0.0, 7.0 / 6.0, 7.0 / 3.0, 1.0 / 6.0, 1.0, 0.0, 5.0 / 4.0};
    case 3: return {0.0, 11.0 / 9.0, 22.0 / 9.0, 1.0 / 9.0, 4.0 / 3.0, 0.0, 0.0};
    default: throw bad_value("exponent_set", row, "Table 2.3 has rows 1, 2, 3");
  }
}

double brittle_impact_wear(int row, double chi, double ge, double m, double v, double h, double kic,
                           double d, double e) {
  const auto x = brittle_impact_exponents(row);
  check_non_negative(chi, "chi");
  check_positive_finite(ge, "G_e");
  check_positive_finite(m, "m_p");
  check_non_negative(v, "v_p");
  check_positive_finite(h, "H_e");
  check_positive_finite(kic, "K_IC");
  check_positive_finite(d, "d_p");
  check_positive_finite(e, "E_e");
  return chi * std::pow(ge, x.k) * std::pow(m, x.l) * std::pow(v, x.n) * std::pow(h, x.p) /
         (std::pow(kic, x.q) * std::pow(d, x.r)) * std::pow(e / h, x.s);
}

ErosionFactors identify_erosion_factors(double rho_e, double m, double v90, double loss90, double v,
                                        double beta, double loss, double ve) {
  check_positive_finite(rho_e, "rho_e");
  check_positive_finite(m, "m_b");
  check_positive_finite(v90, "v_90");
  check_positive_finite(loss90, "W_M90");
  check_positive_finite(v, "v_p");
  check_beta(beta);
  check_positive_finite(loss, "W_Me");
  check_non_negative(ve, "v_e");
  require(v90 > ve, "v_90", v90, fmt::format("must exceed v_e ({}) for deformation wear", ve));
  ErosionFactors f{};
  f.eps_d_j_m3 = rho_e * m * (v90 - ve) * (v90 - ve) / (2.0 * loss90);
  f.deformation_loss_kg = rho_e * m * sq_pos(v * std::sin(beta) - ve) / (2.0 * f.eps_d_j_m3);
  require(loss > f.deformation_loss_kg, "W_Me", loss,
          fmt::format("must exceed the deformation part {} kg predicted by Eq. 2.29", f.deformation_loss_kg));
  const double c = std::cos(beta);
  f.eps_c_j_m3 = rho_e * m * v * v * c * c / (2.0 * (loss - f.deformation_loss_kg));
  f.eps_c_printed_cos_j_m3 = rho_e * m * v * v * c / (2.0 * (loss - f.deformation_loss_kg));
  return f;
}

}  // namespace bionicwear::analytic
