#include "analytic/indentation.hpp"

#include <cmath>

#include "analytic/detail/checks.hpp"

namespace bionicwear::analytic {

using namespace detail;

IndentationResult sphere_indentation(const IndentationInputs& in) {
  check_positive_finite(in.hardness_pa, "H_e");
  check_positive_finite(in.effective_modulus_pa, "E_star");
  check_half_open_range(in.phi4, 0.0, 1.0, "phi4");
  check_positive_finite(in.radius_m, "r_p");
  check_non_negative(in.groove_loss_area_m2, "A3");
  check_positive_finite(in.revolutions, "N_r");
  IndentationResult r{};
  const double x = std::pow(kPi * in.hardness_pa / (6.0 * in.effective_modulus_pa), 2.0);
  require(x < 1.0, "H_e", in.hardness_pa, "gives delta/r >= 1 (Eq. 5.14): hardness far above E*");
  const double rx = std::sqrt(x), x32 = x * rx, r2 = in.radius_m * in.radius_m;
  r.delta_over_r = x;
  r.delta_m = x * in.radius_m;
  r.mean_pressure_pa = 2.0 / kPi * in.effective_modulus_pa * rx;
  r.force_n = 4.0 / 3.0 * in.effective_modulus_pa * x32 * r2;
  r.a1_arcsin_m2 = (std::asin(rx) - rx + x32) * r2;
  r.a1_arccos_m2 = (std::acos(rx) - rx + x32) * r2;
  r.a1_leading_m2 = x32 * r2;
  r.a2_m2 = in.groove_loss_area_m2 / in.revolutions;
  double a1 = r.a1_arcsin_m2;
  if (in.reading == IndentationReading::Arccos) a1 = r.a1_arccos_m2;
  if (in.reading == IndentationReading::LeadingOrder) a1 = r.a1_leading_m2;
  r.phi4_from_test = r.a2_m2 / a1;
  r.alpha_arcsin_m2_n = in.phi4 * r.a1_arcsin_m2 / r.force_n;
  r.alpha_arccos_m2_n = in.phi4 * r.a1_arccos_m2 / r.force_n;
  r.alpha_leading_m2_n = in.phi4 * r.a1_leading_m2 / r.force_n;
  r.alpha_m2_n = in.phi4 * a1 / r.force_n;
  r.alpha_from_test_m2_n = r.a2_m2 / r.force_n;
  return r;
}

}  // namespace bionicwear::analytic
