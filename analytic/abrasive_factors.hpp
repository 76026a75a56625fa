#pragma once
// Roberts' relative abrasive-wear factors, thesis Eq. 2.12-2.15.  They rank
// operating conditions; they are not volumes.

namespace bionicwear::analytic {

/// Eq. 2.12, bins, silos and straight chutes:
///   f_a,s = sigma_e v_s tan(theta_w)/sigma_l
/// sigma_e [Pa] normal pressure, v_s [m/s] sliding speed, theta_w [rad] wall
/// friction angle in [0, pi/2), sigma_l [same unit as sigma_e x v_s / f]
/// linear wear factor > 0.
double roberts_straight_factor(double pressure_pa, double sliding_speed_m_s, double wall_friction_angle_rad,
                               double linear_wear_factor);

/// Eq. 2.14 (curved, R1 > 0) or 2.15 (straight, R1 = 0):
///   J_n = v_a^2/R1 + g sin(theta_L)   [m/s^2].
double chute_normal_acceleration(double stream_speed_m_s, double radius_m, double theta_l_rad,
                                 double gravity_m_s2);

/// Eq. 2.13, any chute profile: f_a,c = q_b v_a tan(theta_w) J_n/(v_s B_c).
struct ChuteFactor {
  double normal_acceleration_m_s2;
  double factor;
};
ChuteFactor roberts_chute_factor(double mass_flow_kg_s, double stream_speed_m_s, double sliding_speed_m_s,
                                 double wall_friction_angle_rad, double chute_width_m, double radius_m,
                                 double theta_l_rad, double gravity_m_s2);

}  // namespace bionicwear::analytic
