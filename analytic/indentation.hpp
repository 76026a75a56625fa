#pragma once
// Sliding-wear coefficient of a sphere ploughing a ductile surface, thesis
// Eq. 5.10-5.16 and Appendix A (Fig. 5.5).
//
//   delta/r = (pi H_e/(6 E*))^2                               (Eq. 5.14, from 5.11-5.13)
//   A1 = [theta3/2 - sqrt(x)(1 - x)] r^2,  x = delta/r          (Eq. A.4-A.5)
//   theta3 = 2 arcsin(sqrt(x))                                 (Eq. A.6-A.7)
//   F_n = (4/3) E* x^(3/2) r^2                                 (Eq. A.9)
//   alpha = phi4 A1/F_n                                        (Eq. A.3, 5.10 = A.10)
//
// Inconsistency: A.7 gives arcsin, and 5.10/A.10 print arcsin, but A.8
// prints arccos.  arccos(sqrt x) ~ pi/2 would make alpha ~ 2.4e-5 m^2/N,
// seven orders above the thesis's 6.51e-12: A.8's arccos is a misprint and
// arcsin is the geometry.  Evaluated exactly, the arcsin bracket is
// (7/6) x^(3/2) + O(x^(5/2)), so alpha = phi4 7/(8 E*) = 7.60e-12 m^2/N with
// phi4 = 0.84.  The thesis's 6.51e-12 (and its A0 = 3.74e-12 m^2) are
// reproduced by the bracket's leading term x^(3/2) alone, i.e. with
// arcsin(sqrt x) - sqrt x dropped: alpha = 3 phi4/(4 E*).  phi4 = A2/A0 was
// computed from that same A0, so alpha = phi4 A0/F_n = A2/F_n: taking phi4
// from the test with the same A1 (any reading) gives the same alpha,
// 6.55e-12 m^2/N.  See docs/analytic.md.

namespace bionicwear::analytic {

enum class IndentationReading {
  Arcsin = 1,        ///< A.7 / 5.10: exact geometry
  Arccos = 2,        ///< A.8 as printed
  LeadingOrder = 3,  ///< bracket ~ x^(3/2): the thesis's arithmetic
};

struct IndentationInputs {
  double hardness_pa = 1.38e9;           ///< H_e [Pa] (mild steel, Hv 143)
  double effective_modulus_pa = 96.74e9; ///< E* [Pa] (ore on steel, Table 5.2)
  double phi4 = 0.84;                    ///< area-loss fraction [-], (0, 1]
  double radius_m = 0.003;               ///< r_p of the pin tip [m] (3 mm)
  double groove_loss_area_m2 = 4.13e-9;  ///< A3, net worn area after N_r revolutions [m^2]
  double revolutions = 1302.5;           ///< N_r [-]
  IndentationReading reading = IndentationReading::Arcsin;
};

struct IndentationResult {
  double delta_over_r;          ///< Eq. 5.14
  double delta_m;               ///< overlap for radius_m
  double mean_pressure_pa;      ///< P_m = Y_e = H_e/3 (Eq. 5.11-5.13)
  double force_n;               ///< Eq. A.9 at radius_m
  double a1_arcsin_m2;          ///< A1 exact (A.7)
  double a1_arccos_m2;          ///< A1 with printed A.8
  double a1_leading_m2;         ///< r^2 x^(3/2)
  double a2_m2;                 ///< loss per revolution A2 = A3/N_r (5.16 prints A3 = A2/N_r)
  double phi4_from_test;        ///< A2/A1 with the chosen reading
  double alpha_m2_n;            ///< phi4 A1/F_n, chosen reading, given phi4
  double alpha_arcsin_m2_n;
  double alpha_arccos_m2_n;
  double alpha_leading_m2_n;    ///< 3 phi4/(4 E*): the thesis's 6.51e-12
  double alpha_from_test_m2_n;  ///< A2/F_n (reading-independent)
};

IndentationResult sphere_indentation(const IndentationInputs& in);

}  // namespace bionicwear::analytic
