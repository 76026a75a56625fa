#pragma once
// Closed-form contact mechanics used to set up and verify the DEM:
// Hertz effective quantities (thesis Table 5.2), the Rayleigh time step
// (Eq. 5.17), the Hertz head-on elastic contact time and peak overlap
// (Eq. 5.20) and impulse-momentum mean impact forces (Eq. 5.21-5.23,
// 7.1-7.3).
//
// All functions are pure, take SI inputs (names carry the unit) and throw
// bionicwear::InputError ("KEY = VALUE: RULE") on inputs outside the
// physical domain.  Nothing here keeps state.
#include <limits>

namespace bionicwear::analytic {

/// Young's modulus [Pa] from shear modulus G [Pa] and Poisson ratio nu [-]:
/// E = 2 G (1 + nu).  @pre G > 0, -1 < nu < 0.5.
double youngs_modulus_from_shear(double shear_modulus_pa, double poisson);

/// Hertz effective (contact) modulus E* [Pa] of two bodies (Table 5.2):
///   1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2.
/// Pass E2 = +infinity for a rigid counter-body.
double effective_modulus(double youngs1_pa, double poisson1, double youngs2_pa, double poisson2);

/// Same from shear moduli [Pa]: 1/E* = (1 - nu1)/(2 G1) + (1 - nu2)/(2 G2)
/// (the form printed in Table 5.2; identical to the one above).
/// Iron ore (65 GPa, 0.24) on mild steel (78 GPa, 0.30): 96.78 GPa
/// (thesis: 96.74 GPa).
double effective_modulus_from_shear(double shear1_pa, double poisson1, double shear2_pa,
                                    double poisson2);

/// Mindlin effective shear modulus G* [Pa] (Table 5.2):
///   1/G* = (2 - nu1)/G1 + (2 - nu2)/G2.
double effective_shear_modulus(double shear1_pa, double poisson1, double shear2_pa,
                               double poisson2);

/// Effective radius R* [m]: 1/R* = 1/R1 + 1/R2.  A flat wall is
/// R2 = +infinity (the default).  @pre R1 > 0, R2 > 0.
double effective_radius(double radius1_m,
                        double radius2_m = std::numeric_limits<double>::infinity());

/// Effective mass m* [kg]: 1/m* = 1/m1 + 1/m2.  A fixed wall is
/// m2 = +infinity (the default).  @pre m1 > 0, m2 > 0.
double effective_mass(double mass1_kg, double mass2_kg = std::numeric_limits<double>::infinity());

/// Mass [kg] of a sphere of radius r [m] and density rho [kg/m^3].
double sphere_mass(double radius_m, double density_kg_m3);

/// Rayleigh time step [s], Eq. 5.17:
///   t_R = pi r sqrt(rho / G) / (0.1631 nu + 0.8766).
/// Iron ore sphere r = 2 mm, 4850 kg/m^3, G = 65 GPa, nu = 0.24:
/// 1.874e-6 s (thesis: 3.50e-6 s = 187 % t_R, i.e. t_R = 1.872e-6 s).
double rayleigh_time_step(double radius_m, double density_kg_m3, double shear_modulus_pa,
                          double poisson);

/// Hertz head-on elastic impact, Eq. 5.20 and its companion peak overlap:
///   t_c      = 2.87 (m*^2 / (R* E*^2 v))^(1/5)        [s]
///   delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)  [m]
///   F_max    = (4/3) E* sqrt(R*) delta_max^(3/2)      [N]
/// v [m/s] is the normal approach speed.  @pre all inputs > 0.
struct HertzImpact {
  double contact_time_s;
  double max_overlap_m;
  double max_force_n;
};
HertzImpact hertz_impact(double effective_mass_kg, double effective_radius_m,
                         double effective_modulus_pa, double normal_speed_m_s);
double hertz_contact_time(double effective_mass_kg, double effective_radius_m,
                          double effective_modulus_pa, double normal_speed_m_s);
double hertz_max_overlap(double effective_mass_kg, double effective_radius_m,
                         double effective_modulus_pa, double normal_speed_m_s);

/// Mean forces of one oblique impact from impulse-momentum, Eq. 5.21-5.23:
///   v_n0 = v sin(beta), v_n1 = e v_n0,
///   F_n = m (v_n0 + v_n1) / t_c,   F_t = mu F_n.
/// beta [rad] is the impact angle measured from the surface, in (0, pi/2];
/// e in (0, 1]; mu >= 0; contact time t_c [s] > 0.
/// Thesis S2 (Table 5.12): 28.4 N / 17.2 N.
struct ImpactForces {
  double normal_speed_in_m_s;
  double normal_speed_out_m_s;
  double normal_impulse_n_s;
  double normal_force_n;
  double tangential_force_n;
};
ImpactForces impulse_momentum_forces(double mass_kg, double speed_m_s, double impact_angle_rad,
                                     double restitution, double friction,
                                     double contact_time_s);

/// Steady stream version, Eq. 7.1-7.3: a mass flow q [kg/s] hitting a wall
/// at speed v and angle beta:  F_N = q v sin(beta) (1 + e),  F_T = mu F_N.
/// Thesis S4: beta = 8.71 deg, q = 27.78 kg/s, e = 0.4, mu = 0.46 ->
/// 37 N / 17 N (needs v ~ 6.3 m/s, which the thesis does not print).
struct StreamForces {
  double normal_force_n;
  double tangential_force_n;
};
StreamForces stream_impact_forces(double mass_flow_kg_s, double speed_m_s,
                                  double impact_angle_rad, double restitution, double friction);

}  // namespace bionicwear::analytic
