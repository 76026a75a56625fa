#pragma once
// Erosive (impact) wear of ductile and brittle surfaces, thesis Eq. 2.19-2.35,
// 2.47-2.48 and 2.53-2.54.  Pure functions; SI inputs; impact angle beta
// [rad] measured from the surface, in (0, pi/2].  Erosion factors eps_c,
// eps_d are energies per removed volume [J/m^3] (volumes out, m^3) unless a
// function says otherwise.
//
// Where the printed (v sin beta - v_e)^2 of Bitter's deformation term would
// give wear below the elastic limit (v sin beta < v_e) we use
// max(0, v sin beta - v_e)^2: no plastic deformation, no wear (Bitter's
// physics).  Cutting volumes are likewise clipped at zero.

namespace bionicwear::analytic {

/// Hertz-type horizontal contact pressure P_h [Pa] of Eq. 2.21:
///   P_h = (2/3) (40 rho_p/pi^4)^(1/5) k^(-4/5) (v cos beta)^(2/5),
///   k = (1 - nu_p^2)/E_p + (1 - nu_e^2)/E_e   [1/Pa].
double finnie_contact_pressure(double density_kg_m3, double youngs_p_pa, double poisson_p,
                               double youngs_e_pa, double poisson_e, double speed_m_s,
                               double beta_rad);

/// Finnie's cutting wear, Eq. 2.19-2.20: W = (m v^2/2) zeta(beta) [m^3] with
///   beta <= beta0 = atan(C0/6): zeta = 2/(P_h psi C0) [sin 2b - (6/C0) sin^2 b]
///   beta >= beta0:              zeta = cos^2 b/(3 P_h psi).
/// The two branches meet at beta0 (continuity).  C0 > 0 (~2), psi > 0.
struct FinnieResult {
  double beta0_rad;
  double zeta_per_pa;   ///< zeta(beta) [1/Pa]
  double volume_m3;
};
FinnieResult finnie_cutting(double mass_kg, double speed_m_s, double beta_rad, double c0, double psi,
                            double contact_pressure_pa);

/// Finnie with particle inertia, Eq. 2.22:  with k = 1 + m d^2/(4 I)
/// (k = 3.5 for a solid sphere, m d^2/(4I) = 2.5),
///   beta <= beta0 = atan(C0/(2k)): zeta = C1/(P_h C0) [sin 2b - (2k/C0) sin^2 b]
///   beta >= beta0:                 zeta = C1 cos^2 b/(2 P_h k).
/// The printed "tan{...}^-1" is read as arctan (the only reading that makes
/// the branches meet).  C1 [-] is the fraction of particles cutting ideally.
FinnieResult finnie_inertia_cutting(double mass_kg, double speed_m_s, double beta_rad, double c0,
                                    double c1, double inertia_ratio, double contact_pressure_pa);

/// Bitter's constants, Eq. 2.25-2.27 as printed (g [m/s^2] appears because
/// Bitter worked in kilogram-force units; the printed forms are not
/// dimensionally consistent in SI, see docs/analytic.md).
struct BitterConstants {
  double c2;
  double c3;
  double elastic_speed_m_s;  ///< v_e of Eq. 2.27
};
BitterConstants bitter_constants(double density_kg_m3, double elastic_limit_pa, double youngs_p_pa,
                                 double poisson_p, double youngs_e_pa, double poisson_e,
                                 double gravity_m_s2);

/// Bitter's cutting wear, Eq. 2.24a (beta <= beta0) and 2.24b (beta >= beta0),
/// and deformation wear Eq. 2.29; total Eq. 2.30.  beta0 <= 0 means "auto":
/// Bitter's transition v cos b0 = 2 eps_c C2 (v sin b0 - v_e)^2/sqrt(v sin b0)
/// (the horizontal speed is used up while cutting), where 2.24a and 2.24b
/// meet tangentially except for 2.24b's elastic term
/// m C3 (v sin b0 - v_e)^1.5/(2 eps_c).
struct BitterResult {
  double beta0_rad;
  double cutting_low_m3;   ///< Eq. 2.24a at beta (clipped at 0)
  double cutting_high_m3;  ///< Eq. 2.24b at beta (clipped at 0)
  double cutting_m3;       ///< the branch for beta vs beta0
  double deformation_m3;   ///< Eq. 2.29
  double total_m3;         ///< Eq. 2.30
};
BitterResult bitter_wear(double mass_kg, double speed_m_s, double beta_rad, const BitterConstants& c,
                         double eps_c_j_m3, double eps_d_j_m3, double beta0_rad);

/// Bitter's deformation wear, Eq. 2.29: m max(0, v sin b - v_e)^2/(2 eps_d).
double bitter_deformation(double mass_kg, double speed_m_s, double beta_rad, double elastic_speed_m_s,
                          double eps_d);

/// Neilson-Gilchrist cutting, Eq. 2.28 (beta0 = 90 deg/k0, k0 >= 1):
///   beta <= beta0: m v^2 cos^2 b sin(k0 b)/(2 eps_c);  beta >= beta0: m v^2 cos^2 b/(2 eps_c);
/// plus Bitter's deformation (2.29) and the sum (2.30).  Also the impact-
/// chute rates Eq. 2.47-2.48 with m -> q_b (then eps per removed amount
/// gives amount per second).
struct NeilsonGilchristResult {
  double beta0_rad;
  double cutting;
  double deformation;
  double total;
};
NeilsonGilchristResult neilson_gilchrist(double mass_kg, double speed_m_s, double beta_rad, double k0,
                                         double eps_c, double eps_d, double elastic_speed_m_s);

/// O'Flynn, Eq. 2.31: W = m v^2/(eta1 eps_d) (kappa_c cos^4 b + kappa_d sin^2 b).
double oflynn_wear(double mass_kg, double speed_m_s, double beta_rad, double eta1, double eps_d,
                   double kappa_c, double kappa_d);

/// Mbabazi, Eq. 2.32: W = eta2 m rho^(1/2) v^3 sin^3 b / H^(3/2).
double mbabazi_wear(double mass_kg, double speed_m_s, double beta_rad, double eta2,
                    double density_kg_m3, double hardness_pa);

/// 90-degree low-cycle fatigue, Eq. 2.33: W = eta3 m rho^(1/2) v^3/(eps_C^2 H^(3/2)).
double fatigue90_wear(double mass_kg, double speed_m_s, double eta3, double density_kg_m3,
                      double critical_strain, double hardness_pa);

/// Roberts' conveyor-loading erosion factor, Eq. 2.34:
///   f = mu_b v_x rho_b v_y^2 with v_x = v cos b, v_y = v sin b
///     = rho_b mu_b v^3 sin^2 b cos b.
/// The printed right-hand side rho_b v^3 mu_b sin b cos^2 b corresponds to
/// swapping the components (beta from the vertical); it is returned too.
struct ConveyorLoadingFactor {
  double factor;          ///< from the components (physics reading)
  double factor_printed;  ///< printed rho v^3 mu sin b cos^2 b
  double vx_m_s;
  double vy_m_s;
};
ConveyorLoadingFactor conveyor_loading_factor(double friction, double density_kg_m3, double speed_m_s,
                                              double beta_rad);

/// Table 2.3 exponent sets of Eq. 2.35: 1 = Evans & Wilshaw, 2 = Marshall,
/// Lawn & Evans, 3 = Hilgraf.
struct BrittleImpactExponents {
  double k, l, n, p, q, r, s;
};
BrittleImpactExponents brittle_impact_exponents(int row);

/// Eq. 2.35 as printed: W = chi G^k m^l v^n H^p/(K_IC^q d^r) (E/H)^s.
double brittle_impact_wear(int row, double chi, double g_e, double mass_kg, double speed_m_s,
                           double hardness_pa, double toughness, double diameter_m, double youngs_pa);

/// Erosion-factor identification, Eq. 2.53-2.54.  From a 90-degree test with
/// mass loss W_M90 [kg] (pure deformation): eps_d = rho_e m (v - v_e)^2/(2 W_M90);
/// then at angle beta with total mass loss W_Me [kg]: deformation part
/// W_Md = rho_e m max(0, v sin b - v_e)^2/(2 eps_d) (Eq. 2.29), and
/// eps_c = rho_e m v^2 cos^2 b/(2 (W_Me - W_Md)).  Eq. 2.54 prints cos b;
/// cos^2 b is what Eq. 2.28b (with sin(k0 b) = 1) implies.
struct ErosionFactors {
  double eps_d_j_m3;
  double deformation_loss_kg;
  double eps_c_j_m3;
  double eps_c_printed_cos_j_m3;  ///< with the printed cos b
};
ErosionFactors identify_erosion_factors(double target_density_kg_m3, double mass_kg, double speed_90_m_s,
                                        double loss_90_kg, double speed_m_s, double beta_rad,
                                        double loss_kg, double elastic_speed_m_s);

}  // namespace bionicwear::analytic
