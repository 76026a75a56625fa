#pragma once
// Abrasive (sliding and rolling) wear volumes, thesis Eq. 2.1-2.11 (ductile
// surface) and 2.16-2.18 (brittle surface, Table 2.1).  Pure functions, SI
// inputs, volumes in m^3; InputError on inputs outside the domain.

namespace bionicwear::analytic {

/// Eq. 2.1, transient sliding: W = A0 (1 - exp(-B0 l)) [m^3].
/// A0 [m^3] >= 0 (asymptotic transient volume), B0 [1/m] >= 0, l [m] >= 0.
double transient_sliding_wear(double a0_m3, double b0_per_m, double distance_m);

/// Eq. 2.2-2.3, Archard: W = kappa1 F_n l / H_e = alpha F_n l [m^3];
/// alpha [m^2/N] >= 0, F_n [N] >= 0, l [m] >= 0.
double archard_wear(double alpha_m2_n, double normal_force_n, double distance_m);

/// Archard's kappa1 = phi1/3 (hemispherical asperities) and the conical-tip
/// kappa1 = 2 phi2/(pi tan theta1) (Sec. 2.3.1).  phi in [0, 1]; theta1 [rad]
/// in (0, pi/2) is the cone's semi-angle measure of Fig. 2.11.
double archard_kappa_asperity(double phi1);
double archard_kappa_cone(double phi2, double cone_angle_rad);

/// Eq. 2.4-2.6, bulk sliding on a contact area A_b [m^2] by a square
/// packing of particles of diameter d_p [m] under mean pressure P [Pa].
struct BulkSliding {
  double particle_count;    ///< N_p = A_b/d_p^2 (Eq. 2.4) [-]
  double force_per_particle_n;  ///< F_n = P d_p^2 (Eq. 2.5) [N]
  double volume_m3;         ///< W = kappa1 P A_b l/H_e (Eq. 2.6) [m^3]
};
BulkSliding bulk_sliding_wear(double kappa1, double pressure_pa, double area_m2,
                              double particle_diameter_m, double hardness_pa, double distance_m);

/// Eq. 2.7-2.11, rolling wear and combined abrasive wear.
struct RollingInputs {
  double phi3;                 ///< volume fraction removed after N_c indentations [-], [0, 1]
  double normal_force_n;       ///< F_n per particle [N]
  double indentation_depth_m;  ///< z1 [m]
  double indentations_per_rev; ///< N_i [-]
  double rolling_distance_m;   ///< l_r [m]
  double hardness_pa;          ///< H_e [Pa]
  double critical_strain;      ///< eps_C [-] > 0
  double plastic_strain;       ///< eps_P per indentation [-] > 0
  double upsilon;              ///< exponent of Eq. 2.8: 1 (strain accumulation) .. 2 (fatigue)
  double particle_diameter_m;  ///< d_p [m]
  double pressure_pa;          ///< mean pressure P for the bulk forms [Pa]
  double area_m2;              ///< contact area A_b [m^2]
  double kappa1;               ///< sliding coefficient for Eq. 2.11 [-]
  double sliding_distance_m;   ///< l_s for Eq. 2.11 [m]
};
struct RollingWear {
  double cycles_to_failure;    ///< N_c (Eq. 2.8)
  double kappa2;               ///< Eq. 2.9 [-]
  double particle_volume_m3;   ///< W_{V,d,p,r} (Eq. 2.7)
  double bulk_rolling_m3;      ///< W_{V,d,b,r} (Eq. 2.10)
  double bulk_sliding_m3;      ///< kappa1 P A_b l_s / H_e (Eq. 2.6)
  double bulk_abrasive_m3;     ///< W_{V,d,b,a} (Eq. 2.11)
};
RollingWear rolling_wear(const RollingInputs& in);

/// Table 2.1 exponent sets of Eq. 2.16: 1 = Evans & Wilshaw, 2 = Evans,
/// 3 = Marshall, Lawn & Evans.
struct BrittleExponents {
  double u, v, w, x;
};
BrittleExponents brittle_sliding_exponents(int row);

/// Eq. 2.16-2.18, brittle sliding wear (lateral cracking).  The prefactor
/// lambda carries whatever units make W a volume for the chosen exponents.
struct BrittleSliding {
  double particle_volume_m3;  ///< Eq. 2.16 with F_n = P d_p^2
  double bulk_volume_m3;      ///< Eq. 2.17 = N_p x Eq. 2.16
  double bulk_volume_2_18_m3; ///< Eq. 2.18 (equals 2.17; a check)
};
BrittleSliding brittle_sliding_wear(int row, double lambda, double pressure_pa,
                                    double particle_diameter_m, double area_m2,
                                    double toughness_pa_sqrt_m, double hardness_pa,
                                    double youngs_pa, double distance_m);

}  // namespace bionicwear::analytic
