#include "analytic/sliding_wear.hpp"

#include <cmath>

#include "analytic/detail/checks.hpp"

namespace bionicwear::analytic {

using namespace detail;

double transient_sliding_wear(double a0, double b0, double l) {
  check_non_negative(a0, "A0");
  check_non_negative(b0, "B0");
  check_non_negative(l, "l_s");
  return a0 * (1.0 - std::exp(-b0 * l));
}

double archard_wear(double alpha, double f, double l) {
  check_non_negative(alpha, "alpha");
  check_non_negative(f, "F_n");
  check_non_negative(l, "l_s");
  return alpha * f * l;
}

double archard_kappa_asperity(double phi1) {
  check_closed_range(phi1, 0.0, 1.0, "phi1");
  return phi1 / 3.0;
}

double archard_kappa_cone(double phi2, double theta1) {
  check_closed_range(phi2, 0.0, 1.0, "phi2");
  require(theta1 > 0.0 && theta1 < kPi / 2.0, "theta1_deg", rad2deg(theta1), "must lie in (0, 90)");
  return 2.0 * phi2 / (kPi * std::tan(theta1));
}

BulkSliding bulk_sliding_wear(double kappa1, double p, double area, double dp, double h, double l) {
  check_non_negative(kappa1, "kappa1");
  check_non_negative(p, "P");
  check_non_negative(area, "A_b");
  check_positive_finite(dp, "d_p");
  check_positive_finite(h, "H_e");
  check_non_negative(l, "l_s");
  BulkSliding b{};
  b.particle_count = area / (dp * dp);
  b.force_per_particle_n = p * dp * dp;
  b.volume_m3 = kappa1 * p * area / h * l;
  return b;
}

RollingWear rolling_wear(const RollingInputs& in) {
  check_closed_range(in.phi3, 0.0, 1.0, "phi3");
  check_non_negative(in.normal_force_n, "F_n");
  check_non_negative(in.indentation_depth_m, "z1");
  check_non_negative(in.indentations_per_rev, "N_i");
  check_non_negative(in.rolling_distance_m, "l_r");
  check_positive_finite(in.hardness_pa, "H_e");
  check_positive_finite(in.critical_strain, "eps_C");
  check_positive_finite(in.plastic_strain, "eps_P");
  check_closed_range(in.upsilon, 1.0, 2.0, "upsilon");
  check_positive_finite(in.particle_diameter_m, "d_p");
  check_non_negative(in.pressure_pa, "P");
  check_non_negative(in.area_m2, "A_b");
  check_non_negative(in.kappa1, "kappa1");
  check_non_negative(in.sliding_distance_m, "l_s");
  RollingWear r{};
  r.cycles_to_failure = std::pow(in.critical_strain / in.plastic_strain, in.upsilon);
  r.kappa2 = in.phi3 * in.indentation_depth_m * in.indentations_per_rev /
             (3.0 * kPi * r.cycles_to_failure * in.particle_diameter_m);
  r.particle_volume_m3 = in.phi3 * in.normal_force_n * in.indentation_depth_m * in.indentations_per_rev *
                         in.rolling_distance_m /
                         (3.0 * kPi * in.hardness_pa * r.cycles_to_failure * in.particle_diameter_m);
  const double pa_h = in.pressure_pa * in.area_m2 / in.hardness_pa;
  r.bulk_rolling_m3 = r.kappa2 * pa_h * in.rolling_distance_m;
  r.bulk_sliding_m3 = in.kappa1 * pa_h * in.sliding_distance_m;
  r.bulk_abrasive_m3 = r.bulk_sliding_m3 + r.bulk_rolling_m3;
  return r;
}

BrittleExponents brittle_sliding_exponents(int row) {
  switch (row) {
    case 1: return {5.0 / 4.0, 3.0 / 4.0, 1.0 / 2.0, 0.0};
    case 2: return {7.0 / 6.0, 2.0 / 3.0, 1.0 / 2.0, 0.0};
    case 3: return {9.0 / 8.0, 1.0 / 2.0, 5.0 / 8.0, 3.0 / 4.0};
    default: throw bad_value("exponent_set", row, "Table 2.1 has rows 1, 2, 3");
  }
}

BrittleSliding brittle_sliding_wear(int row, double lambda, double p, double dp, double area,
                                    double kic, double h, double e, double l) {
  const auto x = brittle_sliding_exponents(row);
  check_non_negative(lambda, "lambda");
  check_non_negative(p, "P");
  check_positive_finite(dp, "d_p");
  check_non_negative(area, "A_b");
  check_positive_finite(kic, "K_IC");
  check_positive_finite(h, "H_e");
  check_positive_finite(e, "E_e");
  check_non_negative(l, "l_s");
  const double fn = p * dp * dp;
  const double common = lambda / (std::pow(kic, x.v) * std::pow(h, x.w)) * std::pow(e / h, x.x) * l;
  BrittleSliding b{};
  b.particle_volume_m3 = common * std::pow(fn, x.u);
  b.bulk_volume_m3 = b.particle_volume_m3 * area / (dp * dp);
  b.bulk_volume_2_18_m3 = common * std::pow(p, x.u) * area * std::pow(dp, 2.0 * (x.u - 1.0));
  return b;
}

}  // namespace bionicwear::analytic
