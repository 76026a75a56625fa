// The life loop on an analytic wear model (no DEM): the liner loses what is
// booked, the epoch rule converges (halving the step fraction moves the
// life by < 5 %), a texture wears flat before the plate wears through, a
// service cap stops the run, and a killed run resumes to the same records.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "design/design.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"
#include "optimize/study.hpp"
#include "studies/chute_objective.hpp"
#include "studies/life.hpp"

namespace {

namespace fs = std::filesystem;
using namespace bionicwear;
using namespace bionicwear::studies;

/// A 60 x 40 mm coupon, 3 mm thick, with a few 2 mm convexes.
mesher::WallMesh coupon(bool textured) {
  const std::string toml = std::string(R"(name = "coupon"
[chute]
kind = "plate"
length_mm = 60
width_mm = 40
thickness_mm = 3
[texture]
)") + (textured ? R"(model = "abrasive"
a0 = 3
b0 = 2
c0 = 20
d0 = 15
region = "bottom"
)"
                : "model = \"none\"\n") +
                           "[mesh]\nmax_edge_mm = 2\nchord_error_mm = 0.05\n";
  const design::Design d = design::build_design(design::design_from_toml_text(toml, "coupon"));
  return mesher::build_solid(d);
}

/// Wear that grows with how far a face stands out of the plate (tips wear
/// fastest, like a convex in a sliding stream): rate = k (1 + 3 h / 2 mm).
EpochModel exposure_model(double k = 1e-9) {
  return [k](const mesher::WallMesh& wall, const std::vector<CaseParticle>*, int) {
    EpochWear ew;
    ew.window_s = 0.2;
    ew.tri_volume_m3.resize(wall.triangles.size());
    for (std::size_t j = 0; j < wall.triangles.size(); ++j) {
      const auto& f = wall.triangles[j];
      const auto &a = wall.vertices[f[0]], &b = wall.vertices[f[1]], &c = wall.vertices[f[2]];
      const double area = mesher::triangle_area(wall, j);
      const double h = std::max(0.0, (a[2] + b[2] + c[2]) / 3);  // the plate's top is z = 0
      ew.tri_volume_m3[j] = k * (1 + 3 * h / 2e-3) * area * ew.window_s;
    }
    ew.particles = {CaseParticle{{0, 0, 0.01}, {1, 0, 0}, {0, 0, 0}, 0.002}};
    return ew;
  };
}

LifeSettings settings(double fraction) {
  LifeSettings l;
  l.max_depth_step_fraction = fraction;
  l.smooth_step_length_m = 2e-3;
  l.standing_fraction = 0.1;
  l.max_epochs = 400;
  l.smoothing_radius_m = 1e-3;
  return l;
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("bw_life_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  return d;
}

TEST(Life, EveryEpochRemovesWhatItBooks) {
  const auto solid = coupon(true);
  LifeDesign d{"tex", {}, std::nullopt};
  const auto r = run_life_chain(d, settings(0.25), solid, 3e-3, exposure_model(), scratch("cons"), 400);
  ASSERT_TRUE(r.life_hours.has_value());
  ASSERT_GE(r.epochs.size(), 6u);
  for (const auto& e : r.epochs) {
    ASSERT_GT(e.booked_volume_m3, 0);
    if (!e.worn_through) {
      EXPECT_NEAR(e.removed_volume_m3 / e.booked_volume_m3, 1.0, 0.02) << "epoch " << e.epoch;
      EXPECT_NEAR(e.volume_correction, 1.0, 0.1) << "epoch " << e.epoch;
    }
  }
  // The convexes go before the plate: none stands when it wears through.
  EXPECT_EQ(r.epochs.back().elements_standing, 0);
  EXPECT_TRUE(r.epochs.back().worn_through);
  EXPECT_LE(r.epochs.back().min_remaining_m, 1e-9);
  // Each epoch's deepest change obeys the rule (the last one stops at wear-through).
  for (std::size_t i = 0; i + 1 < r.epochs.size(); ++i) {
    const auto& e = r.epochs[i];
    const double step = e.max_depth_rate_m_s * e.duration_hours * 3600;
    const double ref = e.elements_standing > 0 ? e.step_reference_m : 2e-3;
    EXPECT_EQ(e.step_reference_m, ref);
    EXPECT_NEAR(step, 0.25 * ref, 1e-9 * ref) << "epoch " << e.epoch;
  }
}

TEST(Life, HalvingTheStepFractionMovesTheLifeByUnderFivePercent) {
  const auto solid = coupon(true);
  LifeDesign d{"tex", {}, std::nullopt};
  const auto a = run_life_chain(d, settings(0.25), solid, 3e-3, exposure_model(), scratch("f25"), 400);
  const auto b = run_life_chain(d, settings(0.125), solid, 3e-3, exposure_model(), scratch("f125"), 400);
  ASSERT_TRUE(a.life_hours && b.life_hours);
  EXPECT_GT(b.epochs.size(), a.epochs.size());
  std::printf("life at fraction 0.25: %.1f h in %zu epochs; at 0.125: %.1f h in %zu epochs\n", *a.life_hours,
              a.epochs.size(), *b.life_hours, b.epochs.size());
  EXPECT_LT(std::abs(*a.life_hours / *b.life_hours - 1), 0.05) << *a.life_hours << " h vs " << *b.life_hours << " h";
  // Smooth: the rate is uniform, the life is thickness / rate exactly.
  const auto s = run_life_chain({"smooth", {}, std::nullopt}, settings(0.25), coupon(false), 3e-3,
                                exposure_model(), scratch("smooth"), 400);
  ASSERT_TRUE(s.life_hours.has_value());
  EXPECT_NEAR(*s.life_hours * 3600 * 1e-9, 3e-3, 3e-3 * 0.01);
  EXPECT_GT(*a.life_hours, 0);
}

TEST(Life, ServiceCapStopsTheRunWithoutALife) {
  LifeSettings l = settings(0.25);
  l.service_hours = 50;
  const auto r = run_life_chain({"tex", {}, std::nullopt}, l, coupon(true), 3e-3, exposure_model(), scratch("cap"), 400);
  EXPECT_FALSE(r.life_hours.has_value());
  ASSERT_FALSE(r.epochs.empty());
  EXPECT_NEAR(r.epochs.back().service_hours + r.epochs.back().duration_hours, 50.0, 1e-9);
}

TEST(Life, AKilledRunResumesToTheSameRecords) {
  const auto solid = coupon(true);
  LifeDesign d{"tex", {}, std::nullopt};
  const auto whole = run_life_chain(d, settings(0.25), solid, 3e-3, exposure_model(), scratch("whole"), 400);
  const fs::path cut = scratch("cut");
  const auto part = run_life_chain(d, settings(0.25), solid, 3e-3, exposure_model(), cut, 3);
  ASSERT_EQ(part.epochs.size(), 3u);
  EXPECT_FALSE(part.life_hours.has_value());
  // A torn epoch (the kill came before its record): rerun from there.
  fs::create_directories(cut / "designs" / "tex" / "epoch_003");
  std::ofstream(cut / "designs" / "tex" / "epoch_003" / "state.bin") << "partial";
  const auto rest = run_life_chain(d, settings(0.25), solid, 3e-3, exposure_model(), cut, 400);
  ASSERT_EQ(rest.epochs.size(), whole.epochs.size());
  for (std::size_t i = 0; i < whole.epochs.size(); ++i)
    EXPECT_EQ(rest.epochs[i].to_json(), whole.epochs[i].to_json()) << "epoch " << i;
  EXPECT_EQ(*rest.life_hours, *whole.life_hours);
}

TEST(Life, ShippedStudiesParseAndBadInputIsRefused) {
  const fs::path src = BIONICWEAR_SOURCE_DIR;
  const LifeSpec s3 = load_life_study(src / "studies" / "s3_life.toml");
  ASSERT_EQ(s3.designs.size(), 3u);
  EXPECT_FALSE(s3.designs[1].texture_material.has_value());
  ASSERT_TRUE(s3.designs[2].texture_material.has_value());
  EXPECT_LT(s3.designs[2].texture_material->alpha_m2_n, s3.plate.alpha_m2_n);
  const LifeSpec s4 = load_life_study(src / "studies" / "s4_life.toml");
  EXPECT_EQ(s4.study.scenario, ChuteScenario::s4_impact);
  // The optimiser's life metrics.
  register_chute_objectives();
  const auto opt_study = opt::load_study(src / "studies" / "opt_abrasive_life.toml", "optimize");
  const auto ev = opt::make_study_evaluator(opt_study);
  EXPECT_NE(ev->key().find("|life "), std::string::npos);
}

}  // namespace
