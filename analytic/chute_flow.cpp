#include "analytic/chute_flow.hpp"

#include <algorithm>
#include <cmath>

#include "analytic/detail/checks.hpp"
#include "analytic/detail/quadrature.hpp"

namespace bionicwear::analytic {

using namespace detail;

double chute_particular_v2(double r, double mu, double g, double t) {
  return 2.0 * g * r / (4.0 * mu * mu + 1.0) *
         ((1.0 - 2.0 * mu * mu) * std::sin(t) + 3.0 * mu * std::cos(t));
}

double chute_gamma(double r, double mu, double g, double v0, double t0) {
  return (v0 * v0 - chute_particular_v2(r, mu, g, t0)) * std::exp(2.0 * mu * t0);
}

double chute_v2(double r, double mu, double g, double gamma, double t) {
  return chute_particular_v2(r, mu, g, t) + gamma * std::exp(-2.0 * mu * t);
}

namespace {
// Int_a^b [P(t) + G exp(-k t) + R g sin t] dt for P of Eq. 6.2.
double closed_integral(double r, double mu, double g, double gamma, double k, double a, double b) {
  const double c = 2.0 * g * r / (4.0 * mu * mu + 1.0);
  const double A = c * (1.0 - 2.0 * mu * mu), B = c * 3.0 * mu;
  const double hom = k > 0.0 ? gamma * (std::exp(-k * a) - std::exp(-k * b)) / k : gamma * (b - a);
  return (A + r * g) * (std::cos(a) - std::cos(b)) + B * (std::sin(b) - std::sin(a)) + hom;
}
}  // namespace

ChuteFlowResult roberts_chute_wear(const ChuteFlowInputs& in) {
  check_positive_finite(in.radius_m, "R1");
  check_non_negative(in.friction, "mu_e");
  check_non_negative(in.entry_speed_m_s, "v0");
  check_non_negative(in.mass_flow_kg_s, "q_b");
  check_non_negative(in.wear_coefficient_m2_n, "alpha");
  check_positive_finite(in.gravity_m_s2, "g");
  const double t0 = in.entry_angle_rad, ta = in.start_angle_rad, tb = in.end_angle_rad;
  const auto deg = [](double t) { return fmt::format("{:.10g}", rad2deg(t)); };
  const auto angle = [&](double t, const char* key) {
    require(std::isfinite(t) && t >= 0.0 && t <= kPi / 2.0 + 1e-12, key, deg(t),
            "slope angle from the vertical must lie in [0, 90] deg");
  };
  angle(t0, "theta0_deg");
  angle(ta, "theta_start_deg");
  angle(tb, "theta_end_deg");
  require(ta >= t0, "theta_start_deg", deg(ta),
          fmt::format("must be >= theta0_deg ({}): the stream reaches the chute at theta0",
                      deg(t0)));
  require(tb > ta, "theta_end_deg", deg(tb),
          fmt::format("must be > theta_start_deg ({})", deg(ta)));

  const double r = in.radius_m, mu = in.friction, g = in.gravity_m_s2;
  ChuteFlowResult res{};
  // Inputs whose squares or exponentials overflow the double range (v0 =
  // 1e200: v0^2 = inf) make Gamma and the integrand inf/NaN: refuse them
  // naming the input, before the quadrature sees them.
  require(std::isfinite(std::exp(2.0 * mu * kPi)), "mu_e", mu, "exp(2 mu_e pi) overflows the double range (rule: mu_e <= 112)");
  require(std::isfinite(in.entry_speed_m_s * in.entry_speed_m_s * std::exp(2.0 * mu * kPi)), "v0",
          in.entry_speed_m_s,
          fmt::format("v0^2 exp(2 mu_e pi) overflows the double range (mu_e = {}); rule: v0^2 exp(2 mu_e pi) <= "
                      "1.8e308",
                      mu));
  require(std::isfinite(2.0 * g * r * (1.0 + 3.0 * mu) * (4.0 * mu * mu + 1.0) * std::exp(2.0 * mu * kPi)), "R1", r,
          fmt::format("R1 g (with g = {}, mu_e = {}) overflows the double range", g, mu));
  res.gamma_m2_s2 = chute_gamma(r, mu, g, in.entry_speed_m_s, t0);
  require(std::isfinite(res.gamma_m2_s2), "v0", in.entry_speed_m_s,
          "gives a non-finite Gamma (Eq. 6.3): the inputs overflow the double range");
  const auto v2 = [&](double t) { return chute_v2(r, mu, g, res.gamma_m2_s2, t); };

  // The stream must keep moving from first contact to the end of the zone.
  res.min_v2_m2_s2 = v2(t0);
  double t_min = t0;
  constexpr int kSamples = 4000;
  for (int i = 1; i <= kSamples; ++i) {
    const double t = t0 + (tb - t0) * i / kSamples;
    const double v = v2(t);
    if (v < res.min_v2_m2_s2) {
      res.min_v2_m2_s2 = v;
      t_min = t;
    }
  }
  if (res.min_v2_m2_s2 < 0.0) {
    throw bad_value("v0", in.entry_speed_m_s,
                    fmt::format("v^2 of Eq. 6.2 turns negative ({:.4g} m^2/s^2) at theta = {:.3f} deg "
                                "before theta_end_deg = {} (the stream stops on the chute; raise v0 "
                                "or lower mu_e)",
                                res.min_v2_m2_s2, rad2deg(t_min), deg(tb)));
  }

  const auto integrand = [&](double t) { return v2(t) + r * g * std::sin(t); };
  const auto q = integrate_adaptive(integrand, ta, tb, 1e-13, 1e-14);
  const double scale = in.wear_coefficient_m2_n * in.mass_flow_kg_s;
  res.integral_m2_s2 = q.value;
  res.wear_rate_m3_s = scale * q.value;
  res.quadrature_error_m3_s = scale * q.error_estimate;
  res.wear_rate_closed_form_m3_s =
      scale * closed_integral(r, mu, g, res.gamma_m2_s2, 2.0 * mu, ta, tb);

  // Printed Eq. 2.42: exp(-mu theta) with the same v(theta0) = v0.
  const double gamma_printed =
      (in.entry_speed_m_s * in.entry_speed_m_s - chute_particular_v2(r, mu, g, t0)) * std::exp(mu * t0);
  res.wear_rate_eq_2_42_m3_s = scale * closed_integral(r, mu, g, gamma_printed, mu, ta, tb);

  res.speed_start_m_s = std::sqrt(std::max(0.0, v2(ta)));
  res.speed_end_m_s = std::sqrt(std::max(0.0, v2(tb)));
  return res;
}

FeedVelocity chute_feed_velocity(double vx0, double distance, double g) {
  check_positive_finite(vx0, "vx0");
  check_non_negative(distance, "h1_plus_r1");
  check_positive_finite(g, "g");
  FeedVelocity f{};
  f.vy0_m_s = g * distance / vx0;
  f.v0_m_s = std::hypot(vx0, f.vy0_m_s);
  return f;
}

double equivalent_friction(double mu_s, double varpi, double b1, double B1) {
  check_non_negative(mu_s, "mu_s");
  check_closed_range(varpi, 0.0, 1.0, "varpi");
  check_non_negative(b1, "b1");
  check_positive_finite(B1, "B1");
  return mu_s * (1.0 + varpi * b1 / B1);
}

}  // namespace bionicwear::analytic
