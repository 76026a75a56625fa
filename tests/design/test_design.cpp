// design/: chute parametrisations, texture layouts, rules, design files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "design/design.hpp"
#include "design/preview.hpp"
#include "util/error.hpp"

using namespace bionicwear;
using namespace bionicwear::design;
constexpr double kPi = std::numbers::pi;

namespace {
std::filesystem::path designs() { return std::filesystem::path(BIONICWEAR_SOURCE_DIR) / "studies" / "designs"; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}
DesignParams abrasive() {
  DesignParams p;
  p.chute = loading_defaults();
  p.texture.model = TextureModel::abrasive;
  return p;
}
DesignParams erosive() {
  DesignParams p;
  p.chute = impact_defaults();
  p.texture.model = TextureModel::erosive;
  p.mesh.max_edge_m = 0.002;
  return p;
}
}  // namespace

TEST(Chute, LoadingFrameAndArc) {
  ChuteSurface S(loading_defaults());
  const double R = 2.0;
  EXPECT_NEAR(S.arc_length(), R * (64.15 - 20) * kPi / 180, 1e-12);
  // first contact where the tangent is 28.36 deg from vertical
  const double s = S.s_at_angle(28.36);
  auto f = S.centreline(s);
  EXPECT_NEAR(std::acos(-f.t[2]) * 180 / kPi, 28.36, 1e-9);  // angle from the downward vertical
  EXPECT_NEAR(norm(f.point), R, 1e-12);                         // arc centre at the origin
  EXPECT_NEAR(f.e_w[1], 1.0, 1e-12);                            // w along +y
  EXPECT_GT(f.t[0], 0);                                         // flow in +x
  EXPECT_LT(f.t[2], 0);                                         // downhill
  EXPECT_GT(f.n[2], 0);                                         // particles above the bottom
  // tangent = dP/ds on the arc, the outlet and across the joint
  for (double ss : {0.1, 1.0, S.arc_length() - 1e-4, S.arc_length() + 0.1}) {
    const double h = 1e-6;
    auto d = sub(S.point(ss + h, 0.05), S.point(ss - h, 0.05));
    auto t = S.centreline(ss).t;
    EXPECT_NEAR(d[0] / (2 * h), t[0], 1e-6);
    EXPECT_NEAR(d[2] / (2 * h), t[2], 1e-6);
  }
  // zones
  EXPECT_EQ(S.zone_at(S.s_at_angle(30), 0), Zone::impact);
  EXPECT_EQ(S.zone_at(S.s_at_angle(50), 0), Zone::curved);
  EXPECT_EQ(S.zone_at(S.arc_length() + 0.2, 0), Zone::outlet);
  EXPECT_EQ(S.zone_at(1.0, 0.12), Zone::sides);
  // side wall at 45 deg reaching the top width B1 = 0.3 m
  auto top = S.point(1.0, S.w_max());
  auto bot = S.point(1.0, S.half_bottom());
  auto c = S.centreline(1.0);
  EXPECT_NEAR(dot(sub(top, bot), c.e_w), 0.05, 1e-12);
  EXPECT_NEAR(dot(sub(top, bot), c.n), 0.05, 1e-12);
  EXPECT_NEAR(std::abs(dot(S.point(1.0, S.w_max()), {0, 1, 0})), 0.15, 1e-12);
  // side normal faces the particles (towards the chute axis)
  auto fs = S.frame(1.0, 0.13);
  EXPECT_LT(dot(fs.n, c.e_w), 0);
  EXPECT_GT(dot(fs.n, c.n), 0);
}

TEST(Chute, ImpactHoodFrame) {
  ChuteSurface S(impact_defaults());
  auto f = S.centreline(S.s_at_angle(25));
  EXPECT_NEAR(std::atan2(-f.t[2], f.t[0]) * 180 / kPi, 25, 1e-9);  // below horizontal
  EXPECT_LT(f.n[2], 0);                                             // particles below the hood
  EXPECT_NEAR(f.e_w[1], -1.0, 1e-12);
  EXPECT_NEAR(norm(f.point), 2.8, 1e-12);
  EXPECT_EQ(S.zone_at(S.s_at_angle(25), 0), Zone::impact);
  // exact area of bottom + sides
  const double hb = 0.05, slant = 0.06 / std::sin(kPi / 4), L = S.arc_length();
  EXPECT_NEAR(S.area(0, L, S.w_max()), L * 0.1 + 2 * L * (slant - 0.5 / 2.8 * std::sin(kPi / 4) * slant * slant), 1e-12);
  (void)hb;
}

TEST(Texture, AbrasiveG2CountsAndDerivedQuantities) {
  auto d = build_design(abrasive());
  const auto& r = d.texture.region();
  EXPECT_NEAR(r.s1 - r.s0, d.surface.arc_length(), 1e-12);
  const double a = 0.003, b = 0.002, c0 = 0.040, d0 = 0.030, m = 0.0005;
  const long rows = static_cast<long>(std::floor((r.s1 - r.s0 - 2 * m - 2 * a) / c0)) + 1;
  const double half = 0.1 - m - b;
  const long even = 2 * static_cast<long>(std::floor(half / d0)) + 1;
  const long odd = 2 * static_cast<long>(std::floor(half / d0 + 0.5));
  const long expected = (rows + 1) / 2 * even + rows / 2 * odd;
  auto st = d.texture.stats();
  EXPECT_EQ(static_cast<long>(st.bumps), expected);
  // density ~ 1 / (c0 d0)
  EXPECT_NEAR(static_cast<double>(st.bumps) * c0 * d0 / r.area(), 1.0, 0.1);
  EXPECT_NEAR(st.added_volume_m3, static_cast<double>(st.bumps) * 2.0 / 3.0 * kPi * a * b * b, 1e-15);
  EXPECT_NEAR(st.max_height_m, b, 1e-15);
  EXPECT_NEAR(st.area_fraction, static_cast<double>(st.bumps) * kPi * a * b / r.area(), 1e-12);
  // height field: b0 at every centre, 0 between
  for (const auto& bump : d.texture.bumps()) EXPECT_NEAR(d.height(bump.s, bump.w), b, 1e-15);
  EXPECT_EQ(d.height(d.texture.bumps()[0].s + 0.5 * c0, d.texture.bumps()[0].w), 0.0);
  // staggered: consecutive rows shifted by d0/2
  std::vector<double> w_row0, w_row1;
  const double s_first = d.texture.bumps()[0].s;
  for (const auto& bump : d.texture.bumps()) {
    if (std::abs(bump.s - s_first) < 1e-9) w_row0.push_back(bump.w);
    if (std::abs(bump.s - s_first - c0) < 1e-9) w_row1.push_back(bump.w);
  }
  ASSERT_FALSE(w_row0.empty());
  ASSERT_FALSE(w_row1.empty());
  EXPECT_NEAR(std::fmod(std::abs(w_row1[0] - w_row0[0]), d0), d0 / 2, 1e-9);
  // no bump straddles the region border
  for (const auto& bump : d.texture.bumps()) {
    double s0, s1, w0, w1;
    bump.bounds(s0, s1, w0, w1);
    EXPECT_GE(s0, r.s0);
    EXPECT_LE(s1, r.s1);
    EXPECT_GE(w0, r.w0);
    EXPECT_LE(w1, r.w1);
  }
}

TEST(Texture, ErosiveG2RidgesAndSpikes) {
  auto d = build_design(erosive());
  auto st = d.texture.stats();
  const auto& r = d.texture.region();
  EXPECT_NEAR(r.s1 - r.s0, 2.8 * 10 * kPi / 180, 1e-12);
  const long ridges = static_cast<long>(std::floor((r.s1 - r.s0 - 2 * 0.0005 - 0.0035) / 0.018)) + 1;
  EXPECT_EQ(static_cast<long>(st.ridges), ridges);
  // 2 spike rows per gap ((18 - 3.5 - 1 - 3) / 7 -> 2), 13 spikes per row ((100 - 1 - 3) / 7 -> 13 + 1)
  const long per_row = 2 * static_cast<long>(std::floor((0.05 - 0.0005 - 0.0015) / 0.007)) + 1;
  EXPECT_EQ(static_cast<long>(st.convexes), (ridges - 1) * 2 * per_row);
  EXPECT_NEAR(st.max_height_m, 0.0035, 1e-15);
  for (const auto& b : d.texture.bumps()) {
    if (b.shape == Bump::Shape::ridge) {
      EXPECT_NEAR(d.height(b.s, b.w), 0.0035, 1e-15);
      EXPECT_NEAR(b.a, 0.00175, 1e-15);
    } else {
      EXPECT_NEAR(d.height(b.s, b.w), 0.0015, 1e-15);
    }
  }
  double vol = 0;
  for (const auto& b : d.texture.bumps()) vol += b.volume();
  EXPECT_NEAR(st.added_volume_m3, vol, 1e-18);
}

TEST(Texture, RidgeAngleAndCones) {
  auto p = erosive();
  p.texture.erosive.ridge_angle_deg = 20;
  p.texture.erosive.spike_shape = ErosiveParams::SpikeShape::cone;
  auto d = build_design(p);
  auto st = d.texture.stats();
  EXPECT_GT(st.ridges, 10u);
  EXPECT_GT(st.spikes, 100u);
  for (const auto& b : d.texture.bumps())
    if (b.shape == Bump::Shape::ridge) {
      EXPECT_NEAR(b.angle_rad, -20 * kPi / 180, 1e-12);
    }
}

TEST(Rules, ViolationsNameKeyValueRule) {
  auto p = abrasive();
  p.texture.abrasive.a0_m = 0.0015;
  EXPECT_EQ(message_of([&] { build_design(p); }), "a0 = 1.5 mm: rule a0 >= b0 (b0 = 2.0 mm) so particles can pass");
  p.texture.enforce_rules = false;  // exploration: allowed
  EXPECT_NO_THROW(build_design(p));
  p = abrasive();
  p.texture.abrasive.b0_m = 0.0032;
  p.texture.abrasive.a0_m = 0.004;
  EXPECT_NE(message_of([&] { build_design(p); }).find("b0 = 3.2 mm: rule convex height <= d50"), std::string::npos);
  p = abrasive();
  p.texture.abrasive.c0_m = 0.0025;
  EXPECT_NE(message_of([&] { build_design(p); }).find("c0 = 2.5 mm: rule c0 > 2 a0"), std::string::npos);
  p.texture.enforce_rules = false;  // still refused: the convexes would overlap
  EXPECT_NE(message_of([&] { build_design(p); }).find("overlap"), std::string::npos);
  p.texture.allow_overlap = true;
  EXPECT_NO_THROW(build_design(p));
  auto e = erosive();
  e.texture.erosive.j0_m = 0.0014;
  EXPECT_NE(message_of([&] { build_design(e); }).find("j0 = 1.4 mm: rule j0 > e0 (e0 = 1.5 mm)"), std::string::npos);
  e = erosive();
  e.texture.erosive.e0_m = 0.0025;
  e.texture.erosive.j0_m = 0.0045;
  EXPECT_NE(message_of([&] { build_design(e); }).find("e0 = 2.5 mm: rule e0 <= d50/2 + 0.5 mm"), std::string::npos);
}

TEST(Rules, NonPhysicalAlwaysRejected) {
  auto p = abrasive();
  p.texture.enforce_rules = false;
  p.texture.abrasive.b0_m = -0.001;
  EXPECT_NE(message_of([&] { build_design(p); }).find("b0 = -1.0 mm: rule: must be > 0"), std::string::npos);
  p = abrasive();
  p.chute.radius_m = 0;
  EXPECT_NE(message_of([&] { build_design(p); }).find("chute.radius_mm"), std::string::npos);
}

TEST(DesignFile, ShippedDesignsLoadAndBuild) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(designs())) {
    if (f.path().extension() != ".toml") continue;
    SCOPED_TRACE(f.path().string());
    auto d = load_design(f.path());
    EXPECT_EQ(d.params.name, f.path().stem().string());
    if (d.params.texture.model != TextureModel::none) {
      EXPECT_GT(d.texture.stats().bumps, 10u);
    }
    ++n;
  }
  EXPECT_GE(n, 4 + 3 * 4 + 3 * 6);
  // the groups of Table 6.9 / 7.3
  EXPECT_DOUBLE_EQ(load_design_params(designs() / "abrasive_b0_g4.toml").texture.abrasive.b0_m, 0.003);
  EXPECT_DOUBLE_EQ(load_design_params(designs() / "erosive_h0_g1.toml").texture.erosive.h0_m, 0.016);
}

TEST(DesignFile, UnknownKeysAndBadValuesAreNamed) {
  EXPECT_NE(message_of([] { design_from_toml_text("[texture]\nmodel = \"abrasive\"\na1 = 3\n", "x.toml"); })
                .find("x.toml: texture.a1 = 3: unknown key"),
            std::string::npos);
  EXPECT_NE(message_of([] { design_from_toml_text("colour = 1\n", "x.toml"); }).find("x.toml: colour = 1: unknown key"),
            std::string::npos);
  EXPECT_NE(message_of([] { design_from_toml_text("[chute]\nkind = \"spiral\"\n", "x.toml"); }).find("chute.kind"),
            std::string::npos);
  EXPECT_NE(message_of([] { design_from_toml_text("[texture]\nmodel = \"erosive\"\na0 = 3\n", "x.toml"); })
                .find("x.toml: texture.a0 = 3: unknown key"),
            std::string::npos);
  EXPECT_NE(message_of([] { design_from_toml_text("[chute\n", "x.toml"); }).find("x.toml:1"), std::string::npos);
  EXPECT_NE(message_of([] { load_design(designs() / "no_such.toml"); }).find("no_such.toml"), std::string::npos);
}

TEST(DesignFile, MmInFileSiInside) {
  auto p = design_from_toml_text(
      "[chute]\nkind = \"impact\"\nbottom_width_mm = 120\n[texture]\nmodel = \"erosive\"\ne0 = 1.25\nh0 = 20\n"
      "[mesh]\nmax_edge_mm = 1.5\n");
  EXPECT_DOUBLE_EQ(p.chute.bottom_width_m, 0.12);
  EXPECT_DOUBLE_EQ(p.chute.radius_m, 2.8);  // impact default
  EXPECT_DOUBLE_EQ(p.texture.erosive.e0_m, 0.00125);
  EXPECT_DOUBLE_EQ(p.texture.erosive.h0_m, 0.020);
  EXPECT_DOUBLE_EQ(p.mesh.max_edge_m, 0.0015);
  // round trip through TOML text
  auto q = design_from_toml_text(design_to_toml(p));
  EXPECT_DOUBLE_EQ(q.texture.erosive.e0_m, p.texture.erosive.e0_m);
  EXPECT_DOUBLE_EQ(q.chute.bottom_width_m, p.chute.bottom_width_m);
  EXPECT_EQ(q.texture.model, TextureModel::erosive);
}

TEST(DesignApi, SetParameterByName) {
  auto p = abrasive();
  set_parameter(p, "a0", 4.0);
  set_parameter(p, "d0", 35);
  EXPECT_DOUBLE_EQ(p.texture.abrasive.a0_m, 0.004);
  EXPECT_DOUBLE_EQ(get_parameter(p, "d0"), 35);
  EXPECT_THROW(set_parameter(p, "z9", 1), InputError);
  EXPECT_THROW(set_parameter(p, "a0", std::nan("")), InputError);
  for (const auto& n : parameter_names()) EXPECT_NO_THROW(get_parameter(p, n));
  set_parameter(p, "a0", 1.0);
  EXPECT_NE(message_of([&] { build_design(p); }).find("rule a0 >= b0"), std::string::npos);
}

TEST(Preview, WritesPng) {
  auto d = build_design(erosive());
  auto path = std::filesystem::temp_directory_path() / "bw_preview_test.png";
  write_height_map_png(d, path, 300);
  std::ifstream f(path, std::ios::binary);
  char sig[8];
  f.read(sig, 8);
  EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  f.close();
  std::filesystem::remove(path);
}

// The rules texture_rules() exports mean what validate() checks: over a grid
// of candidates (overlap checks off), validate() passes exactly when every
// exported rule holds.
TEST(Rules, ExportedRulesAgreeWithValidate) {
  auto agree = [](DesignParams p, const std::vector<std::string>& vars, const std::vector<double>& values) {
    p.texture.allow_overlap = true;
    const auto rules = texture_rules(p.texture, vars);
    EXPECT_FALSE(rules.empty());
    int mismatches = 0, infeasible = 0, n = 0;
    std::vector<std::size_t> idx(vars.size(), 0);
    while (true) {
      std::map<std::string, double> x;
      DesignParams q = p;
      for (std::size_t i = 0; i < vars.size(); ++i) {
        x[vars[i]] = values[idx[i]];
        set_parameter(q, vars[i], values[idx[i]]);
      }
      bool all = true;
      for (const auto& r : rules) all &= r.holds(x);
      bool valid = true;
      try {
        validate(q.texture);
      } catch (const InputError&) {
        valid = false;
      }
      mismatches += valid != all;
      infeasible += !all;
      ++n;
      std::size_t k = 0;
      while (k < idx.size() && ++idx[k] == values.size()) idx[k++] = 0;
      if (k == idx.size()) break;
    }
    EXPECT_EQ(mismatches, 0);
    EXPECT_GT(infeasible, 0);
    EXPECT_LT(infeasible, n);
  };
  agree(abrasive(), {"a0", "b0", "c0", "d0"}, {1, 1.5, 2, 2.5, 3, 3.5, 4, 5, 6, 7, 9});
  agree(erosive(), {"e0", "f0", "h0", "i0", "j0"}, {1, 1.5, 1.75, 2, 3, 4, 8, 12, 13});
}

TEST(Rules, ExportedRulesFoldFixedParameters) {
  const auto a = texture_rules(abrasive().texture, {"a0", "b0", "c0", "d0"});
  ASSERT_EQ(a.size(), 4u);
  EXPECT_EQ(a[0].expression, "a0 >= b0");
  EXPECT_EQ(a[1].expression, "b0 <= 3");  // convex height = b0, d50 = 3 mm
  EXPECT_EQ(a[2].expression, "c0 > 2*a0");
  EXPECT_EQ(a[3].expression, "d0 > 2*b0");
  EXPECT_NE(a[0].name.find("particles can pass"), std::string::npos);
  const auto e = texture_rules(erosive().texture, {"h0", "i0", "j0"});
  ASSERT_EQ(e.size(), 2u);  // e0, f0, g0 fixed: their rules hold or fail for every candidate
  EXPECT_EQ(e[0].expression, "j0 > 1.5");
  EXPECT_EQ(e[1].expression, "h0 - i0 >= 3");
  DesignParams off = abrasive();
  off.texture.enforce_rules = false;
  EXPECT_TRUE(texture_rules(off.texture, {"a0", "b0"}).empty());
}
