#pragma once
// Flash (contact) temperature rise of a pin-on-disk contact, thesis
// Eq. 4.9-4.15 and Table 4.2 (test No. 26, Table 4.3).
//
//   U_r = mu F_n v_s / A_n,  A_n = pi a1^2                 (4.9, 4.11)   [W/m^2]
//   Pi  = v_s a1 rho h_s/(2 k)                             (4.13)        [-]
//   T0  = pi U_r/(rho h_s v_s)                             (4.14)        [K]
//   T_p = 0.5 Pi_p T0_p  (stationary pin)                  (4.12)
//   T_d = 0.5 Pi_d T0_d           for Pi_d < 0.1           (4.15a)
//       = 0.5 xi(Pi_d) Pi_d T0_d  for 0.1 <= Pi_d <= 5     (4.15b, xi: Table 4.2)
//   1/T_c = 1/T_p + 1/T_d                                  (4.10)
//
// Note (test 26): the thesis prints T0 = 7.49 K for the particle, but its
// own inputs give 6.80 K, and its T_p = 13.02 K is 0.5 x 3.83 x 6.80; its
// T_c = 2.11 K then follows from T_p = 14.34 K (= 0.5 x 3.83 x 7.49).  We
// compute T_p = 13.02 K and T_c = 2.08 K.  It also rounds xi(2.16) to 0.57
// (the Table 4.2 entry at Pi = 2); linear interpolation gives 0.563.

namespace bionicwear::analytic {

struct ThermalBody {
  double density_kg_m3;
  double specific_heat_j_kg_k;
  double conductivity_w_m_k;
};

struct FlashTemperatureInputs {
  ThermalBody particle{4865.0, 472.0, 18.0};  ///< iron ore (Table 4.3)
  ThermalBody disk{7932.0, 490.0, 54.0};      ///< mild steel (Table 4.3)
  double friction = 0.5;                      ///< mu_s [-]
  double normal_force_n = 5.0;                ///< F_n [N]
  double sliding_speed_m_s = 0.15;            ///< v_s [m/s]
  double contact_radius_m = 0.0004;           ///< a1 [m]
  double xi = 0.0;                            ///< xi(Pi) override in (0, 1]; 0 = interpolate Table 4.2
};

struct FlashTemperatureResult {
  double contact_area_m2;
  double heat_flux_w_m2;
  double peclet_particle, t0_particle_k, rise_particle_k;
  double peclet_disk, t0_disk_k, xi_disk, rise_disk_k;
  double rise_contact_k;
};

/// xi(Pi) of Table 4.2, linear interpolation on 0.1 <= Pi <= 5; InputError outside.
double flash_xi(double peclet);

/// InputError if the disk's Pi exceeds 5 (beyond Table 4.2 / Eq. 4.15).
FlashTemperatureResult flash_temperature(const FlashTemperatureInputs& in);

}  // namespace bionicwear::analytic
