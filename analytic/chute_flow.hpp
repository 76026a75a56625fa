#pragma once
// Roberts' curved-chute flow and sliding-wear rate: thesis Eq. 2.41-2.46
// (chapter 2 form, kappa1/H_e, v0 at theta = 0) and Eq. 6.1-6.3 (chapter 6
// form, alpha_s,e, v0 at the first-contact angle theta0), with the feed
// velocity of Eq. 2.43-2.45.
//
// Angle convention (Roberts): theta is the slope of the chute tangent
// measured from the vertical, increasing down the curve; the bottom is an
// arc of radius R1.  Along the arc (ds = R1 dtheta) the stream obeys
//   d(v^2)/dtheta + 2 mu_e v^2 = 2 g R1 (cos theta - mu_e sin theta),
// whose solution is Eq. 6.2:
//   v^2(theta) = 2 g R1/(4 mu_e^2 + 1) [(1 - 2 mu_e^2) sin theta + 3 mu_e cos theta]
//                + Gamma exp(-2 mu_e theta),
// with Gamma from v(theta0) = v0 (Eq. 6.3).  Eq. 2.42 prints exp(-mu_e theta),
// which does not solve the ODE (the homogeneous solution is exp(-2 mu_e theta));
// Eq. 2.46 is the exact integral of the printed 2.42.  We use exp(-2 mu_e theta)
// everywhere and report the printed-2.42 value separately for comparison.
//
// Wear rate (Eq. 6.1 / 2.41):
//   Q = alpha q_b Int_{theta_start}^{theta_end} [v^2(theta) + R1 g sin theta] dtheta  [m^3/s]
// where alpha = kappa1/H_e [m^2/N].

namespace bionicwear::analytic {

/// One degree in radians.
inline constexpr double kDegree = 3.14159265358979323846 / 180.0;

struct ChuteFlowInputs {
  double radius_m = 2.0;             ///< R1 [m], radius of the curved bottom, > 0
  double friction = 0.47;            ///< mu_e [-], equivalent friction (Eq. 2.43), >= 0
  double entry_speed_m_s = 5.34;     ///< v0 [m/s] at theta0, >= 0
  double entry_angle_rad = 28.36 * kDegree;  ///< theta0 [rad] (S3: 28.36 deg), where v = v0
  double start_angle_rad = 35.34 * kDegree;  ///< theta_start [rad] (S3: 35.34 deg), >= theta0
  double end_angle_rad = 64.15 * kDegree;    ///< theta_end [rad] (S3: 64.15 deg), > theta_start
  double mass_flow_kg_s = 27.78;     ///< q_b [kg/s], >= 0
  double wear_coefficient_m2_n = 3.0e-13;  ///< alpha = kappa1/H_e [m^2/N], >= 0
  double gravity_m_s2 = 9.81;        ///< g [m/s^2], > 0
};

struct ChuteFlowResult {
  double gamma_m2_s2;          ///< Gamma of Eq. 6.3 [m^2/s^2]
  double integral_m2_s2;       ///< Int [v^2 + R1 g sin theta] dtheta [m^2/s^2]
  double wear_rate_m3_s;       ///< Q of Eq. 6.1, adaptive Gauss-Kronrod quadrature
  double wear_rate_closed_form_m3_s;  ///< same integral in closed form (check)
  double quadrature_error_m3_s;       ///< error estimate of the quadrature
  double wear_rate_eq_2_42_m3_s;      ///< Q with the printed exp(-mu theta) of Eq. 2.42
  double speed_start_m_s;      ///< v(theta_start)
  double speed_end_m_s;        ///< v(theta_end)
  double min_v2_m2_s2;         ///< minimum of v^2 on [theta0, theta_end]
};

/// Particular part of Eq. 6.2, 2 g R1/(4 mu^2+1)[(1-2 mu^2) sin t + 3 mu cos t] [m^2/s^2].
double chute_particular_v2(double radius_m, double friction, double gravity_m_s2, double theta_rad);

/// Gamma of Eq. 6.3 [m^2/s^2].
double chute_gamma(double radius_m, double friction, double gravity_m_s2, double entry_speed_m_s,
                   double entry_angle_rad);

/// v^2(theta) of Eq. 6.2 [m^2/s^2] (may be negative: the stream has stopped).
double chute_v2(double radius_m, double friction, double gravity_m_s2, double gamma_m2_s2,
                double theta_rad);

/// Full model.  Throws InputError (naming the parameter by its CLI name:
/// R1, mu_e, v0, theta0_deg, theta_start_deg, theta_end_deg, q_b, alpha, g)
/// on a negative radius/rate, angles outside [0, 90] deg or out of order,
/// or v^2 < 0 somewhere on [theta0, theta_end] (the stream stops).
ChuteFlowResult roberts_chute_wear(const ChuteFlowInputs& in);

/// Feed velocity, Eq. 2.44-2.45 (physics reading): a stream leaving the
/// feeder horizontally at v_x0 [m/s] reaches the chute after a horizontal
/// distance (h1 + r1) [m]; v_y0 = g (h1 + r1)/v_x0 and
/// v0 = sqrt(v_x0^2 + v_y0^2).  Eq. 2.45 as printed,
/// v_y0 = sqrt(v_x0^2 + g^2 (h1+r1)^2/v_x0^2), is already v0 (it would count
/// v_x0 twice if inserted into 2.44).
struct FeedVelocity {
  double vy0_m_s;
  double v0_m_s;
};
FeedVelocity chute_feed_velocity(double vx0_m_s, double distance_m, double gravity_m_s2);

/// Eq. 2.43: mu_e = mu_s (1 + varpi b1/B1) [-]; varpi (pressure ratio) in
/// [0.4, 0.6] per Roberts, accepted in [0, 1].
double equivalent_friction(double wall_friction, double pressure_ratio, double b1_m, double B1_m);

}  // namespace bionicwear::analytic
