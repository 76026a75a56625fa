// Contact mechanics closed forms (thesis Eq. 5.17, 5.20-5.23, Table 5.2).
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "util/error.hpp"
#include "analytic/contact_models.hpp"

namespace ana = bionicwear::analytic;
using bionicwear::InputError;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

TEST(ContactModels, EffectiveModulusOreOnSteelMatchesThesis) {
  // Table 5.2 with ore G = 65 GPa, nu = 0.24 and steel G = 78 GPa, nu = 0.30.
  const double es = ana::effective_modulus_from_shear(65e9, 0.24, 78e9, 0.30);
  EXPECT_NEAR(es, 96.74e9, 0.001 * 96.74e9);  // thesis: 96.74 GPa
  const double ee = ana::effective_modulus(ana::youngs_modulus_from_shear(65e9, 0.24), 0.24,
                                           ana::youngs_modulus_from_shear(78e9, 0.30), 0.30);
  EXPECT_NEAR(es, ee, 1e-9 * es);
  // Rigid counter-body: E* = E1 / (1 - nu1^2).
  EXPECT_NEAR(ana::effective_modulus(200e9, 0.3, kInf, 0.3), 200e9 / 0.91, 1.0);
}

TEST(ContactModels, EffectiveRadiusAndMass) {
  EXPECT_DOUBLE_EQ(ana::effective_radius(0.002), 0.002);
  EXPECT_DOUBLE_EQ(ana::effective_radius(0.002, 0.002), 0.001);
  EXPECT_DOUBLE_EQ(ana::effective_mass(2.0, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(ana::effective_mass(3.0), 3.0);
  EXPECT_NEAR(ana::effective_shear_modulus(65e9, 0.3, 65e9, 0.3), 65e9 / 3.4, 1.0);
  EXPECT_THROW(ana::effective_radius(-1.0), InputError);
  EXPECT_THROW(ana::effective_radius(kInf, kInf), InputError);
  EXPECT_THROW(ana::effective_mass(0.0), InputError);
}

TEST(ContactModels, RayleighStepMatchesThesis) {
  // Eq. 5.17 for the S1/S2 ore sphere; thesis: 3.50e-6 s = 187 % t_R.
  const double tr = ana::rayleigh_time_step(0.002, 4850.0, 65e9, 0.24);
  EXPECT_NEAR(tr, 3.50e-6 / 1.87, 0.005 * tr);
  // Hand value: pi*0.002*sqrt(4850/65e9)/(0.1631*0.24+0.8766).
  EXPECT_NEAR(tr, 1.8743e-6, 1e-9);
  // 1.0-2.5e-6 s is quoted as 50-130 % of t_R.
  EXPECT_NEAR(1.0e-6 / tr, 0.53, 0.03);
  EXPECT_NEAR(2.5e-6 / tr, 1.33, 0.03);
  EXPECT_THROW(ana::rayleigh_time_step(-0.002, 4850.0, 65e9, 0.24), InputError);
  EXPECT_THROW(ana::rayleigh_time_step(0.002, 4850.0, 65e9, 0.6), InputError);
}

TEST(ContactModels, HertzContactTimeAndOverlapAreConsistent) {
  const double m = ana::sphere_mass(0.002, 4850.0);
  const double es = ana::effective_modulus_from_shear(65e9, 0.24, 78e9, 0.30);
  const double v = 1.5;
  const auto h = ana::hertz_impact(m, 0.002, es, v);
  // Energy balance at peak overlap: (1/2) m v^2 = (8/15) E* sqrt(R) d^(5/2).
  EXPECT_NEAR(0.5 * m * v * v, 8.0 / 15.0 * es * std::sqrt(0.002) * std::pow(h.max_overlap_m, 2.5),
              1e-9 * m * v * v);
  // t_c v / d_max = 2.87 (16/15)^(2/5) = 2.9432 (the classical Hertz value).
  const double ratio = h.contact_time_s * v / h.max_overlap_m;
  EXPECT_NEAR(ratio, 2.87 * std::pow(16.0 / 15.0, 0.4), 1e-9);
  // Scaling t ~ v^(-1/5).
  EXPECT_NEAR(ana::hertz_contact_time(m, 0.002, es, 32.0 * v) / h.contact_time_s, 0.5, 1e-12);
  // S2 order of magnitude: ~11 us (the "independent fine-step integration" of SPEC §3: 12.8 us).
  EXPECT_GT(h.contact_time_s, 9e-6);
  EXPECT_LT(h.contact_time_s, 14e-6);
  EXPECT_THROW(ana::hertz_contact_time(m, 0.002, es, 0.0), InputError);
}

TEST(ContactModels, ImpulseMomentumOnS2) {
  // S2: 3 m/s at 30 deg, e = 0.4, mu = 0.6.  Eq. 5.22 with a contact time t_c
  // gives F_n = m v sin(b)(1+e)/t_c.  The thesis prints 28.4 N / 17.2 N but not
  // its t_c; 28.4 N needs t_c = m*2.1/28.4.  Check the model's own consistency.
  const double m = ana::sphere_mass(0.002, 4850.0);
  const double tc = m * 3.0 * 0.5 * 1.4 / 28.4;
  const auto f = ana::impulse_momentum_forces(m, 3.0, 30.0 * kPi / 180.0, 0.4, 0.6, tc);
  EXPECT_NEAR(f.normal_speed_in_m_s, 1.5, 1e-12);
  EXPECT_NEAR(f.normal_speed_out_m_s, 0.6, 1e-12);
  EXPECT_NEAR(f.normal_force_n, 28.4, 1e-9);
  EXPECT_NEAR(f.tangential_force_n, 17.04, 1e-9);  // thesis: 17.2 N (0.6 x 28.4 = 17.04)
  EXPECT_NEAR(tc, 12.0e-6, 0.1e-6);
  EXPECT_THROW(ana::impulse_momentum_forces(m, 3.0, 0.5, 0.0, 0.6, tc), InputError);
  EXPECT_THROW(ana::impulse_momentum_forces(m, 3.0, 0.5, 1.2, 0.6, tc), InputError);
  EXPECT_THROW(ana::impulse_momentum_forces(m, 3.0, 2.0, 0.4, 0.6, tc), InputError);
}

TEST(ContactModels, StreamForcesOnS4) {
  // Eq. 7.2-7.3: 37 N / 17 N at beta = 8.71 deg, e = 0.4, mu = 0.46 with
  // the (unprinted) impact speed reconstructed from 37 N: v = 6.28 m/s.
  const double beta = 8.71 * kPi / 180.0;
  const double v = 37.0 / (27.78 * std::sin(beta) * 1.4);
  EXPECT_NEAR(v, 6.28, 0.01);
  const auto f = ana::stream_impact_forces(27.78, v, beta, 0.4, 0.46);
  EXPECT_NEAR(f.normal_force_n, 37.0, 1e-9);
  EXPECT_NEAR(f.tangential_force_n, 17.0, 0.05);
  EXPECT_THROW(ana::stream_impact_forces(-1.0, v, beta, 0.4, 0.46), InputError);
}
