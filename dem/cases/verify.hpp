#pragma once
// Single-particle verification cases (thesis ch. 5, SPEC S1/S2) and the
// Hertz head-on rebound.  Each takes its parameters as a struct whose
// defaults are the thesis reference values, runs the DEM core and returns
// the measured quantities next to the analytic/thesis ones.
#include <map>
#include <string>

namespace bionicwear::dem {

/// Inputs shared by the cases.  `apply(overrides)` sets fields from the
/// `verify --set` keys (radius_m, density_kg_m3, shear_modulus_Pa, poisson,
/// velocity_m_s, angle_deg, force_N, restitution, friction, dt_s,
/// mesh_size_m) and throws InputError naming an unknown key.
struct CaseParams {
  double radius_m = 2e-3;
  double density_kg_m3 = 4850;
  double shear_modulus_pa = 65e9;
  double poisson = 0.24;
  double wall_density = 7932, wall_shear_modulus_pa = 78e9, wall_poisson = 0.30;
  double velocity_m_s = 0;   ///< pin-on-disk: sliding speed; impact/rebound: impact speed
  double angle_deg = 90;     ///< impact angle from the surface
  double force_n = 0;        ///< pin-on-disk body force
  double restitution = 0.4;
  double friction = 0.6;
  double rolling = 0.0;
  double dt_s = 1e-6;
  double mesh_size_m = 1.1e-3;
  double alpha_m2_n = 6.51e-12;
  bool damping = true;
  bool tangential = true;
  double duration_s = 0;     ///< pin-on-disk measured window
  void apply(const std::map<std::string, std::string>& overrides);
};

CaseParams pin_on_disk_defaults();   ///< Table 5.9
CaseParams impact_defaults();        ///< Table 5.12
CaseParams hertz_rebound_defaults(); ///< 1 m/s head-on, e = 0.4

struct PinOnDiskResult {
  double normal_force_n = 0;            ///< mean F_n over the measured window
  double normal_force_std_n = 0;        ///< its standard deviation
  double wear_per_revolution_m3 = 0;    ///< measured
  double expected_per_revolution_m3 = 0;  ///< alpha * (F + m g) * 2 pi r0
  double sliding_per_revolution_m = 0;
  double wear_rate_m3_s = 0;
  double rayleigh_step_s = 0;
  int steps = 0;
};
PinOnDiskResult run_pin_on_disk(const CaseParams& p);

struct ImpactResult {
  double cutting_energy_j = 0, deformation_energy_j = 0;
  double mean_normal_force_n = 0, mean_tangential_force_n = 0;  ///< impulse / contact time
  double contact_time_s = 0;
  double restitution_measured = 0;      ///< v_n out / v_n in
  double impulse_normal_force_n = 0;    ///< Eq. 5.22 with the measured contact time
  double impulse_tangential_force_n = 0;  ///< Eq. 5.23
  double rebound_speed_m_s = 0, rebound_angle_deg = 0, spin_rad_s = 0;
};
ImpactResult run_impact(const CaseParams& p);

struct ReboundResult {
  double restitution_measured = 0;
  double contact_time_s = 0, contact_time_analytic_s = 0;
  double peak_overlap_m = 0, peak_overlap_analytic_m = 0;
  double mean_normal_force_n = 0;
};
ReboundResult run_hertz_rebound(const CaseParams& p);

}  // namespace bionicwear::dem
