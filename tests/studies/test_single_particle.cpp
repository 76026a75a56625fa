// The thesis's single-particle sensitivity tables regenerated
// (studies/single_particle.hpp): S1 pin-on-disk wear follows alpha (F + m g) l
// for every factor of Table 5.10; the S2 impact energies move with the
// factors of Table 5.13 as the physics says they must.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <unistd.h>

#include <fmt/format.h>

#include "studies/single_particle.hpp"

using namespace bionicwear::studies;
namespace fs = std::filesystem;

namespace {
/// The points of one factor (by label), in sweep order.
std::vector<const SensitivityPoint*> factor_points(const SensitivityStudy& st, const std::string& label) {
  std::vector<const SensitivityPoint*> out;
  size_t idx = 0;
  for (const auto& f : st.factors)
    for (size_t k = 0; k < f.values.size(); ++k, ++idx)
      if (f.label == label) out.push_back(&st.points[idx]);
  return out;
}
std::vector<double> series(const std::vector<const SensitivityPoint*>& pts, const std::string& key) {
  std::vector<double> y;
  for (const auto* p : pts) {
    EXPECT_TRUE(p->ok) << p->key << " = " << p->value << ": " << p->error;
    if (p->ok) y.push_back(p->result[key].get<double>());
  }
  return y;
}
void expect_rising(const std::vector<double>& y, const std::string& what) {
  for (size_t i = 1; i < y.size(); ++i) EXPECT_GT(y[i], y[i - 1]) << what << " at " << i;
}
}  // namespace

TEST(SingleParticleSensitivity, S1WearFollowsArchardForEveryFactor) {
  const SensitivityStudy st = run_single_particle_sensitivity("s1");
  size_t n = 0;
  for (const auto& f : st.factors) n += f.values.size();
  ASSERT_EQ(st.points.size(), n);
  EXPECT_GE(st.factors.size(), 9u);  // Table 5.10's nine variables (+ Figs. 5.17, 5.18)
  for (const auto& p : st.points) {
    ASSERT_TRUE(p.ok) << p.key << " = " << p.value << ": " << p.error;
    EXPECT_NEAR(p.result["relative_error"].get<double>(), 0.0, 0.01) << p.key << " = " << p.value;
  }
  // Fig. 5.16: wear per revolution linear in the indentation force; the
  // thesis's fit y = 0.8992 x + 0.0017 (1e-12 m^3, x in N).
  const auto w = series(factor_points(st, "indentation force"), "wear_per_revolution_m3");
  ASSERT_EQ(w.size(), 4u);
  const double slope = (w[3] - w[0]) / (9.0 - 3.0) * 1e12;
  EXPECT_NEAR(slope, 0.8992, 0.005);
  EXPECT_NEAR(w[0] * 1e12 - 3 * slope, 0.0017, 0.001);  // the gravity share
  // Fig. 5.14: heavier particles add m g: a small rise with the radius.
  expect_rising(series(factor_points(st, "particle radius"), "wear_per_revolution_m3"), "S1 radius");
}

TEST(SingleParticleSensitivity, S2EnergiesMoveWithTheImpactFactors) {
  const SensitivityStudy st = run_single_particle_sensitivity("s2");
  for (const char* label : {"particle radius", "particle density", "particle velocity"}) {
    expect_rising(series(factor_points(st, label), "cutting_energy_J"), std::string(label) + " E_c");
    expect_rising(series(factor_points(st, label), "deformation_energy_J"), std::string(label) + " E_d");
  }
  // Friction caps the tangential force: E_c rises, E_d (normal) does not move.
  const auto fr = factor_points(st, "coefficient of static friction");
  expect_rising(series(fr, "cutting_energy_J"), "friction E_c");
  const auto ed = series(fr, "deformation_energy_J");
  for (double v : ed) EXPECT_NEAR(v / ed.front(), 1.0, 0.005);
  // Steeper impacts put more energy into the normal direction (Fig. 5.31);
  // E_c is largest at shallow-to-medium angles and falls towards normal impact.
  const auto ang = factor_points(st, "impact angle, 5 deg steps");
  expect_rising(series(ang, "deformation_energy_J"), "angle E_d");
  const auto ec = series(ang, "cutting_energy_J");
  ASSERT_EQ(ec.size(), 12u);
  EXPECT_LT(ec.back(), 0.5 * *std::max_element(ec.begin(), ec.end()));
  EXPECT_LT(ec.front(), 0.6 * *std::max_element(ec.begin(), ec.end()));
  // Report files: CSV with a row per point, the Markdown table, data for the plots.
  const fs::path dir = fs::temp_directory_path() / fmt::format("bw_sens_{}", ::getpid());
  fs::create_directories(dir);
  std::vector<std::string> warnings;
  const std::string md = write_single_particle_sensitivity(st, dir, warnings);
  EXPECT_NE(md.find("| impact angle (deg) | 15, 30, 45, 60 |"), std::string::npos);
  std::ifstream csv(dir / "s2_sensitivity.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_EQ(static_cast<size_t>(std::count(text.begin(), text.end(), '\n')), st.points.size() + 1);
  EXPECT_TRUE(fs::exists(dir / "s2_factor0.dat"));
  fs::remove_all(dir);
}

TEST(SingleParticleSensitivity, UnknownScenarioIsAnError) {
  EXPECT_THROW(run_single_particle_sensitivity("s3"), std::exception);
}
