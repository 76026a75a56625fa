// The thesis's worked numbers reproduced by the analytic models: S1
// pin-on-disk (Archard), sphere-indentation alpha (Eq. 5.10-5.16), flash
// temperatures of test 26 (Eq. 4.9-4.15), the S4 impact-chute trajectory and
// forces (Eq. 2.49-2.52, 7.2-7.3).  Tolerances are stated per number; where
// the thesis is internally inconsistent the test pins our reading and the
// size of the difference.
#include <cmath>

#include <gtest/gtest.h>

#include "util/error.hpp"
#include "analytic/contact_models.hpp"
#include "analytic/flash_temperature.hpp"
#include "analytic/impact_chute.hpp"
#include "analytic/indentation.hpp"
#include "analytic/registry.hpp"
#include "analytic/sliding_wear.hpp"

namespace ana = bionicwear::analytic;
using bionicwear::InputError;

namespace {
constexpr double kPi = 3.14159265358979323846;
double rad(double d) { return d * kPi / 180.0; }
double deg(double r) { return r * 180.0 / kPi; }
double rel(double a, double b) { return std::fabs(a - b) / std::fabs(b); }
}  // namespace

// ------------------------------------------------------------------ S1
TEST(ThesisNumbers, PinOnDiskArchard) {
  // F = 5 N + weight of a 2 mm, 4850 kg/m^3 sphere; alpha = 6.51e-12; l = 0.1382 m.
  const double m = ana::sphere_mass(0.002, 4850.0);
  const double f = 5.0 + m * 9.81;
  EXPECT_NEAR(f, 5.0016, 1e-4);
  const double per_rev = ana::archard_wear(6.51e-12, f, 0.1382);
  EXPECT_LT(rel(per_rev, 4.50e-12), 1e-3);  // thesis: 4.50e-12 m^3 per revolution
  // Over 180 m: thesis analytic 5.859e-9 (= alpha x 5 N x 180 m, weight left out),
  // thesis DEM 5.861e-9; with the weight we get 5.861e-9.
  const double total = ana::evaluate_output("pin-on-disk", {}, "volume_total_m3");
  EXPECT_LT(rel(total, 5.861e-9), 2e-4);
  const double no_weight = ana::evaluate_output("pin-on-disk", {{"g", 0.0}}, "volume_total_m3");
  EXPECT_LT(rel(no_weight, 5.859e-9), 2e-4);
  EXPECT_NEAR(ana::evaluate_output("pin-on-disk", {}, "volume_per_rev_m3"), per_rev, 1e-24);
  // Table 5.11: linear in force.
  const double twice = ana::evaluate_output("pin-on-disk", {{"F_body", 10.0}, {"g", 0.0}}, "volume_total_m3");
  EXPECT_NEAR(twice, 2.0 * no_weight, 1e-20);
  EXPECT_NEAR(ana::evaluate_output("pin-on-disk", {}, "revolutions"), 1302.5, 0.1);
}

// ------------------------------------------------------------------ Eq. 5.10-5.16
TEST(ThesisNumbers, SphereIndentationAlpha) {
  const auto r = ana::sphere_indentation(ana::IndentationInputs{});
  // Eq. 5.14: thesis delta/r = 5.58e-5.
  EXPECT_LT(rel(r.delta_over_r, 5.58e-5), 1e-3);
  // Eq. 5.11-5.13: P_m = Y_e = H_e/3.
  EXPECT_NEAR(r.mean_pressure_pa, 1.38e9 / 3.0, 1.0);
  // Loss per revolution A2 = A3/N_r = 4.13e-9/1302.5 (thesis 3.16e-12).
  EXPECT_LT(rel(r.a2_m2, 3.16e-12), 5e-3);
  // The thesis's A0 = 3.74e-12 m^2 (r = 3 mm) is the leading-order bracket r^2 x^1.5 ...
  EXPECT_LT(rel(r.a1_leading_m2, 3.74e-12), 5e-3);
  // ... and its alpha = 6.51e-12 m^2/N is 3 phi4/(4 E*) with phi4 = 0.84.
  EXPECT_LT(rel(r.alpha_leading_m2_n, 6.51e-12), 1e-3);
  EXPECT_LT(rel(r.alpha_leading_m2_n, 3.0 * 0.84 / (4.0 * 96.74e9)), 1e-12);
  // Exact arcsin bracket (A.7, Eq. 5.10) = (7/6) x^1.5: alpha 7/6 higher, 7.60e-12.
  EXPECT_NEAR(r.alpha_arcsin_m2_n / r.alpha_leading_m2_n, 7.0 / 6.0, 1e-3);
  EXPECT_LT(rel(r.alpha_arcsin_m2_n, 7.60e-12), 1e-3);
  // Printed A.8 (arccos): seven orders of magnitude off -> a misprint.
  EXPECT_GT(r.alpha_arccos_m2_n, 1e6 * 6.51e-12);
  // phi4 from the test with the same A1 makes alpha = A2/F_n, whichever A1 (6.55e-12).
  EXPECT_LT(rel(r.alpha_from_test_m2_n, 6.51e-12), 0.01);
  for (auto reading : {ana::IndentationReading::Arcsin, ana::IndentationReading::Arccos,
                       ana::IndentationReading::LeadingOrder}) {
    ana::IndentationInputs in;
    in.reading = reading;
    const auto q = ana::sphere_indentation(in);
    in.phi4 = q.phi4_from_test;
    EXPECT_LT(rel(ana::sphere_indentation(in).alpha_m2_n, q.alpha_from_test_m2_n), 1e-12);
  }
  // phi4 = A2/A0 with the leading-order A0: 0.845 (thesis 0.84).
  ana::IndentationInputs lead;
  lead.reading = ana::IndentationReading::LeadingOrder;
  EXPECT_NEAR(ana::sphere_indentation(lead).phi4_from_test, 0.84, 0.01);
  // delta/r does not depend on the radius (thesis remark after 5.10).
  ana::IndentationInputs big;
  big.radius_m = 0.01;
  EXPECT_DOUBLE_EQ(ana::sphere_indentation(big).delta_over_r, r.delta_over_r);
  EXPECT_NEAR(ana::sphere_indentation(big).alpha_arcsin_m2_n, r.alpha_arcsin_m2_n, 1e-24);
  ana::IndentationInputs bad;
  bad.phi4 = 1.5;
  EXPECT_THROW(ana::sphere_indentation(bad), InputError);
}

// ------------------------------------------------------------------ Eq. 4.9-4.15
TEST(ThesisNumbers, FlashTemperatureTest26) {
  ana::FlashTemperatureInputs in;
  in.xi = 0.57;  // the thesis's xi(2.16)
  const auto r = ana::flash_temperature(in);
  EXPECT_NEAR(r.peclet_particle, 3.83, 0.005);  // thesis Pi = 3.83
  EXPECT_NEAR(r.rise_particle_k, 13.02, 0.005);  // thesis T_p = 13.02 C
  EXPECT_NEAR(r.peclet_disk, 2.16, 0.005);       // thesis Pi = 2.16
  EXPECT_NEAR(r.t0_disk_k, 4.02, 0.005);         // thesis T0 = 4.02 C
  EXPECT_NEAR(r.rise_disk_k, 2.47, 0.005);       // thesis T_d = 2.47 C
  // The printed particle T0 = 7.49 C does not follow from Table 4.3 (we get 6.80);
  // T_p = 13.02 = 0.5 x 3.83 x 6.80 confirms 6.80.
  EXPECT_NEAR(r.t0_particle_k, 6.80, 0.005);
  EXPECT_NEAR(0.5 * r.peclet_particle * 7.49, 14.34, 0.01);
  // Eq. 4.10 with T_p = 13.02 and T_d = 2.47 gives 2.08; the thesis's 2.11 follows from T_p = 14.34.
  EXPECT_NEAR(r.rise_contact_k, 2.079, 0.002);
  EXPECT_NEAR(r.rise_contact_k, 2.11, 0.04);
  EXPECT_NEAR(1.0 / (1.0 / 14.34 + 1.0 / 2.47), 2.11, 0.005);
  // Interpolated Table 4.2 (default): xi(2.16) = 0.563.
  const auto auto_xi = ana::flash_temperature(ana::FlashTemperatureInputs{});
  EXPECT_NEAR(auto_xi.xi_disk, 0.5631, 1e-3);
  EXPECT_NEAR(auto_xi.rise_disk_k, 2.444, 0.002);
  // Table 4.2 nodes are reproduced.
  EXPECT_NEAR(ana::flash_xi(0.1), 0.85, 1e-12);
  EXPECT_NEAR(ana::flash_xi(1.0), 0.66, 1e-12);
  EXPECT_NEAR(ana::flash_xi(5.0), 0.44, 1e-12);
  EXPECT_THROW(ana::flash_xi(6.0), InputError);
  ana::FlashTemperatureInputs fast;
  fast.sliding_speed_m_s = 0.5;  // disk Pi = 7.2 > 5
  EXPECT_THROW(ana::flash_temperature(fast), InputError);
}

// ------------------------------------------------------------------ S4, Eq. 2.49-2.52, 7.2-7.3
TEST(ThesisNumbers, ImpactChuteTrajectoryAndForces) {
  // Defaults: Table 7.1/7.2 plus x0, h6, l3 reconstructed (docs/analytic.md).
  const auto t = ana::impact_chute_trajectory(ana::ImpactChuteInputs{});
  EXPECT_NEAR(t.e1_m, 0.13, 1e-4);               // Table 7.1 e1 via Eq. 2.50
  EXPECT_NEAR(deg(t.beta_rad), 8.71, 0.02);      // thesis beta = 8.71 deg
  EXPECT_NEAR(t.impact_speed_m_s, 6.28, 0.01);   // implied by 37 N
  const auto f = ana::stream_impact_forces(27.78, t.impact_speed_m_s, t.beta_rad, 0.4, 0.46);
  EXPECT_NEAR(f.normal_force_n, 37.0, 0.3);      // thesis 37 N (Eq. 7.2)
  EXPECT_NEAR(f.tangential_force_n, 17.0, 0.2);  // thesis 17 N (Eq. 7.3)
  EXPECT_NEAR(ana::evaluate_output("impact-chute-trajectory", {}, "F_N_n"), f.normal_force_n, 1e-9);
}

TEST(ThesisNumbers, ImpactChuteReconstructionRoundTrip) {
  // Invert Eq. 2.49-2.52 for x0, l3 from (beta, v_p), then run the model forward.
  const double g = 9.81, vb = 5.5, tau = rad(10.0), r2 = 0.6, e3 = 1.42;
  const double h6 = 0.13 / std::sin(tau) - r2;  // Eq. 2.50 with e1 = 0.13 m
  const double beta = rad(8.71);
  const double vp = 37.0 / (27.78 * 1.4 * std::sin(beta));  // Eq. 7.2
  const double vpx = vb * std::cos(tau), vpy = std::sqrt(vp * vp - vpx * vpx);
  ana::ImpactChuteInputs in;
  in.h6_m = h6;
  in.x0_m = (vpy + vb * std::sin(tau)) * vpx / g - 0.13;
  const double theta2 = std::atan(vpx / vpy) - beta;
  in.l3_m = (h6 + r2 + e3) / std::tan(theta2);
  const auto t = ana::impact_chute_trajectory(in);
  EXPECT_NEAR(deg(t.beta_rad), 8.71, 1e-9);
  EXPECT_NEAR(t.impact_speed_m_s, vp, 1e-9);
  // Projectile kinematics: v_p^2 = v_b^2 + 2 g (drop), drop = g T^2/2 - v_b sin(tau) T.
  const double T = (in.x0_m + t.e1_m) / vpx;
  const double drop = 0.5 * g * T * T - vb * std::sin(tau) * T;
  EXPECT_NEAR(t.impact_speed_m_s * t.impact_speed_m_s, vb * vb + 2.0 * g * drop, 1e-9);
  // The factory speed of Table 7.2, |(4.92, 1.40)| = 5.11 m/s, would give 30 N, not 37 N.
  const auto f = ana::stream_impact_forces(27.78, std::hypot(4.92, 1.40), beta, 0.4, 0.46);
  EXPECT_NEAR(f.normal_force_n, 30.1, 0.2);
  // Bad geometry: stream still rising / missing the hood.
  in.x0_m = 0.0;
  EXPECT_THROW(ana::impact_chute_trajectory(in), InputError);
  in = {};
  in.l3_m = 0.5;  // theta2 = 77 deg > atan(v_px/v_py): beta < 0
  EXPECT_THROW(ana::impact_chute_trajectory(in), InputError);
}

TEST(ThesisNumbers, HoodAttachmentMargin) {
  // The S4 stream on the hood's underside: it stays on while
  // (v cos beta)^2 >= g R2 cos theta.  The thesis's factory speed leaves a
  // margin of ~2 % in v^2 at the impact point (theta = 15.88 + 8.71 deg),
  // the 6.28 m/s that Eq. 7.2 implies ~54 %.
  const double beta = rad(8.71), theta = std::atan2(1.40, 4.92) + beta;
  const auto slow = ana::hood_attachment(std::hypot(4.92, 1.40), beta, 2.8, theta);
  EXPECT_NEAR(slow.speed_along_m_s, std::hypot(4.92, 1.40) * std::cos(beta), 1e-12);
  EXPECT_NEAR(slow.speed_to_stay_m_s, 4.998, 1e-3);
  EXPECT_NEAR(slow.margin_v2, 0.0236, 5e-4);
  EXPECT_NEAR(ana::hood_attachment(6.28, beta, 2.8, theta).margin_v2, 0.543, 2e-3);
  // Exactly at the speed to stay on, the margin is zero; slower, negative.
  const double v0 = slow.speed_to_stay_m_s / std::cos(beta);
  EXPECT_NEAR(ana::hood_attachment(v0, beta, 2.8, theta).margin_v2, 0.0, 1e-12);
  EXPECT_LT(ana::hood_attachment(0.9 * v0, beta, 2.8, theta).margin_v2, 0.0);
  EXPECT_THROW(ana::hood_attachment(5.0, beta, 2.8, rad(90.0)), InputError);
  EXPECT_THROW(ana::hood_attachment(5.0, beta, 0.0, theta), InputError);
}

// ------------------------------------------------------------------ S2 / Eq. 5.20-5.23
TEST(ThesisNumbers, SingleImpactForcesS2) {
  // Eq. 5.20 at the normal speed 1.5 m/s: t_c = 11.3 us -> F_n = 30.2 N (thesis 28.4 N
  // with an unprinted t_c; 28.4 N needs t_c = 12.0 us).
  const double tc = ana::evaluate_output("hertz-impact", {}, "t_c_hertz_s");
  EXPECT_NEAR(tc, 11.29e-6, 0.02e-6);
  const double fn = ana::evaluate_output("hertz-impact", {}, "F_n_mean_n");
  EXPECT_NEAR(fn, 30.24, 0.02);
  EXPECT_LT(rel(fn, 28.4), 0.07);
  const double fn_thesis_tc = ana::evaluate_output("hertz-impact", {{"t_c", 12.0e-6}}, "F_n_mean_n");
  EXPECT_NEAR(fn_thesis_tc, 28.44, 0.02);
  EXPECT_NEAR(ana::evaluate_output("hertz-impact", {{"t_c", 12.0e-6}}, "F_t_mean_n"), 0.6 * fn_thesis_tc, 1e-9);
}
