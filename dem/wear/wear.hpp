#pragma once
// Wear laws booked per wall triangle (pure functions of one contact and
// one time step).
//   Archard sliding wear (Eq. 5.6-5.7): dW = alpha F_n |v_t| dt   [m^3]
//   Impact energies (Eq. 5.19):  dE_c = |F_t . v_t| dt,  dE_d = |F_n v_n| dt  [J]
//   Impact wear (Eq. 5.18): W = E_c/eps_c + E_d/eps_d  [kg] (the thesis says
//   m^3; it is a mass), volume = W / rho_wall.
#include <cmath>

#include "dem/core/vec3.hpp"

namespace bionicwear::dem {

struct ArchardWear {
  static constexpr const char* name = "archard";
  static double volume(double alpha, double fn, double vt_abs, double dt) {
    return alpha * std::fabs(fn) * vt_abs * dt;
  }
};

struct ImpactEnergyWear {
  static constexpr const char* name = "impact_energy";
  static double cutting(const Vec3& ft, const Vec3& vt, double dt) { return std::fabs(dot(ft, vt)) * dt; }
  static double deformation(double fn, double vn, double dt) { return std::fabs(fn * vn) * dt; }
  /// Mass loss [kg] from the energies; a zero factor drops its term.
  static double mass(double ec, double ed, double eps_c, double eps_d) {
    return (eps_c > 0 ? ec / eps_c : 0.0) + (eps_d > 0 ? ed / eps_d : 0.0);
  }
};

}  // namespace bionicwear::dem
