#include "analytic/impact_chute.hpp"

#include <cmath>

#include "analytic/detail/checks.hpp"

namespace bionicwear::analytic {

using namespace detail;

ImpactChuteTrajectory impact_chute_trajectory(const ImpactChuteInputs& in) {
  check_positive_finite(in.belt_speed_m_s, "v_b");
  require(in.discharge_angle_rad >= 0.0 && in.discharge_angle_rad < kPi / 2.0, "tau0_deg",
          rad2deg(in.discharge_angle_rad), "must lie in [0, 90)");
  check_non_negative(in.x0_m, "x0");
  check_non_negative(in.h6_m, "h6");
  check_non_negative(in.pulley_radius_m, "r2");
  check_non_negative(in.e3_m, "e3");
  check_positive_finite(in.l3_m, "l3");
  check_positive_finite(in.gravity_m_s2, "g");
  ImpactChuteTrajectory t{};
  const double ct = std::cos(in.discharge_angle_rad), st = std::sin(in.discharge_angle_rad);
  t.e1_m = (in.pulley_radius_m + in.h6_m) * st;
  t.vpx_m_s = in.belt_speed_m_s * ct;
  t.vpy_m_s = in.gravity_m_s2 * (in.x0_m + t.e1_m) / t.vpx_m_s - in.belt_speed_m_s * st;
  require(t.vpy_m_s > 0.0, "x0", in.x0_m,
          fmt::format("the stream is still rising at the hood (v_py = {:.4g} m/s <= 0, Eq. 2.49)", t.vpy_m_s));
  t.impact_speed_m_s = std::hypot(t.vpx_m_s, t.vpy_m_s);
  t.theta2_rad = std::atan((in.h6_m + in.pulley_radius_m + in.e3_m) / in.l3_m);
  t.beta_rad = std::atan(t.vpx_m_s / t.vpy_m_s) - t.theta2_rad;
  require(t.beta_rad > 0.0 && t.beta_rad <= kPi / 2.0, "l3", in.l3_m,
          fmt::format("impact angle beta = {:.4g} deg outside (0, 90] (Eq. 2.51-2.52): the stream misses "
                      "the hood",
                      rad2deg(t.beta_rad)));
  return t;
}

HoodAttachment hood_attachment(double impact_speed_m_s, double beta_rad, double hood_radius_m, double theta_rad,
                               double gravity_m_s2) {
  check_positive_finite(impact_speed_m_s, "v");
  check_positive_finite(hood_radius_m, "R2");
  check_positive_finite(gravity_m_s2, "g");
  require(beta_rad >= 0.0 && beta_rad <= kPi / 2.0, "beta_deg", rad2deg(beta_rad), "must lie in [0, 90]");
  require(theta_rad >= 0.0 && theta_rad < kPi / 2.0, "theta_deg", rad2deg(theta_rad), "must lie in [0, 90)");
  HoodAttachment a{};
  a.speed_along_m_s = impact_speed_m_s * std::cos(beta_rad);
  const double v2_stay = gravity_m_s2 * hood_radius_m * std::cos(theta_rad);
  a.speed_to_stay_m_s = std::sqrt(v2_stay);
  a.margin_v2 = a.speed_along_m_s * a.speed_along_m_s / v2_stay - 1.0;
  return a;
}

}  // namespace bionicwear::analytic
