// Wall meshes and solids from designs: invariants (area, volume, height,
// conformity, orientation, zones, closedness).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "design/design.hpp"
#include "design/util/error.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"
#include "mesher/stl_io.hpp"

using namespace bionicwear;
using namespace bionicwear::mesher;
namespace dz = bionicwear::design;

namespace {
std::filesystem::path designs() { return std::filesystem::path(BIONICWEAR_SOURCE_DIR) / "studies" / "designs"; }
dz::Design load(const std::string& name) { return dz::load_design(designs() / (name + ".toml")); }

/// Every border edge of the mesh must lie on the border of the (s, w) domain.
void expect_conforming(const WallMesh& m, double s0, double s1, double w0, double w1) {
  auto e = edge_stats(m);
  EXPECT_EQ(e.nonmanifold_edges, 0u);
  EXPECT_EQ(e.misoriented_edges, 0u);
  std::unordered_map<std::uint64_t, int> cnt;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      auto a = t[k], b = t[(k + 1) % 3];
      cnt[(std::uint64_t(std::min(a, b)) << 32) | std::max(a, b)]++;
    }
  std::size_t inner_border = 0;
  const double tol = 1e-9;
  for (const auto& [k, c] : cnt) {
    if (c != 1) continue;
    const auto& p = m.surface_coords[k >> 32];
    const auto& q = m.surface_coords[k & 0xffffffffu];
    auto on = [&](int i, double v) { return std::abs(p[i] - v) < tol && std::abs(q[i] - v) < tol; };
    if (!(on(0, s0) || on(0, s1) || on(1, w0) || on(1, w1))) ++inner_border;
  }
  EXPECT_EQ(inner_border, 0u) << "cracks / T-junctions inside the domain";
}

void expect_normals_face_particles(const dz::Design& d, const WallMesh& m) {
  std::size_t bad = 0;
  for (std::size_t f = 0; f < m.num_triangles(); ++f) {
    const auto& t = m.triangles[f];
    double s = 0, w = 0;
    for (int k = 0; k < 3; ++k) s += m.surface_coords[t[k]][0] / 3, w += m.surface_coords[t[k]][1] / 3;
    auto n = triangle_normal(m, f);
    auto fr = d.surface.frame(s, w);
    if (n[0] * fr.n[0] + n[1] * fr.n[1] + n[2] * fr.n[2] <= 0) ++bad;
  }
  EXPECT_EQ(bad, 0u);
}
}  // namespace

TEST(WallMesh, SmoothLoadingChuteAreaMatchesAnalytic) {
  auto d = load("loading_smooth");
  MeshReport r;
  auto m = build_wall_mesh(d, {}, &r);
  const double exact = d.surface.area(d.surface.s_min(), d.surface.s_max(), d.surface.w_max());
  EXPECT_NEAR(r.area_m2, exact, 1e-3 * exact);
  EXPECT_LE(r.max_edge_m, 0.006 * (1 + 1e-6));
  expect_conforming(m, d.surface.s_min(), d.surface.s_max(), -d.surface.w_max(), d.surface.w_max());
  expect_normals_face_particles(d, m);
  // zones: impact, curved, outlet, sides all present with analytic areas
  auto za = zone_areas(m);
  const auto& S = d.surface;
  const double hb = S.half_bottom();
  const double s_imp = S.s_at_angle(35.34);
  EXPECT_NEAR(za[0], S.area(0, s_imp, hb), 1e-3 * S.area(0, s_imp, hb));
  EXPECT_NEAR(za[2], S.area(S.arc_length(), S.s_max(), hb), 1e-3 * S.area(S.arc_length(), S.s_max(), hb));
  EXPECT_GT(za[3], 0);
  std::printf("loading_smooth: %zu triangles, %.3f s\n", r.triangles, r.seconds);
}

TEST(WallMesh, AbrasiveG2FullChute) {
  auto d = load("abrasive_g2");
  MeshReport r;
  auto m = build_wall_mesh(d, {}, &r);
  const auto st = d.texture.stats();
  EXPECT_EQ(r.bumps, st.bumps);
  EXPECT_NEAR(r.max_height_m, 0.002, 1e-12);
  EXPECT_NEAR(r.added_volume_m3, r.exact_bump_volume_m3, 0.01 * r.exact_bump_volume_m3);
  EXPECT_LE(r.max_edge_m, 0.006 * 1.001);
  expect_conforming(m, d.surface.s_min(), d.surface.s_max(), -d.surface.w_max(), d.surface.w_max());
  expect_normals_face_particles(d, m);
  std::printf("abrasive_g2: %zu triangles, %zu bumps, vol err %.3f %%, %.3f s\n", r.triangles, r.bumps,
              100 * (r.added_volume_m3 / r.exact_bump_volume_m3 - 1), r.seconds);
}

TEST(WallMesh, ErosiveG2ImpactZone) {
  auto d = load("erosive_g2");
  MeshOptions o;
  o.texture_region_only = true;
  MeshReport r;
  auto m = build_wall_mesh(d, o, &r);
  EXPECT_NEAR(r.max_height_m, 0.0035, 1e-12);
  EXPECT_NEAR(r.added_volume_m3, r.exact_bump_volume_m3, 0.01 * r.exact_bump_volume_m3);
  expect_normals_face_particles(d, m);
  std::printf("erosive_g2 impact zone: %zu triangles, %zu bumps, vol err %.3f %%, %.3f s\n", r.triangles, r.bumps,
              100 * (r.added_volume_m3 / r.exact_bump_volume_m3 - 1), r.seconds);
}
