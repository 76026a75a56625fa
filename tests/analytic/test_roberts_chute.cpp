// Roberts' curved-chute flow and wear rate (thesis Eq. 6.1-6.3, 2.41-2.46),
// thesis S3 zone 2.
#include <cmath>

#include <gtest/gtest.h>

#include "util/error.hpp"
#include "analytic/chute_flow.hpp"
#include "analytic/registry.hpp"

namespace ana = bionicwear::analytic;
using bionicwear::InputError;

namespace {
constexpr double kPi = 3.14159265358979323846;
double rad(double d) { return d * kPi / 180.0; }
}  // namespace

TEST(RobertsChute, ZoneTwoWearRateMatchesThesis) {
  const auto r = ana::roberts_chute_wear(ana::ChuteFlowInputs{});
  // Thesis 6.3.3: 1.68e-10 m^3/s (DEM: 1.72e-10).  Ours: 1.691e-10 (+0.6 %).
  EXPECT_NEAR(r.wear_rate_m3_s, 1.68e-10, 0.01 * 1.68e-10);
  // Quadrature agrees with the closed-form integral.
  EXPECT_NEAR(r.wear_rate_m3_s, r.wear_rate_closed_form_m3_s, 1e-12 * r.wear_rate_m3_s);
  // Gamma from v0 = 5.34 m/s at 28.36 deg: thesis -4.68, ours -4.549.  Gamma is
  // the small difference of v0^2 = 28.52 and the particular part 31.37 (x e^{2 mu theta0}),
  // so the printed 5.34 m/s (3 digits) fixes it only to about +-0.05... +-0.15; see
  // GammaIsSensitiveToV0.
  EXPECT_NEAR(r.gamma_m2_s2, -4.68, 0.03 * 4.68);
  EXPECT_NEAR(r.gamma_m2_s2, -4.5488, 1e-3);
}

TEST(RobertsChute, GammaIsSensitiveToV0) {
  ana::ChuteFlowInputs in;
  in.entry_speed_m_s = 5.332;  // 0.15 % below the printed 5.34 m/s
  const auto r = ana::roberts_chute_wear(in);
  EXPECT_NEAR(r.gamma_m2_s2, -4.68, 0.01);
  EXPECT_NEAR(r.wear_rate_m3_s, 1.68e-10, 0.01 * 1.68e-10);
}

TEST(RobertsChute, VelocityProfileSolvesTheFlowEquation) {
  // d(v^2)/dtheta + 2 mu v^2 = 2 g R (cos theta - mu sin theta), v(theta0) = v0.
  const double R = 2.0, mu = 0.47, g = 9.81;
  const double gamma = ana::chute_gamma(R, mu, g, 5.34, rad(28.36));
  EXPECT_NEAR(ana::chute_v2(R, mu, g, gamma, rad(28.36)), 5.34 * 5.34, 1e-12);
  for (double deg = 30.0; deg <= 80.0; deg += 5.0) {
    const double t = rad(deg), h = 1e-5;
    const double dv2 = (ana::chute_v2(R, mu, g, gamma, t + h) - ana::chute_v2(R, mu, g, gamma, t - h)) / (2 * h);
    const double lhs = dv2 + 2 * mu * ana::chute_v2(R, mu, g, gamma, t);
    EXPECT_NEAR(lhs, 2 * g * R * (std::cos(t) - mu * std::sin(t)), 1e-6) << deg;
  }
}

TEST(RobertsChute, FrictionlessLimitIsEnergyConservation) {
  // mu = 0: v^2 = v0^2 + 2 g R (sin theta - sin theta0) (drop along the arc).
  ana::ChuteFlowInputs in;
  in.friction = 0.0;
  const auto r = ana::roberts_chute_wear(in);
  const double v2s = 5.34 * 5.34 + 2 * 9.81 * 2.0 * (std::sin(rad(35.34)) - std::sin(rad(28.36)));
  EXPECT_NEAR(r.speed_start_m_s, std::sqrt(v2s), 1e-9);
  EXPECT_NEAR(r.wear_rate_m3_s, r.wear_rate_closed_form_m3_s, 1e-12 * r.wear_rate_m3_s);
}

TEST(RobertsChute, PrintedEquation242DiffersFromSolution) {
  // The printed exp(-mu theta) of Eq. 2.42 is reported for comparison; it is
  // not the solution, and the two differ by ~1 % on S3.
  const auto r = ana::roberts_chute_wear(ana::ChuteFlowInputs{});
  EXPECT_NE(r.wear_rate_eq_2_42_m3_s, r.wear_rate_m3_s);
  EXPECT_NEAR(r.wear_rate_eq_2_42_m3_s / r.wear_rate_m3_s, 1.0, 0.02);
}

TEST(RobertsChute, CurvedChuteChapterTwoFormIsSameIntegral) {
  // Eq. 2.41 from theta = 0 with kappa1/H_e = alpha equals Eq. 6.1 with theta0 = start = 0.
  ana::ChuteFlowInputs in;
  in.entry_angle_rad = 0.0;
  in.start_angle_rad = 0.0;
  in.end_angle_rad = rad(60.0);
  in.entry_speed_m_s = 3.0;
  const double q = ana::roberts_chute_wear(in).wear_rate_m3_s;
  const double q2 = ana::evaluate_output(
      "curved-chute-wear",
      {{"v0", 3.0}, {"theta_m_deg", 60.0}, {"kappa1", 3.0e-13 * 1.38e9}, {"H_e", 1.38e9}},
      "wear_rate_m3_s");
  EXPECT_NEAR(q, q2, 1e-12 * q);
}

TEST(RobertsChute, RejectsBadInput) {
  ana::ChuteFlowInputs in;
  in.radius_m = -2.0;
  EXPECT_THROW(ana::roberts_chute_wear(in), InputError);
  in = {};
  in.mass_flow_kg_s = -1.0;
  EXPECT_THROW(ana::roberts_chute_wear(in), InputError);
  in = {};
  in.end_angle_rad = rad(30.0);  // before start
  EXPECT_THROW(ana::roberts_chute_wear(in), InputError);
  in = {};
  in.friction = 3.0;  // the stream stops: v^2 < 0 before theta_end
  try {
    ana::roberts_chute_wear(in);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("v^2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("v0 = 5.34"), std::string::npos) << e.what();
  }
}

TEST(RobertsChute, PrintedEquation246IsTheIntegralOfPrinted242) {
  // Eq. 2.46 literally, from theta = 0 with v(0) = v0.
  const double R = 2.0, mu = 0.47, g = 9.81, v0 = 3.0, tm = rad(60.0), kappa = 0.414, H = 1.38e9, q = 27.78;
  const double d = 4 * mu * mu + 1;
  const double eq246 = kappa * q / H *
                       (6 * R * g * mu * std::sin(tm) / d + 4 * R * g * mu * mu * (std::cos(tm) - 1) / d -
                        2 * R * g * (std::cos(tm) - 1) / d + (6 * R * g / d - v0 * v0 / mu) * (std::exp(-tm * mu) - 1) -
                        R * g * (std::cos(tm) - 1));
  const double printed = ana::evaluate_output(
      "curved-chute-wear", {{"v0", v0}, {"theta_m_deg", 60.0}, {"kappa1", kappa}, {"H_e", H}},
      "wear_rate_printed_eq_2_46_m3_s");
  EXPECT_NEAR(printed, eq246, 1e-12 * std::fabs(eq246));
  // ... and differs from the solution of the flow equation.
  const double solved = ana::evaluate_output(
      "curved-chute-wear", {{"v0", v0}, {"theta_m_deg", 60.0}, {"kappa1", kappa}, {"H_e", H}}, "wear_rate_m3_s");
  EXPECT_GT(std::fabs(solved - eq246), 1e-3 * std::fabs(eq246));
}

TEST(RobertsChute, FeedVelocityAndEquivalentFriction) {
  // S3 feed: 0.2 m/s horizontal, 5.33 m/s vertical at first contact (Table 6.8);
  // Eq. 2.44-2.45 (physics reading) with the horizontal distance that gives
  // v_y0 = 5.33 m/s returns v0 = 5.334 m/s, the thesis's 5.34 m/s to 0.2 %.
  const double d = 5.33 * 0.2 / 9.81;
  const auto f = ana::chute_feed_velocity(0.2, d, 9.81);
  EXPECT_NEAR(f.vy0_m_s, 5.33, 1e-12);
  EXPECT_NEAR(f.v0_m_s, std::hypot(0.2, 5.33), 1e-12);
  EXPECT_NEAR(f.v0_m_s, 5.34, 0.002 * 5.34);
  // Eq. 2.43.
  EXPECT_NEAR(ana::equivalent_friction(0.4, 0.5, 0.105, 0.3), 0.47, 1e-12);
  EXPECT_THROW(ana::equivalent_friction(0.4, 1.5, 0.1, 0.3), InputError);
  EXPECT_THROW(ana::chute_feed_velocity(0.0, d, 9.81), InputError);
}
