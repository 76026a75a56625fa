#include "analytic/abrasive_factors.hpp"

#include <cmath>

#include "analytic/detail/checks.hpp"

namespace bionicwear::analytic {

using namespace detail;

namespace {
void check_wall_angle(double t) {
  require(t >= 0.0 && t < kPi / 2.0, "theta_w_deg", rad2deg(t), "must lie in [0, 90)");
}
}  // namespace

double roberts_straight_factor(double p, double vs, double tw, double sl) {
  check_non_negative(p, "sigma_e");
  check_non_negative(vs, "v_s");
  check_wall_angle(tw);
  check_positive_finite(sl, "sigma_l");
  return p * vs * std::tan(tw) / sl;
}

double chute_normal_acceleration(double va, double r, double tl, double g) {
  check_non_negative(va, "v_a");
  check_non_negative(r, "R1");
  require(tl >= 0.0 && tl <= kPi / 2.0, "theta_L_deg", rad2deg(tl), "must lie in [0, 90]");
  check_positive_finite(g, "g");
  return (r > 0.0 ? va * va / r : 0.0) + g * std::sin(tl);
}

ChuteFactor roberts_chute_factor(double q, double va, double vs, double tw, double bc, double r, double tl,
                                 double g) {
  check_non_negative(q, "q_b");
  check_positive_finite(vs, "v_s");
  check_wall_angle(tw);
  check_positive_finite(bc, "B_c");
  ChuteFactor f{};
  f.normal_acceleration_m_s2 = chute_normal_acceleration(va, r, tl, g);
  f.factor = q * va * std::tan(tw) / (vs * bc) * f.normal_acceleration_m_s2;
  return f;
}

}  // namespace bionicwear::analytic
