// Wall meshes and solids from designs: invariants (area, volume, height,
// conformity, orientation, zones, closedness).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <unordered_map>
#include <sys/wait.h>
#include <unistd.h>

#include "design/design.hpp"
#include "util/error.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"
#include "tests/mesher/design_files.hpp"
#include "mesher/stl_io.hpp"

using namespace bionicwear;
using namespace bionicwear::mesher;
namespace dz = bionicwear::design;

namespace {
using test_files::designs;
using test_files::load;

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

namespace {
dz::Design plate_design(const std::string& texture) {
  return dz::build_design(dz::design_from_toml_text(
      "[chute]\nkind = \"plate\"\nlength_mm = 53\nwidth_mm = 48\nthickness_mm = 6\n" + texture +
          "\n[mesh]\nmax_edge_mm = 1\nchord_error_mm = 0.01\n",
      "plate.toml"));
}
const char* kPlateAbrasive = "[texture]\nmodel = \"abrasive\"\na0 = 3\nb0 = 2\nc0 = 10\nd0 = 10\n";
const char* kPlateErosive = "[texture]\nmodel = \"erosive\"\n";

double volume_error(const dz::Design& d, double chord_mm) {
  MeshOptions o;
  o.chord_error_m = chord_mm * 1e-3;
  MeshReport r;
  build_wall_mesh(d, o, &r);
  return r.added_volume_m3 / r.exact_bump_volume_m3 - 1;
}
}  // namespace

TEST(WallMesh, BumpVolumeConvergesWithChordError) {
  for (const char* tex : {kPlateAbrasive, kPlateErosive}) {
    auto d = plate_design(tex);
    const double e1 = volume_error(d, 0.04), e2 = volume_error(d, 0.01), e3 = volume_error(d, 0.0025);
    std::printf("volume error at chord 0.04 / 0.01 / 0.0025 mm: %.4f %% / %.4f %% / %.4f %%\n", 100 * e1, 100 * e2,
                100 * e3);
    EXPECT_LT(std::abs(e2), 0.01);
    EXPECT_LT(std::abs(e3), std::abs(e1));
    EXPECT_LT(std::abs(e3), 0.002);
  }
}

TEST(WallMesh, ChordErrorIndependentOfMaxEdgeAndCoarseOption) {
  auto d = plate_design(kPlateErosive);
  MeshOptions fine, coarse;
  fine.max_edge_m = coarse.max_edge_m = 0.002;
  coarse.thesis_like_coarse = true;
  MeshReport rf, rc;
  build_wall_mesh(d, fine, &rf);
  build_wall_mesh(d, coarse, &rc);
  EXPECT_NEAR(rf.added_volume_m3, rf.exact_bump_volume_m3, 0.01 * rf.exact_bump_volume_m3);
  EXPECT_LE(rf.max_edge_m, 0.002 * 1.001);
  EXPECT_LT(rc.triangles, rf.triangles / 3);
  EXPECT_NEAR(rc.max_height_m, 0.0035, 1e-12);  // ridges keep their crest
  EXPECT_GT(std::abs(rc.added_volume_m3 / rc.exact_bump_volume_m3 - 1), 0.05);  // pyramids lose volume
}

TEST(Solid, PlateCouponClosedAndVolume) {
  auto d = plate_design(kPlateAbrasive);
  MeshReport r;
  auto s = build_solid(d, {}, &r);
  auto c = check_solid(s);
  EXPECT_TRUE(c.ok()) << c.problem;
  const double base = 0.053 * 0.048 * 0.006;
  EXPECT_NEAR(c.volume_m3, base + r.added_volume_m3, 1e-9 * base);
  EXPECT_NEAR(c.volume_m3 - base, r.exact_bump_volume_m3, 0.01 * r.exact_bump_volume_m3);
  EXPECT_EQ(r.bumps, 23u);  // 5 rows of 5 / 4 / 5 / 4 / 5 (staggered) in 53 x 48 mm
  // STL round trip of the solid keeps area and volume and stays closed
  auto p = std::filesystem::temp_directory_path() / "bw_plate_solid.stl";
  write_stl(s, p);
  auto back = read_stl(p);
  EXPECT_EQ(back.num_triangles(), s.num_triangles());
  EXPECT_NEAR(mesh_area(back), mesh_area(s), 1e-5 * mesh_area(s));
  EXPECT_NEAR(mesh_signed_volume(back), c.volume_m3, 1e-4 * c.volume_m3);
  EXPECT_EQ(edge_stats(back).boundary_edges, 0u);
  EXPECT_TRUE(check_solid(back).ok());
  std::filesystem::remove(p);
}

TEST(Solid, ThesisChutesAreValidSolids) {
  {
    auto d = load("abrasive_g2");
    MeshReport r;
    auto s = build_solid(d, {}, &r);  // the liner plate of the bottom
    auto c = check_solid(s);
    EXPECT_TRUE(c.ok()) << c.problem;
    const auto& S = d.surface;
    const double t = 0.006, A = S.area(S.s_min(), S.s_max(), S.half_bottom());
    // curved plate volume: A t (1 + t / (2R)) on the arc part; polyhedral error << bump volume
    const double base = t * (A + S.arc_length() * 2 * S.half_bottom() * t / (2 * 2.0));
    EXPECT_NEAR(c.volume_m3, base + r.exact_bump_volume_m3, 0.1 * r.exact_bump_volume_m3);
  }
  {
    // trough liner with the side walls, a periodic slice, a slice with sides ignored
    auto d = load("erosive_g2");
    MeshOptions o;
    o.s_end_m = 0.3;  // before the textured impact zone: bottom + sides
    o.solid_include_sides = true;
    EXPECT_TRUE(check_solid(build_solid(d, o)).ok());
    MeshOptions q;
    q.slice_width_m = 0.014;
    q.texture_region_only = true;
    auto c = check_solid(build_solid(d, q));
    EXPECT_TRUE(c.ok()) << c.problem;
  }
}

TEST(Slice, PeriodicStripAbrasive) {
  auto d = load("abrasive_g2");
  MeshOptions o;
  o.slice_width_m = 0.060;  // 2 d0
  MeshReport r;
  auto m = build_wall_mesh(d, o, &r);
  const auto& S = d.surface;
  expect_conforming(m, S.s_min(), S.s_max(), -0.03, 0.03);
  // 2 bumps per row in a 2 d0 strip
  const long rows = static_cast<long>(std::floor((S.arc_length() - 0.001 - 0.006) / 0.040)) + 1;
  EXPECT_EQ(static_cast<long>(r.bumps), 2 * rows);
  EXPECT_NEAR(r.added_volume_m3, r.exact_bump_volume_m3, 0.01 * r.exact_bump_volume_m3);
  // no side walls, periodic borders: same s samples on both borders, all flat
  std::vector<double> lo, hi;
  for (const auto& p : m.surface_coords) {
    if (std::abs(p[1] + 0.03) < 1e-12) {
      lo.push_back(p[0]);
      EXPECT_EQ(p[2], 0.0);
    }
    if (std::abs(p[1] - 0.03) < 1e-12) {
      hi.push_back(p[0]);
      EXPECT_EQ(p[2], 0.0);
    }
  }
  std::sort(lo.begin(), lo.end());
  std::sort(hi.begin(), hi.end());
  EXPECT_EQ(lo, hi);
  for (auto z : m.zone) EXPECT_NE(z, static_cast<ZoneId>(dz::Zone::sides));
  EXPECT_THROW(build_wall_mesh(d, MeshOptions{.slice_width_m = 0.045}), InputError);  // not k d0
}

TEST(Slice, PeriodicStripErosiveRidgesRunThrough) {
  auto d = load("erosive_g2");
  MeshOptions o;
  o.slice_width_m = 0.014;  // 2 f0
  o.texture_region_only = true;
  MeshReport r;
  auto m = build_wall_mesh(d, o, &r);
  const auto& reg = d.texture.region();
  expect_conforming(m, reg.s0, reg.s1, -0.007, 0.007);
  // ridge cross-sections on both borders match: same (s, h) pairs
  std::vector<std::pair<double, double>> lo, hi;
  for (const auto& p : m.surface_coords) {
    if (std::abs(p[1] + 0.007) < 1e-12) lo.push_back({p[0], p[2]});
    if (std::abs(p[1] - 0.007) < 1e-12) hi.push_back({p[0], p[2]});
  }
  std::sort(lo.begin(), lo.end());
  std::sort(hi.begin(), hi.end());
  ASSERT_EQ(lo.size(), hi.size());
  double maxh = 0;
  for (std::size_t i = 0; i < lo.size(); ++i) {
    EXPECT_NEAR(lo[i].first, hi[i].first, 1e-12);
    EXPECT_NEAR(lo[i].second, hi[i].second, 1e-12);
    maxh = std::max(maxh, lo[i].second);
  }
  EXPECT_NEAR(maxh, 0.0035, 1e-12);  // the ridges cross the border at full height
  EXPECT_NEAR(r.added_volume_m3, r.exact_bump_volume_m3, 0.01 * r.exact_bump_volume_m3);
}

TEST(WallMesh, EveryThesisGroupMeshes) {
  const auto t0 = std::chrono::steady_clock::now();
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(designs())) {
    const std::string name = f.path().stem().string();
    if (name.rfind("abrasive_", 0) != 0 && name.rfind("erosive_", 0) != 0) continue;
    SCOPED_TRACE(name);
    auto d = dz::load_design(f.path());
    if (!d.params.texture.material.empty()) continue;  // a group in another material (the life study's), not a group
    // A periodic slice holding whole texture periods (the full layouts are
    // checked in test_design; full chutes are meshed in the tests above).
    MeshOptions o;
    o.texture_region_only = name[0] == 'e';
    o.slice_width_m = name[0] == 'e' ? 2 * d.params.texture.erosive.f0_m : d.params.texture.abrasive.d0_m;
    MeshReport r;
    auto m = build_wall_mesh(d, o, &r);
    const double h = d.params.texture.model == dz::TextureModel::abrasive ? d.params.texture.abrasive.b0_m
                                                                          : d.params.texture.erosive.j0_m;
    EXPECT_NEAR(r.max_height_m, h, 1e-12);
    EXPECT_NEAR(r.added_volume_m3, r.exact_bump_volume_m3, 0.01 * r.exact_bump_volume_m3);
    EXPECT_GT(r.bumps, 10u);
    auto e = edge_stats(m);
    EXPECT_EQ(e.nonmanifold_edges + e.misoriented_edges, 0u);
    ++n;
  }
  EXPECT_EQ(n, 2 + 3 * 4 + 3 * 6);
  std::printf("%d group designs meshed in %.1f s\n", n,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

namespace {
/// A scratch folder for one test, removed at its end (also when it fails).
struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& tag)
      : path(std::filesystem::temp_directory_path() / (tag + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};
}  // namespace

TEST(Cli, MeshWritesClosedStlAndRejectsBadDesigns) {
  const ScratchDir scratch("bw_cli_mesh_");
  const auto& dir = scratch.path;
  const std::string cli = BIONICWEAR_CLI;
  // (the full erosive hood solid, ~0.9 M triangles, takes ~9 s: see docs/geometry.md;
  // here its impact zone)
  for (const char* name : {"abrasive_g2", "erosive_g2"}) {
    const auto out = dir / (std::string(name) + ".stl");
    const std::string cmd = cli + " mesh " + (designs() / (std::string(name) + ".toml")).string() + " -o " +
                            out.string() + (name[0] == 'e' ? " --texture-only" : "") + " > " +
                            (dir / "log.txt").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    auto m = read_stl(out);
    auto e = edge_stats(m);
    EXPECT_EQ(e.boundary_edges, 0u);
    EXPECT_EQ(e.nonmanifold_edges, 0u);
    EXPECT_EQ(e.misoriented_edges, 0u);
    EXPECT_GT(mesh_signed_volume(m), 0);
  }
  // wall mesh as VTP with zone tags
  {
    const std::string cmd = cli + " mesh " + (designs() / "abrasive_g2.toml").string() + " --wall-only -o " +
                            (dir / "wall.vtp").string() + " > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_TRUE(std::filesystem::exists(dir / "wall.vtp"));
  }
  // invalid design -> exit 2 with the rule named
  {
    std::ofstream(dir / "bad.toml") << "[texture]\nmodel = \"abrasive\"\na0 = 1.5\n";
    const std::string cmd =
        cli + " mesh " + (dir / "bad.toml").string() + " -o " + (dir / "bad.stl").string() + " 2> " + (dir / "err.txt").string();
    const int rc = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2);
    std::ifstream err(dir / "err.txt");
    std::string text((std::istreambuf_iterator<char>(err)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("a0 = 1.5 mm: rule a0 >= b0 (b0 = 2.0 mm)"), std::string::npos) << text;
    EXPECT_FALSE(std::filesystem::exists(dir / "bad.stl"));
  }
}

TEST(Cli, FormatsPreviewAndJson) {
  const ScratchDir scratch("bw_cli_fmt_");
  const auto& dir = scratch.path;
  std::ofstream(dir / "plate.toml") << "[chute]\nkind = \"plate\"\n[texture]\nmodel = \"erosive\"\n[mesh]\nmax_edge_mm = 2\n";
  const std::string base = std::string(BIONICWEAR_CLI) + " mesh " + (dir / "plate.toml").string();
  auto run = [&](const std::string& args) { return std::system((base + " " + args + " > /dev/null 2>&1").c_str()); };
  ASSERT_EQ(run("-o " + (dir / "a.stl").string() + " --format stl-ascii --preview " + (dir / "p.png").string()), 0);
  auto a = read_stl(dir / "a.stl");
  EXPECT_EQ(edge_stats(a).boundary_edges, 0u);
  EXPECT_TRUE(std::filesystem::exists(dir / "p.png"));
  ASSERT_EQ(run("-o " + (dir / "w.obj").string() + " --wall-only --coarse --bumps " + (dir / "b.csv").string()), 0);
  {
    std::ifstream csv(dir / "b.csv");
    int lines = 0;
    for (std::string l; std::getline(csv, l);) ++lines;
    EXPECT_GT(lines, 10);
  }
  ASSERT_EQ(run("-o " + (dir / "w.vtp").string() + " --wall-only --max-edge 1"), 0);
  EXPECT_GT(std::filesystem::file_size(dir / "w.vtp"), 1000u);
  EXPECT_NE(run("-o " + (dir / "x.stl").string() + " --format ply"), 0);
  const std::string json = (dir / "s.json").string();
  ASSERT_EQ(std::system((base + " -o " + (dir / "b.stl").string() + " --json > " + json).c_str()), 0);
  std::ifstream jf(json);
  std::string text((std::istreambuf_iterator<char>(jf)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"self_intersection_free\": true"), std::string::npos) << text;
}
