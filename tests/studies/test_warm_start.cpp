// Warm starts from another design's stream: a periodic slice re-laid onto
// another width, particles the new wall overlaps (or holds inside a
// texture element) removed, and a case continuing from a smooth chute's
// state on a textured wall of another slice width.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "dem/walls/primitives.hpp"
#include "design/design.hpp"
#include "studies/chute_case.hpp"
#include "studies/fidelity.hpp"
#include "studies/operating.hpp"
#include "studies/warm_start.hpp"

using namespace bionicwear;
using studies::CaseParticle;

namespace {
/// Rows of particles of radius r along y, pitch p, across [-w/2, w/2).
std::vector<CaseParticle> rows(double w, double p, double r, int nrows) {
  std::vector<CaseParticle> out;
  for (int k = 0; k < nrows; ++k)
    for (double y = -0.5 * w + 0.5 * p; y < 0.5 * w; y += p) {
      CaseParticle c;
      c.x = {0.01 * k, y, 0.005};
      c.v = {1.0 * k, 0, 0};
      c.r = r;
      out.push_back(c);
    }
  return out;
}
double min_gap_across(const std::vector<CaseParticle>& ps, double w) {
  double g = 1e300;
  for (const auto& a : ps)
    for (const auto& b : ps) {
      if (a.x[0] != b.x[0] || a.x[1] <= b.x[1]) continue;
      const double d = std::abs(b.x[1] + w - a.x[1]);  // b's image beyond +w/2
      g = std::min(g, d - a.r - b.r);
    }
  return g;
}
mesher::WallMesh join(mesher::WallMesh a, const mesher::WallMesh& b) {
  const auto base = static_cast<std::uint32_t>(a.vertices.size());
  a.zone.clear();
  a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
  for (auto t : b.triangles) a.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  return a;
}
mesher::WallMesh flipped(mesher::WallMesh m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}
}  // namespace

TEST(WarmStart, SliceRelaidOntoAWiderSliceKeepsTheStreamPerWidth) {
  const auto ps = rows(0.030, 0.0025, 0.001, 3);  // 12 per row
  EXPECT_EQ(studies::relay_periodic_slice(ps, 0.030, 0.030, 0.05).size(), ps.size());
  const auto wide = studies::relay_periodic_slice(ps, 0.030, 0.045, 0.05);
  EXPECT_EQ(wide.size(), 3u * 18u);  // 1.5 x the particles, none cut: the pitch divides both widths
  for (const auto& p : wide) {
    EXPECT_GE(p.x[1], -0.0225);
    EXPECT_LT(p.x[1], 0.0225);
  }
  EXPECT_GE(min_gap_across(wide, 0.045), 0.0025 - 0.002 - 1e-12);
  // A narrower slice, velocities carried with each copy.
  const auto narrow = studies::relay_periodic_slice(ps, 0.030, 0.020, 0.05);
  EXPECT_EQ(narrow.size(), 3u * 8u);
  for (const auto& p : narrow) EXPECT_EQ(p.v[0], 100.0 * p.x[0]);
}

TEST(WarmStart, TheCutDropsOneOfEachPairThatOverlapsAcrossTheNewBoundary) {
  const auto ps = rows(0.030, 0.0025, 0.001, 2);
  // 44 mm: 18 per row fit, but the last and the first are 1.5 mm apart
  // across the boundary, 0.5 mm = 50 % of r overlapping: one goes.
  std::size_t cut = 0;
  const auto relaid = studies::relay_periodic_slice(ps, 0.030, 0.044, 0.05, &cut);
  EXPECT_EQ(relaid.size(), 2u * 17u);
  EXPECT_EQ(cut, 2u);
  EXPECT_GE(min_gap_across(relaid, 0.044), -0.05 * 0.001);
  // A tolerance above the overlap keeps them.
  EXPECT_EQ(studies::relay_periodic_slice(ps, 0.030, 0.044, 0.6).size(), 2u * 18u);
}

TEST(WarmStart, ParticlesTheWallOverlapsOrHoldsInsideAreRemoved) {
  // A floor z = 0 with a 6 x 6 x 4 mm block standing on it.
  const mesher::WallMesh floor = dem::make_plane({-0.02, -0.02, 0}, {0.04, 0, 0}, {0, 0.04, 0}, 0.004);
  const mesher::WallMesh block = dem::make_box({-0.003, -0.003, 0}, {0.003, 0.003, 0.004}, 0.001, false);
  const mesher::WallMesh wall = join(floor, block);
  const double r = 0.002;
  auto at = [&](double x, double y, double z) {
    CaseParticle c;
    c.x = {x, y, z};
    c.r = r;
    return c;
  };
  std::vector<CaseParticle> ps = {
      at(0.012, 0.0, r - 0.00001),  // resting on the floor (0.5 % of r): kept
      at(-0.012, 0.0, r * 0.8),     // pressed 20 % into the floor: removed
      at(0.0, 0.0, 0.004 + 0.0005), // 1.5 mm above the block's top: removed
      at(0.0, 0.0, 0.010),          // well above the block: kept
      at(0.012, 0.012, 0.010),      // in flight: kept
      at(-0.012, 0.012, 0.0021),    // resting: kept
  };
  std::vector<CaseParticle> inside = ps;
  CaseParticle small = at(0.0, 0.0, 0.0028);  // inside the block, 1.2 mm below its top
  small.r = 0.0008;
  inside.push_back(small);
  for (const auto& m : {wall, flipped(wall)}) {  // either facing of the triangles
    auto a = inside;
    EXPECT_EQ(studies::drop_wall_overlaps(a, m, 0.05, 0.008, 0.04), 3u);
    ASSERT_EQ(a.size(), 4u);
    EXPECT_EQ(a[0].x[0], 0.012);
    EXPECT_EQ(a[1].x[2], 0.010);
    // Full width (period 0): overlaps only, the particle inside stays.
    auto b = inside;
    EXPECT_EQ(studies::drop_wall_overlaps(b, m, 0.05, 0.008, 0.0), 2u);
  }
}

TEST(WarmStart, ACaseContinuesFromTheSmoothStreamOnATexturedSliceOfAnotherWidth) {
  const std::filesystem::path designs = std::filesystem::path(BIONICWEAR_SOURCE_DIR) / "studies" / "designs";
  const studies::OperatingPoint op = studies::s3_operating_point();
  const design::DesignParams smooth = design::load_design_params(designs / "loading_smooth.toml");
  design::DesignParams g2 = design::load_design_params(designs / "abrasive_g2.toml");
  design::set_parameter(g2, "d0", 20.0);  // 20 mm period: another slice width than the smooth's 30 mm
  studies::FidelitySettings f = studies::default_fidelity(studies::ChuteScenario::s3_loading,
                                                          studies::Fidelity::fast, 0.030);
  f.sim_time_s = 0.1;
  f.window_begin_s = 0.05;
  f.window_end_s = 0.1;
  f.steady_auto = false;
  const studies::ChuteCaseResult cold = studies::run_chute_case(smooth, op, f, 3);
  ASSERT_GT(cold.final_particles.size(), 100u);
  studies::FidelitySettings fw = studies::default_fidelity(studies::ChuteScenario::s3_loading,
                                                           studies::Fidelity::fast, 0.020);
  ASSERT_NE(fw.slice_width_m, f.slice_width_m);
  fw.window_length_s = 0.01;
  studies::WarmStart w;
  w.particles = &cold.final_particles;
  w.resettle_s = 0.005;
  w.max_overlap_fraction = 0.05;
  w.slice_width_m = f.slice_width_m;
  w.source = "smooth stream";
  const studies::ChuteCaseResult r = studies::run_chute_case(g2, op, fw, 3, {}, {}, &w);
  EXPECT_TRUE(r.warm_start);
  EXPECT_EQ(r.warm_source, "smooth stream");
  EXPECT_EQ(r.to_json()["warm_start"], "smooth stream");
  EXPECT_NEAR(r.simulated_time_s, 0.015, 1e-4);  // to the chunk
  EXPECT_NEAR(r.window_begin_s, 0.005, 1e-4);
  // The texture stands where the smooth bottom's stream lay: some of the
  // state is left out, never more than it holds.
  const double laid = cold.final_particles.size() * fw.slice_width_m / f.slice_width_m;
  EXPECT_GT(r.warm_dropped, 0u);
  EXPECT_LT(static_cast<double>(r.warm_dropped), 0.5 * laid);
  EXPECT_GT(r.max_particles, static_cast<std::size_t>(0.5 * laid));
}
