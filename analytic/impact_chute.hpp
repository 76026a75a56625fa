#pragma once
// Curved impact chute (hood): stream trajectory from the head pulley to the
// impact point, thesis Eq. 2.49-2.52 (Fig. 2.19-2.20), and the mean impact
// forces of Eq. 7.1-7.3.
//
// Conventions (as printed): the belt discharges at speed v_b inclined tau0
// above the horizontal; after a horizontal travel x0 + e1 the stream has
// horizontal speed v_px = v_b cos tau0 and downward speed
//   v_py = g (x0 + e1)/(v_b cos tau0) - v_b sin tau0              (Eq. 2.49)
// with e1 = (r2 + h6) sin tau0 (Eq. 2.50).  The impact angle on the hood is
//   beta = atan(v_px/v_py) - theta2,  theta2 = atan((h6 + r2 + e3)/l3)  (2.51-2.52).
// The thesis gives r2, e1, e3 (Table 7.1), v_b and tau0 but not x0, h6 and
// l3; docs/analytic.md reconstructs them from its stated beta = 8.71 deg and
// the impact speed implied by its 37 N.

namespace bionicwear::analytic {

struct ImpactChuteInputs {
  double belt_speed_m_s = 5.5;       ///< v_b [m/s] > 0
  double discharge_angle_rad = 0.17453292519943295;  ///< tau0 [rad] (10 deg), in [0, 90) deg
  double x0_m = 2.1546;              ///< horizontal travel beyond e1 [m] (reconstructed)
  double h6_m = 0.1486;              ///< [m] (reconstructed from e1 = 0.13 m via Eq. 2.50)
  double pulley_radius_m = 0.6;      ///< r2 [m] (Table 7.1)
  double e3_m = 1.42;                ///< e3 [m] (Table 7.1)
  double l3_m = 1.7655;              ///< l3 [m] (reconstructed)
  double gravity_m_s2 = 9.81;        ///< g0 [m/s^2]
};

struct ImpactChuteTrajectory {
  double e1_m;             ///< Eq. 2.50
  double vpx_m_s;          ///< horizontal impact velocity
  double vpy_m_s;          ///< downward impact velocity
  double impact_speed_m_s; ///< Eq. 2.49
  double theta2_rad;       ///< Eq. 2.52
  double beta_rad;         ///< Eq. 2.51, impact angle on the hood
};

/// Throws InputError when the stream is still rising at the hood
/// (v_py <= 0) or misses it (beta <= 0 or > 90 deg).
ImpactChuteTrajectory impact_chute_trajectory(const ImpactChuteInputs& in);

/// Whether the stream stays on the hood after impact.  It runs on the
/// hood's concave underside, held on by its centripetal pressure against
/// the normal component of gravity: it stays on while
///   v^2 >= g R2 cos(theta)
/// (theta: the hood tangent below horizontal).  After impact at speed v and
/// angle beta it keeps at most v cos(beta) along the hood.
struct HoodAttachment {
  double speed_along_m_s;  ///< v cos(beta), the most the stream keeps along the hood
  double speed_to_stay_m_s;  ///< sqrt(g R2 cos theta)
  double margin_v2;        ///< (v cos beta)^2 / (g R2 cos theta) - 1; < 0: the stream leaves
};
/// `theta_rad` in [0, 90) deg, `beta_rad` in [0, 90] deg, speed and radius > 0.
HoodAttachment hood_attachment(double impact_speed_m_s, double beta_rad, double hood_radius_m, double theta_rad,
                               double gravity_m_s2 = 9.81);

}  // namespace bionicwear::analytic
