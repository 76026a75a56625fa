// Limiting cases and internal consistency of the chapter-2 models that the
// thesis states without worked numbers: Finnie, Bitter, Neilson-Gilchrist
// (continuity at beta0, zero limits), the bulk forms (N_p x particle),
// Table 2.1/2.3 exponents, factor identification round trip.
#include <cmath>

#include <gtest/gtest.h>

#include "util/error.hpp"
#include "analytic/abrasive_factors.hpp"
#include "analytic/erosion.hpp"
#include "analytic/registry.hpp"
#include "analytic/sliding_wear.hpp"

namespace ana = bionicwear::analytic;
using bionicwear::InputError;

namespace {
constexpr double kPi = 3.14159265358979323846;
double rad(double d) { return d * kPi / 180.0; }
double deg(double r) { return r * 180.0 / kPi; }
}  // namespace

TEST(Finnie, ContinuousAtBeta0AndClassicalAngles) {
  const double m = 1e-4, v = 10.0, c0 = 2.0, psi = 2.0, ph = 1e9;
  const auto at = [&](double b) { return ana::finnie_cutting(m, v, b, c0, psi, ph).volume_m3; };
  const double b0 = std::atan(c0 / 6.0);
  EXPECT_NEAR(deg(b0), 18.435, 1e-3);  // atan(1/3)
  EXPECT_NEAR(at(b0 - 1e-9), at(b0 + 1e-9), 1e-8 * at(b0));
  // zeta = 2/(P psi C0)[sin 2b - 3 sin^2 b] peaks at tan 2b = 2/3: 16.85 deg.
  double best = 0, best_b = 0;
  for (double d = 0.01; d < 90.0; d += 0.01)
    if (at(rad(d)) > best) best = at(rad(d)), best_b = d;
  EXPECT_NEAR(best_b, 0.5 * deg(std::atan(2.0 / 3.0)), 0.02);
  EXPECT_NEAR(at(rad(90.0)), 0.0, 1e-30);
  EXPECT_NEAR(at(rad(1e-6)), 0.0, 1e-6 * best);
  // Eq. 2.21: P_h grows as (v cos b)^(2/5), vanishes at 90 deg.
  const double p1 = ana::finnie_contact_pressure(4850, 161.2e9, 0.24, 202.8e9, 0.3, 1.0, rad(30));
  const double p32 = ana::finnie_contact_pressure(4850, 161.2e9, 0.24, 202.8e9, 0.3, 32.0, rad(30));
  EXPECT_NEAR(p32 / p1, 4.0, 1e-9);
  EXPECT_LT(ana::finnie_contact_pressure(4850, 161.2e9, 0.24, 202.8e9, 0.3, 3.0, rad(90)), 1e-5 * p1);
  // Through the registry at 90 deg (P_h -> 0 there): no cutting, no error.
  EXPECT_LT(ana::evaluate_output("finnie", {{"psi", 2.0}, {"beta_deg", 90.0}}, "volume_m3"),
            1e-20 * ana::evaluate_output("finnie", {{"psi", 2.0}, {"beta_deg", 18.0}}, "volume_m3"));
  EXPECT_THROW(ana::finnie_cutting(m, v, rad(30), c0, psi, 0.0), InputError);
}

TEST(Finnie, InertiaFormContinuousAtBeta0) {
  const double m = 1e-4, v = 10.0, c0 = 2.0, c1 = 0.5, ratio = 2.5, ph = 1e9;
  const auto at = [&](double b) { return ana::finnie_inertia_cutting(m, v, b, c0, c1, ratio, ph).volume_m3; };
  const double b0 = ana::finnie_inertia_cutting(m, v, rad(10), c0, c1, ratio, ph).beta0_rad;
  EXPECT_NEAR(b0, std::atan(2.0 / 7.0), 1e-12);  // sphere: k = 3.5
  EXPECT_NEAR(at(b0 - 1e-9), at(b0 + 1e-9), 1e-8 * at(b0));
  // No rotation (ratio -> 0, k = 1): beta0 = atan(C0/2) = 45 deg.
  EXPECT_NEAR(deg(ana::finnie_inertia_cutting(m, v, rad(10), c0, c1, 0.0, ph).beta0_rad), 45.0, 1e-9);
}

TEST(NeilsonGilchrist, ContinuityAndLimits) {
  const double m = 1e-3, v = 6.0, k0 = 4.0, ec = 1e8, ed = 2e8, ve = 0.5;
  const auto at = [&](double b) { return ana::neilson_gilchrist(m, v, b, k0, ec, ed, ve); };
  const double b0 = rad(90.0 / k0);
  EXPECT_NEAR(at(b0).beta0_rad, b0, 1e-15);
  EXPECT_NEAR(at(b0 - 1e-9).cutting, at(b0 + 1e-9).cutting, 1e-8 * at(b0).cutting);
  EXPECT_NEAR(at(b0).cutting, m * v * v * std::pow(std::cos(b0), 2) / (2 * ec), 1e-15);
  EXPECT_NEAR(at(rad(1e-7)).cutting, 0.0, 1e-12);
  // Normal incidence: no cutting, deformation m (v - v_e)^2/(2 eps_d) (Eq. 2.29).
  EXPECT_NEAR(at(rad(90)).cutting, 0.0, 1e-20);
  EXPECT_NEAR(at(rad(90)).deformation, m * (v - ve) * (v - ve) / (2 * ed), 1e-15);
  // Below the elastic limit there is no deformation wear.
  EXPECT_EQ(at(std::asin(0.4 / v)).deformation, 0.0);
  EXPECT_NEAR(at(rad(30)).total, at(rad(30)).cutting + at(rad(30)).deformation, 1e-20);
  EXPECT_THROW(ana::neilson_gilchrist(m, v, rad(30), 0.5, ec, ed, ve), InputError);
  EXPECT_THROW(ana::neilson_gilchrist(m, v, rad(95), k0, ec, ed, ve), InputError);
  // The impact-chute rate (2.48) is Neilson-Gilchrist with m -> q_b.
  const double q = ana::evaluate_output("impact-chute-wear", {{"k0", 4.0}}, "wear_rate_kg_s");
  const auto r = ana::neilson_gilchrist(27.78, 6.28, rad(8.71), 4.0, 1.3e7, 2.8e7, 0.0);
  EXPECT_NEAR(q, r.total, 1e-15);
  EXPECT_NEAR(ana::evaluate_output("impact-chute-wear", {{"k0", 4.0}}, "wear_rate_m3_s"), r.total / 7932.0, 1e-18);
}

TEST(Bitter, TransitionAndLimits) {
  // Constants chosen so that both branches matter (the printed SI forms of
  // Eq. 2.25-2.26 give C3 ~ 3e8, which zeroes 2.24b at every angle).
  ana::BitterConstants c{0.02, 0.0, 0.1};
  const double m = 1e-3, v = 10.0, ec = 1.0, ed = 2.0;
  const auto r = ana::bitter_wear(m, v, rad(30), c, ec, ed, 0.0);
  const double b0 = r.beta0_rad;
  ASSERT_GT(b0, 0.0);
  ASSERT_LT(b0, kPi / 2);
  // Bitter's transition: v cos b0 = 2 eps_c C2 (v sin b0 - v_e)^2/sqrt(v sin b0).
  const double vs = v * std::sin(b0);
  EXPECT_NEAR(v * std::cos(b0), 2 * ec * c.c2 * std::pow(vs - c.elastic_speed_m_s, 2) / std::sqrt(vs), 1e-9);
  // With C3 = 0 the two branches meet there (tangentially).
  const auto at = [&](double b) { return ana::bitter_wear(m, v, b, c, ec, ed, 0.0); };
  EXPECT_NEAR(at(b0).cutting_low_m3, at(b0).cutting_high_m3, 1e-9 * at(b0).cutting_high_m3);
  EXPECT_NEAR(at(b0 - 1e-9).cutting_m3, at(b0 + 1e-9).cutting_m3, 1e-7 * at(b0).cutting_m3);
  // 2.24a <= 2.24b everywhere when C3 = 0 (difference = -(m/2eps)(v cos b - 2 eps a)^2).
  for (double d = 1; d < 90; d += 1) EXPECT_LE(at(rad(d)).cutting_low_m3, at(rad(d)).cutting_high_m3 * (1 + 1e-12));
  // With C3 > 0 the jump at b0 is the elastic term m C3 (v sin b0 - v_e)^1.5/(2 eps_c).
  ana::BitterConstants c3{0.02, 0.01, 0.1};
  const auto j = ana::bitter_wear(m, v, b0, c3, ec, ed, 0.0);
  EXPECT_NEAR(j.beta0_rad, b0, 1e-12);  // C3 does not move b0
  EXPECT_NEAR(j.cutting_low_m3 - j.cutting_high_m3, m * 0.01 * std::pow(vs - 0.1, 1.5) / (2 * ec), 1e-12);
  // Deformation (2.29) and the elastic limit.
  EXPECT_NEAR(at(rad(90)).deformation_m3, m * std::pow(v - 0.1, 2) / (2 * ed), 1e-15);
  EXPECT_EQ(ana::bitter_deformation(m, 0.05, rad(90), 0.1, ed), 0.0);
  EXPECT_EQ(at(rad(0.01)).cutting_m3, 0.0);  // v sin b < v_e: elastic, no wear
  // Through the registry with the printed constants: it runs and reports v_e.
  const double ve = ana::evaluate_output("bitter", {{"eps_c", 1e9}, {"eps_d", 1e9}}, "v_e_m_s");
  EXPECT_GT(ve, 0.0);
  EXPECT_THROW(ana::bitter_wear(m, v, rad(30), c, -1.0, ed, 0.0), InputError);
}

TEST(ErosionFactors, IdentificationRoundTrip) {
  // Generate test losses with known eps_d, eps_c (Eq. 2.28b + 2.29, mass = rho x volume),
  // then recover them with Eq. 2.53-2.54.
  const double rho = 7932, m = 0.5, ve = 0.3, ed = 3e9, ec = 1.5e9;
  const double v90 = 20.0, v = 25.0, b = rad(40);
  const double loss90 = rho * m * (v90 - ve) * (v90 - ve) / (2 * ed);
  const double wd = rho * m * std::pow(v * std::sin(b) - ve, 2) / (2 * ed);
  const double wc = rho * m * v * v * std::pow(std::cos(b), 2) / (2 * ec);
  const auto f = ana::identify_erosion_factors(rho, m, v90, loss90, v, b, wd + wc, ve);
  EXPECT_NEAR(f.eps_d_j_m3, ed, 1e-6 * ed);
  EXPECT_NEAR(f.deformation_loss_kg, wd, 1e-9 * wd);
  EXPECT_NEAR(f.eps_c_j_m3, ec, 1e-6 * ec);
  EXPECT_NEAR(f.eps_c_printed_cos_j_m3, ec / std::cos(b), 1e-6 * ec);
  EXPECT_THROW(ana::identify_erosion_factors(rho, m, v90, loss90, v, b, 0.5 * wd, ve), InputError);
}

TEST(OtherErosion, ScalingsAndLimits) {
  const double m = 1e-3, v = 5.0;
  // O'Flynn: cutting at grazing, deformation at normal incidence.
  EXPECT_NEAR(ana::oflynn_wear(m, v, rad(90), 1.0, 1e9, 0.7, 0.3), m * v * v / 1e9 * 0.3, 1e-20);
  EXPECT_NEAR(ana::oflynn_wear(m, v, rad(1e-9), 1.0, 1e9, 0.7, 0.3), m * v * v / 1e9 * 0.7, 1e-18);
  // Mbabazi ~ (v sin b)^3.
  EXPECT_NEAR(ana::mbabazi_wear(m, v, rad(30), 1.0, 4850, 1.38e9) * 8.0,
              ana::mbabazi_wear(m, v, rad(90), 1.0, 4850, 1.38e9), 1e-25);
  // Fatigue-90 equals Mbabazi at 90 deg with eta2 = eta3/eps_C^2.
  EXPECT_NEAR(ana::fatigue90_wear(m, v, 0.04, 4850, 0.2, 1.38e9), ana::mbabazi_wear(m, v, rad(90), 1.0, 4850, 1.38e9),
              1e-25);
  // Conveyor factor: component form and printed form agree at 45 deg, differ elsewhere.
  const auto f45 = ana::conveyor_loading_factor(0.5, 2000, 4.0, rad(45));
  EXPECT_NEAR(f45.factor, f45.factor_printed, 1e-9 * f45.factor);
  const auto f30 = ana::conveyor_loading_factor(0.5, 2000, 4.0, rad(30));
  EXPECT_NEAR(f30.factor, 0.5 * 4.0 * std::cos(rad(30)) * 2000 * std::pow(4.0 * std::sin(rad(30)), 2), 1e-6);
  EXPECT_NE(f30.factor, f30.factor_printed);
  // Table 2.3 exponents act as printed: doubling v multiplies W by 2^n.
  for (int row = 1; row <= 3; ++row) {
    const auto x = ana::brittle_impact_exponents(row);
    const double w1 = ana::brittle_impact_wear(row, 1.0, 30e9, m, 2.0, 10e9, 3e6, 0.003, 300e9);
    const double w2 = ana::brittle_impact_wear(row, 1.0, 30e9, m, 4.0, 10e9, 3e6, 0.003, 300e9);
    EXPECT_NEAR(w2 / w1, std::pow(2.0, x.n), 1e-9) << row;
  }
  EXPECT_NEAR(ana::brittle_impact_exponents(3).n, 22.0 / 9.0, 1e-15);
  EXPECT_THROW(ana::brittle_impact_exponents(4), InputError);
}

TEST(SlidingModels, BulkFormsAreParticleSums) {
  // Eq. 2.4-2.6: N_p particles of F_n = P d^2 each give the bulk volume.
  const double kappa = 1e-3, p = 2e4, a = 0.5, d = 0.003, h = 1.38e9, l = 10.0;
  const auto b = ana::bulk_sliding_wear(kappa, p, a, d, h, l);
  EXPECT_NEAR(b.particle_count, a / (d * d), 1e-9);
  EXPECT_NEAR(b.volume_m3, b.particle_count * ana::archard_wear(kappa / h, b.force_per_particle_n, l), 1e-20);
  // Eq. 2.7 x N_p (with F_n = P d^2) = Eq. 2.10; Eq. 2.11 = 2.6 + 2.10.
  ana::RollingInputs r{0.5, p * d * d, 1e-5, 4.0, 3.0, h, 0.3, 0.01, 1.5, d, p, a, kappa, l};
  const auto w = ana::rolling_wear(r);
  EXPECT_NEAR(w.cycles_to_failure, std::pow(30.0, 1.5), 1e-9);
  EXPECT_NEAR(w.bulk_rolling_m3, w.particle_volume_m3 * a / (d * d), 1e-9 * w.bulk_rolling_m3);
  EXPECT_NEAR(w.bulk_abrasive_m3, b.volume_m3 + w.bulk_rolling_m3, 1e-20);
  // Eq. 2.17 = 2.18, and bulk brittle wear ~ d_p^(2(u-1)).
  for (int row = 1; row <= 3; ++row) {
    const auto s1 = ana::brittle_sliding_wear(row, 1.0, p, d, a, 3e6, 10e9, 300e9, l);
    EXPECT_NEAR(s1.bulk_volume_m3, s1.bulk_volume_2_18_m3, 1e-9 * s1.bulk_volume_m3);
    const auto s2 = ana::brittle_sliding_wear(row, 1.0, p, 2 * d, a, 3e6, 10e9, 300e9, l);
    const auto x = ana::brittle_sliding_exponents(row);
    EXPECT_NEAR(s2.bulk_volume_m3 / s1.bulk_volume_m3, std::pow(2.0, 2 * (x.u - 1)), 1e-9);
  }
  // Eq. 2.1: transient wear saturates at A0.
  EXPECT_NEAR(ana::transient_sliding_wear(2e-9, 0.5, 1e3), 2e-9, 1e-20);
  EXPECT_NEAR(ana::transient_sliding_wear(2e-9, 0.5, 1e-6), 2e-9 * 0.5e-6, 1e-20);
  EXPECT_NEAR(ana::archard_kappa_asperity(0.6), 0.2, 1e-15);
  EXPECT_NEAR(ana::archard_kappa_cone(0.5, rad(45)), 1.0 / kPi, 1e-15);
}

TEST(RobertsFactors, StraightAndCurved) {
  EXPECT_NEAR(ana::roberts_straight_factor(1e4, 2.0, rad(45), 1e3), 20.0, 1e-9);
  // R1 = 0: straight chute, J_n = g sin(theta_L) (Eq. 2.15).
  EXPECT_NEAR(ana::chute_normal_acceleration(5.0, 0.0, rad(30), 9.81), 9.81 * 0.5, 1e-12);
  EXPECT_NEAR(ana::chute_normal_acceleration(5.0, 2.0, rad(30), 9.81), 12.5 + 4.905, 1e-12);
  const auto f = ana::roberts_chute_factor(27.78, 5.0, 5.0, rad(25), 0.2, 2.0, rad(30), 9.81);
  EXPECT_NEAR(f.factor, 27.78 * 5.0 * std::tan(rad(25)) / (5.0 * 0.2) * (12.5 + 4.905), 1e-9);
  EXPECT_THROW(ana::roberts_straight_factor(1e4, 2.0, rad(90), 1e3), InputError);
}
