// Study layer: study-file validation, the chute case's factory/sink/sensor
// bookkeeping on a short run, and the Roberts check of zone 2.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <fmt/format.h>

#include "analytic/chute_flow.hpp"
#include "design/design.hpp"
#include "util/error.hpp"
#include "util/metadata.hpp"
#include "studies/chute_case.hpp"
#include "studies/study.hpp"

using namespace bionicwear;
using namespace bionicwear::studies;
namespace fs = std::filesystem;

namespace {
const fs::path kStudies = fs::path(BIONICWEAR_SOURCE_DIR) / "studies";

std::string error_of(const std::string& text) {
  try {
    study_from_toml_text(text, kStudies, "test.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
/// S3 fast settings for a short run with a fixed window [begin, end] (end = run length).
FidelitySettings short_s3(double begin, double end) {
  FidelitySettings f = default_fidelity(ChuteScenario::s3_loading, Fidelity::fast, 0.030);
  f.sim_time_s = end;
  f.window_begin_s = begin;
  f.window_end_s = end;
  f.steady_auto = false;
  return f;
}
/// An empty scratch folder bw_study_<name>_<pid> under the temp directory.
fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("bw_study_{}_{}", name, ::getpid());
  fs::remove_all(dir);
  return dir;
}
/// A short study from TOML text, run into a fresh temp folder: its summary
/// and report.md.  The folder is removed after the run.
struct ShortStudy {
  nlohmann::json summary;
  std::string report;
  std::vector<std::string> files;  ///< names in the folder
};
ShortStudy run_short_study(const std::string& text, const std::string& name) {
  const StudySpec s = study_from_toml_text(text, kStudies, name + ".toml");
  const fs::path dir = scratch_dir(name);
  ShortStudy r;
  r.summary = run_chute_study(s, dir, StudyOptions{false, true, 0});
  std::ifstream md(dir / "report.md");
  r.report.assign((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  for (const auto& e : fs::directory_iterator(dir)) r.files.push_back(e.path().filename().string());
  fs::remove_all(dir);
  return r;
}
const char* kHead =
    "[study]\nscenario = \"s3\"\nsmooth = \"designs/loading_smooth.toml\"\ndesigns = "
    "[\"designs/abrasive_g2.toml\"]\n";
/// An S3 smooth-vs-group-2 study on a short fixed window, without VTK or
/// STL output; `keys` are more [study] lines.
StudySpec short_s3_study(const std::string& name, const std::string& keys, double sim_s, double w0, double w1) {
  const std::string text = std::string(kHead) + "name = \"" + name + "\"\n" + keys +
                           "write_vtk = false\nwrite_stl = false\n[fidelity.fast]\n" +
                           fmt::format("sim_time_s = {}\nwindow_s = [{}, {}]\n", sim_s, w0, w1);
  return study_from_toml_text(text, kStudies, name + ".toml");
}
}  // namespace

TEST(StudyFile, ShippedStudiesParse) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(kStudies)) {
    const std::string f = e.path().filename().string();
    // every study file shipped (the optimisations' and the life studies'
    // have their own tests; tmp_* are local scratch studies, ignored by git)
    const bool life = f.size() > 10 && f.compare(f.size() - 10, 10, "_life.toml") == 0;
    if (e.path().extension() != ".toml" || f.rfind("opt_", 0) == 0 || f.rfind("tmp_", 0) == 0 || life) continue;
    SCOPED_TRACE(f);
    ++n;
    const StudySpec s = load_chute_study(e.path());
    EXPECT_FALSE(s.designs.empty());
    EXPECT_FALSE(s.seeds.empty());
  }
  EXPECT_GE(n, 11);
  // The command line's --fidelity overrides the file's level.
  EXPECT_EQ(load_chute_study(kStudies / "s3_base.toml", Fidelity::slice).fidelity, Fidelity::slice);
  const StudySpec s = load_chute_study(kStudies / "s3_sensitivity.toml");
  EXPECT_EQ(s.designs.size(), 13u);  // Table 6.9: 13 distinct cases
  const StudySpec s4 = load_chute_study(kStudies / "s4_sensitivity.toml");
  EXPECT_EQ(s4.designs.size(), 19u);  // Table 7.3
  // The ridge subset and the thesis's designs share their case folders
  // with the full S4 study (and s4_base): the same designs, operating point
  // and fidelity settings per design, i.e. the parts of the read-back key
  // (case_config in study.cpp) that a study file sets.
  auto shares_cases_with_s4 = [&](const StudySpec& sub) {
    for (const auto& d : sub.designs) {
      SCOPED_TRACE(d.name);
      const auto it =
          std::find_if(s4.designs.begin(), s4.designs.end(), [&](const auto& e) { return e.name == d.name; });
      ASSERT_NE(it, s4.designs.end());
      EXPECT_EQ(design::design_to_toml(d.params), design::design_to_toml(it->params));
      EXPECT_EQ(fidelity_to_json(resolve_fidelity(sub, Fidelity::fast, d.params)),
                fidelity_to_json(resolve_fidelity(s4, Fidelity::fast, it->params)));
    }
    EXPECT_EQ(sub.resolved.value("operating", nlohmann::json::object()),
              s4.resolved.value("operating", nlohmann::json::object()));
    EXPECT_EQ(sub.smooth.name, s4.smooth.name);
    // the smooth case's slice is set by the first bionic design: group 2 in all
    EXPECT_EQ(sub.designs.front().name, s4.designs.front().name);
  };
  const StudySpec rid = load_chute_study(kStudies / "s4_sensitivity_ridges.toml");
  EXPECT_EQ(rid.designs.size(), 10u);
  shares_cases_with_s4(rid);
  const StudySpec best = load_chute_study(kStudies / "s4_thesis_designs.toml");
  EXPECT_EQ(best.designs.size(), 4u);
  EXPECT_EQ(best.seeds.size(), 2u);
  shares_cases_with_s4(best);
  const StudySpec base = load_chute_study(kStudies / "s4_base.toml");
  EXPECT_EQ(base.seeds, best.seeds);
  shares_cases_with_s4(base);
  // the fidelity ladder's fast level is s4_base's seed 1
  const StudySpec ladder = load_chute_study(kStudies / "validation_s4.toml");
  shares_cases_with_s4(ladder);
  EXPECT_EQ(ladder.seeds.front(), base.seeds.front());
}

TEST(SteadyState, DetectsTheEndOfFillingAndRejectsAChokingChute) {
  // Filling chute: hold-up grows until 0.5 s then stays; the outlet starts
  // at 0.35 s and carries the feed (4 kg/s) from 0.5 s on.
  const double feed = 4.0;
  auto outlet = [&](double t) {
    if (t < 0.35) return 0.0;
    if (t < 0.5) return 0.5 * feed / 0.15 * (t - 0.35) * (t - 0.35);  // rate ramps 0 -> feed
    return 0.5 * feed * 0.15 + feed * (t - 0.5);
  };
  auto holdup = [](double t) { return 1.5 * std::min(t, 0.5) / 0.5; };
  SteadyDetector d(0.1, 0.04);
  double found = -1;
  for (int k = 1; k <= 30 && found < 0; ++k) {
    const double t = 0.05 * k;
    if (d.add(t, feed * t, outlet(t), holdup(t))) found = t;
  }
  EXPECT_NEAR(found, 0.6, 1e-9);  // the first check whose last 0.1 s is all steady
  // Choking chute: the outlet carries 90 % of the feed, the rest piles up.
  SteadyDetector c(0.1, 0.04);
  bool any = false;
  for (int k = 1; k <= 30; ++k) {
    const double t = 0.05 * k;
    any |= c.add(t, feed * t, 0.9 * feed * t, 0.1 * feed * t + 0.5);
  }
  EXPECT_FALSE(any);
  // Steady outlet but a hold-up still growing by 8 % per 0.1 s: not steady.
  SteadyDetector g(0.1, 0.04);
  any = false;
  for (int k = 1; k <= 30; ++k) {
    const double t = 0.05 * k;
    any |= g.add(t, feed * t, feed * t, std::exp(0.77 * t));
  }
  EXPECT_FALSE(any);
}

TEST(StudyFile, FidelityKeysSteadyOrFixedWindow) {
  const fs::path base = kStudies;
  auto fid = [&](const std::string& extra) {
    const StudySpec s = study_from_toml_text(std::string(kHead) + extra, base, "test.toml");
    return resolve_fidelity(s, Fidelity::fast, s.designs.front().params);
  };
  const FidelitySettings a = fid("");
  EXPECT_TRUE(a.steady_auto);
  EXPECT_NEAR(a.window_length_s, 0.4, 1e-12);
  EXPECT_NEAR(a.slice_width_m, 0.030, 1e-12);  // d0 = 30 mm: one period
  const FidelitySettings b = fid("[fidelity.fast]\nwindow_s = [0.5, 0.9]\nsim_time_s = 0.9\n");
  EXPECT_FALSE(b.steady_auto);  // an explicit window fixes it
  EXPECT_NEAR(b.window_begin_s, 0.5, 1e-12);
  const FidelitySettings c = fid("[fidelity.fast]\nwindow_length_s = 0.3\nskin_mm = 2\nslice_width_mm = 60\n");
  EXPECT_TRUE(c.steady_auto);
  EXPECT_NEAR(c.window_length_s, 0.3, 1e-12);
  EXPECT_NEAR(c.skin_m, 0.002, 1e-12);
  EXPECT_NEAR(c.slice_width_m, 0.060, 1e-12);
  EXPECT_NE(error_of(std::string(kHead) + "[fidelity.fast]\nsteady = \"maybe\"\n").find("fidelity.fast.steady"),
            std::string::npos);
}

TEST(StudyFile, BadInputNamesKeyValueAndRule) {
  EXPECT_NE(error_of(std::string(kHead) + "colour = 3\n").find("study.colour"), std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "fidelity = \"huge\"\n").find("study.fidelity"), std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[operating]\nfeed_kg_s = -1\n").find("operating.feed_kg_s = -1"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[operating]\nrestitution_pw = 1.5\n").find("(0, 1]"), std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[operating]\nmass_fractions = [0.5, 0.2, 0.2]\n").find("sum to 1"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[operating]\nfactory_depth_mm = 6\n")
                .find("operating.factory_depth_mm = 6: the factory box must be wider than the largest particle (8 mm)"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[operating]\nfactory_height_mm = 0\n").find("operating.factory_height_mm"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[operating]\nradii_mm = []\nmass_fractions = []\n").find("operating.radii_mm"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[fidelity.fast]\nwindow_s = [0.5]\n").find("fidelity.fast.window_s"),
            std::string::npos);
  EXPECT_NE(error_of("[study]\nsmooth = \"designs/nope.toml\"\ndesigns = [\"designs/abrasive_g2.toml\"]\n")
                .find("study.smooth"),
            std::string::npos);
  EXPECT_NE(error_of("[study]\nsmooth = \"designs/loading_smooth.toml\"\n").find("study.designs"), std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "kind = \"validation\"\n").find("study.fidelities"), std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[weather]\nrain = 1\n").find("weather"), std::string::npos);
  EXPECT_NE(error_of(std::string(kHead) + "[operating]\ninlet = \"sideways\"\n").find("operating.inlet = 'sideways'"),
            std::string::npos);
  EXPECT_NE(error_of("[study]\nscenario = \"s4\"\nsmooth = \"designs/impact_smooth.toml\"\ndesigns = "
                     "[\"designs/erosive_g2.toml\"]\n[operating]\ninlet = \"on_bottom\"\n")
                .find("is for S3"),
            std::string::npos);
}

TEST(StudyFile, FidelityLadderSlicesHoldWholePeriods) {
  for (double d0 : {0.025, 0.030, 0.035, 0.040}) {
    const FidelitySettings f = default_fidelity(ChuteScenario::s3_loading, Fidelity::fast, d0);
    const double k = f.slice_width_m / d0;
    EXPECT_NEAR(k, std::round(k), 1e-9) << d0;
    EXPECT_GE(f.slice_width_m, 0.030 - 1e-12);
    EXPECT_LT(f.stiffness_scale, 1.0);
  }
  EXPECT_EQ(default_fidelity(ChuteScenario::s4_impact, Fidelity::full, 0.007).slice_width_m, 0.0);
  EXPECT_EQ(default_fidelity(ChuteScenario::s4_impact, Fidelity::slice, 0.007).stiffness_scale, 1.0);
}

TEST(StudyFile, S4ReadingGivesTheThesisImpactAngle) {
  // The stream direction and the hood tangent at first contact differ by
  // beta = 8.71 deg (Eq. 2.51-2.52), and the stream approaches the face.
  const OperatingPoint op = s4_operating_point();
  const design::Design d = design::load_design(kStudies / "designs" / "impact_smooth.toml");
  const design::Frame f = d.surface.centreline(d.surface.s_at_angle(op.first_contact_deg));
  const double vx = op.inlet_vx_m_s, vz = op.inlet_vz_m_s, v = std::hypot(vx, vz);
  EXPECT_NEAR(v, 6.28, 0.01);  // the speed at the hood that gives 37 N (Eq. 2.49, 7.2)
  const double cos_b = (vx * f.t[0] + vz * f.t[2]) / v;
  EXPECT_NEAR(std::acos(cos_b) * 180 / M_PI, 8.71, 0.01);
  EXPECT_LT(vx * f.n[0] + vz * f.n[2], 0.0);  // approaching the face (n faces the particles)
  EXPECT_EQ(d.surface.zone_at(d.surface.s_at_angle(op.first_contact_deg), 0.0), design::Zone::impact);
}

TEST(ChuteCase, ShortS3SliceFeedsAtRateAndWearsTheImpactZone) {
  design::DesignParams p = design::load_design_params(kStudies / "designs" / "loading_smooth.toml");
  const FidelitySettings f = short_s3(0.06, 0.12);
  const OperatingPoint op = s3_operating_point();
  const ChuteCaseResult r = run_chute_case(p, op, f, 7);
  // The factory delivers the slice's share of 27.78 kg/s.
  EXPECT_NEAR(r.feed_rate_kg_s, op.feed_kg_s * 0.030 / 0.2, 0.02 * op.feed_kg_s * 0.030 / 0.2);
  EXPECT_EQ(r.feed_shortfalls, 0);
  EXPECT_NEAR(r.scale_to_full, 0.2 / 0.030, 1e-9);
  // After 0.12 s the stream has hit the arc: the impact zone wears.
  double impact = 0, total = 0;
  for (const auto& z : r.zones) {
    total += z.archard_m3;
    if (z.name == "impact") impact = z.archard_m3;
  }
  EXPECT_GT(impact, 0.0);
  EXPECT_NEAR(total, r.archard_m3, 1e-12 * (1 + std::abs(total)));
  // Zone forces from the normal impulse over the window add up to the
  // window-mean wall force sampled once per feed interval.
  double zone_fn = 0;
  for (const auto& z : r.zones) zone_fn += z.normal_force_n;
  EXPECT_NEAR(zone_fn, r.mean_fn_n, 0.1 * r.mean_fn_n);
  EXPECT_GT(r.mean_fn_n, 0.0);
  EXPECT_GT(r.max_particles, 100u);
  EXPECT_EQ(r.seed, 7u);
  // The DEM's work per step over the window: particles between none and
  // the most at once, touching pairs and wall contacts among those listed,
  // and the stream on the arc touches it; the JSON carries them back.
  EXPECT_GT(r.work.particles, 0.0);
  EXPECT_LE(r.work.particles, static_cast<double>(r.max_particles));
  EXPECT_GT(r.work.pair_contacts, 0.0);
  EXPECT_LT(r.work.pair_contacts, r.work.pair_entries);
  EXPECT_GT(r.work.wall_contacts, 0.0);
  EXPECT_LT(r.work.wall_contacts, r.work.wall_candidates);
  const ChuteCaseResult back = ChuteCaseResult::from_json(r.to_json());
  EXPECT_EQ(back.work.pair_contacts, r.work.pair_contacts);
  EXPECT_EQ(back.work.wall_candidates, r.work.wall_candidates);
}

TEST(ChuteCase, OnBottomInletEntersZone2AtRobertsSpeed) {
  // Roberts' chute flow (Eq. 6.1-6.3) takes the stream on the bottom at
  // theta0 = 28.36 deg with v0 = 5.34 m/s (the thesis's inputs, the
  // library's defaults); the thesis's factory drops it onto the arc at 26
  // deg incidence instead, and the impact takes a quarter of its speed
  // (3.91 m/s at zone 2 in s3_base; that stream reaches zone 2 after this
  // window).  With inlet = on_bottom the stream reaches zone 2 (35.34 deg)
  // at Roberts' speed there, 5.30 m/s.
  const design::DesignParams p = design::load_design_params(kStudies / "designs" / "loading_smooth.toml");
  const FidelitySettings f = short_s3(0.05, 0.10);
  OperatingPoint op = s3_operating_point();
  op.inlet = Inlet::on_bottom;
  op.inlet_vx_m_s = 0;
  op.inlet_vz_m_s = -5.34;  // on the bottom only the speed counts
  op.factory_height_m = 0.05;
  op.factory_depth_m = 0.025;
  const ChuteCaseResult slide = run_chute_case(p, op, f, 3);
  const analytic::ChuteFlowResult rt = analytic::roberts_chute_wear(analytic::ChuteFlowInputs{});
  EXPECT_NEAR(slide.curved_speed_in_m_s, rt.speed_start_m_s, 0.03 * rt.speed_start_m_s);
  EXPECT_EQ(slide.feed_shortfalls, 0);
  EXPECT_NEAR(slide.feed_rate_kg_s, op.feed_kg_s * 0.030 / 0.2, 0.02 * op.feed_kg_s * 0.030 / 0.2);
  // The box must lie on the bottom above first contact (0.29 m of arc).
  op.factory_height_m = 0.4;
  try {
    run_chute_case(p, op, f, 3);
    ADD_FAILURE() << "a box longer than the bottom above first contact ran";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("operating.factory_height_mm = 400"), std::string::npos) << e.what();
  }
}

TEST(ChuteCase, S4SmoothImpactZoneForceIsWithin25PercentOfImpulseMomentum) {
  // Issue 5 acceptance on a small variant: the smooth hood's window-mean
  // force on the impact zone against Eq. 7.2-7.3 for the thesis's stream
  // (37 N / 17 N at 6.28 m/s, beta 8.71 deg, e 0.4, mu 0.46; the thesis's
  // EDEM gave 30 N / 14 N).  A 21 mm slice over 0.05-0.10 s: the stream
  // reaches the hood after ~16 ms and the impact zone carries its steady
  // load from ~50 ms on (the 0.15 s study window gives 29.6 / 13.9 N).
  design::DesignParams p = design::load_design_params(kStudies / "designs" / "impact_smooth.toml");
  FidelitySettings f = default_fidelity(ChuteScenario::s4_impact, Fidelity::fast, 0.007);
  f.slice_width_m = 0.021;  // three f0 periods; >= 2 (2 r_max + skin) for the minimum image
  f.sim_time_s = 0.10;
  f.window_begin_s = 0.05;
  f.window_end_s = 0.10;
  f.steady_auto = false;
  const OperatingPoint op = s4_operating_point();
  const ChuteCaseResult r = run_chute_case(p, op, f, 1);
  EXPECT_EQ(r.feed_shortfalls, 0);
  double fn = -1, ft = -1;
  for (const auto& z : r.zones)
    if (z.name == "impact") {
      fn = z.normal_force_n * r.scale_to_full;
      ft = z.tangential_force_n * r.scale_to_full;
    }
  EXPECT_NEAR(fn, 37.0, 0.25 * 37.0) << "impact-zone normal force (full width)";
  EXPECT_NEAR(ft, 17.0, 0.25 * 17.0) << "impact-zone tangential force (full width)";
  std::printf("S4 smooth impact zone, 21 mm slice, 0.05-0.10 s: %.1f N normal, %.1f N tangential\n", fn, ft);
}

namespace {
/// Bionic-minus-smooth wear over two seeds each (common random numbers):
/// the paired differences and the larger within-design seed spread.
struct PairedWear {
  double smooth_mean = 0, bionic_mean = 0, spread = 0;
  bool each_seed_lower = true;
};
PairedWear paired_wear(const std::string& smooth, const std::string& bionic, const OperatingPoint& op,
                       const FidelitySettings& f, bool abrasive) {
  const design::DesignParams ps = design::load_design_params(kStudies / "designs" / smooth);
  const design::DesignParams pb = design::load_design_params(kStudies / "designs" / bionic);
  PairedWear w;
  double s[2], b[2];
  for (int k = 0; k < 2; ++k) {
    const ChuteCaseResult rs = run_chute_case(ps, op, f, k + 1);
    const ChuteCaseResult rb = run_chute_case(pb, op, f, k + 1);
    s[k] = abrasive ? rs.archard_m3 : rs.impact_mass_kg;
    b[k] = abrasive ? rb.archard_m3 : rb.impact_mass_kg;
    w.each_seed_lower = w.each_seed_lower && b[k] < s[k];
  }
  w.smooth_mean = (s[0] + s[1]) / 2;
  w.bionic_mean = (b[0] + b[1]) / 2;
  w.spread = std::max(std::abs(s[0] - s[1]), std::abs(b[0] - b[1]));
  return w;
}
}  // namespace

TEST(ChuteCase, BionicGroup2WearsLessThanSmoothBeyondTheSeedSpread) {
  // Issue 5 acceptance on small variants (the impact zone and the start of
  // the sliding stream, two seeds each): group 2 wears less than smooth by
  // more than twice the seed-to-seed spread, in S3 and S4.
  FidelitySettings f3 = short_s3(0.04, 0.09);
  const PairedWear s3 = paired_wear("loading_smooth.toml", "abrasive_g2.toml", s3_operating_point(), f3, true);
  EXPECT_TRUE(s3.each_seed_lower);
  EXPECT_GT(s3.smooth_mean - s3.bionic_mean, 2 * s3.spread) << s3.smooth_mean << " vs " << s3.bionic_mean;
  FidelitySettings f4 = default_fidelity(ChuteScenario::s4_impact, Fidelity::fast, 0.007);
  f4.slice_width_m = 0.021;  // three f0 periods
  f4.sim_time_s = 0.085;
  f4.window_begin_s = 0.04;
  f4.window_end_s = 0.085;
  f4.steady_auto = false;
  const PairedWear s4 = paired_wear("impact_smooth.toml", "erosive_g2.toml", s4_operating_point(), f4, false);
  EXPECT_TRUE(s4.each_seed_lower);
  EXPECT_GT(s4.smooth_mean - s4.bionic_mean, 2 * s4.spread) << s4.smooth_mean << " vs " << s4.bionic_mean;
  std::printf("short S3: group 2 %.1f %% less (spread %.1f %%); short S4: %.1f %% less (spread %.1f %%)\n",
              100 * (1 - s3.bionic_mean / s3.smooth_mean), 100 * s3.spread / s3.smooth_mean,
              100 * (1 - s4.bionic_mean / s4.smooth_mean), 100 * s4.spread / s4.smooth_mean);
}

TEST(ChuteCase, SameSeedSameResult) {
  design::DesignParams p = design::load_design_params(kStudies / "designs" / "abrasive_g2.toml");
  const FidelitySettings f = short_s3(0.02, 0.05);
  const ChuteCaseResult a = run_chute_case(p, s3_operating_point(), f, 3);
  const ChuteCaseResult b = run_chute_case(p, s3_operating_point(), f, 3);
  EXPECT_EQ(a.archard_m3, b.archard_m3);
  EXPECT_EQ(a.max_particles, b.max_particles);
  EXPECT_GT(a.archard_m3, 0.0);
}

TEST(ChuteCase, ThesisLikeCoarseMeshesTheBumpsCoarser) {
  // [fidelity.*] thesis_like_coarse = true meshes the texture as the
  // thesis's 2 mm facets do (docs/geometry.md): fewer triangles for the
  // same design; the key enters the case configuration only when set.
  const StudySpec s = study_from_toml_text(
      "[study]\nscenario = \"s4\"\nsmooth = \"designs/impact_smooth.toml\"\ndesigns = [\"designs/erosive_g2.toml\"]\n"
      "[fidelity.fast]\nthesis_like_coarse = true\nsim_time_s = 0.004\nwindow_s = [0.002, 0.004]\n",
      kStudies, "coarse.toml");
  const StudyDesign& g2 = s.designs.front();
  FidelitySettings coarse = resolve_fidelity(s, Fidelity::fast, g2.params);
  ASSERT_TRUE(coarse.thesis_like_coarse);
  FidelitySettings fine = coarse;
  fine.thesis_like_coarse = false;
  EXPECT_EQ(fidelity_to_json(coarse).value("thesis_like_coarse", false), true);
  EXPECT_FALSE(fidelity_to_json(fine).contains("thesis_like_coarse"));
  const ChuteCaseResult a = run_chute_case(g2.params, s.op, coarse, 1);
  const ChuteCaseResult b = run_chute_case(g2.params, s.op, fine, 1);
  const size_t na = a.mesh.num_triangles(), nb = b.mesh.num_triangles();
  EXPECT_LT(na, nb * 3 / 4) << na << " vs " << nb;
  EXPECT_GT(na, 0u);
}

TEST(ChuteCase, WrongChuteForScenarioIsAnError) {
  design::DesignParams p = design::load_design_params(kStudies / "designs" / "impact_smooth.toml");
  EXPECT_THROW(run_chute_case(p, s3_operating_point(), default_fidelity(ChuteScenario::s3_loading, Fidelity::fast, 0), 1),
               InputError);
}

TEST(Study, CasesSideBySideGiveTheSameStudyAsOneAtATime) {
  // A two-case study (smooth, group 2) on a short fixed window, run one case
  // at a time and two side by side: the DEM does not depend on the thread
  // split, so every case and the summary must be identical.
  const StudySpec s = short_s3_study("jobs", "", 0.05, 0.02, 0.05);
  const fs::path base = scratch_dir("jobs");
  StudyOptions one{false, true, 1}, two{false, true, 2};
  const nlohmann::json a = run_chute_study(s, base / "one", one);
  const nlohmann::json b = run_chute_study(s, base / "two", two);
  for (const char* d : {"smooth", "bionic"}) {
    SCOPED_TRACE(d);
    EXPECT_GT(a[d]["wear_volume_m3"].get<double>(), 0.0);
    EXPECT_EQ(a[d]["per_seed_wear_volume_m3"], b[d]["per_seed_wear_volume_m3"]);
    EXPECT_EQ(a[d]["outlet_rate_kg_s"], b[d]["outlet_rate_kg_s"]);
  }
  EXPECT_EQ(a["reduction_percent"], b["reduction_percent"]);
  EXPECT_TRUE(fs::exists(base / "two" / "report.md"));
  const fs::path rj = base / "two" / "cases" / "abrasive_g2_fast_seed1" / "result.json";
  ASSERT_TRUE(fs::exists(rj));
  std::ifstream in(rj);
  // Read-back keys on the model version (sources that shape results), not the git revision.
  EXPECT_EQ(nlohmann::json::parse(in)["config"]["version"], model_version());
  // A rerun reads every case back and still plots them, from their series.csv.
  const fs::path plot = base / "two" / "wear_vs_time.svg";
  if (fs::exists(plot)) {  // gnuplot is installed
    fs::remove(plot);
    const nlohmann::json c = run_chute_study(s, base / "two", two);
    EXPECT_EQ(c["reduction_percent"], b["reduction_percent"]);
    EXPECT_TRUE(fs::exists(plot)) << "no wear-vs-time plot for read-back cases";
  }
  EXPECT_EQ(study_jobs(0, 1), 1);  // never more jobs than cases
  EXPECT_EQ(study_jobs(3, 2), 2);
  EXPECT_THROW(study_jobs(-1, 2), InputError);
  fs::remove_all(base);
}

TEST(Study, TheLastCaseTakesTheThreadsTheOthersFreed) {
  // Four cases on two threads, two side by side, the first three read back
  // from an earlier run: once the other worker has no case left, the case
  // still running goes on with both threads, and it is the same case as
  // when it ran alone on one thread.
  const StudySpec s = short_s3_study("share", "seeds = [1, 2]\n", 0.03, 0.01, 0.03);
  const fs::path base = scratch_dir("share");
  const nlohmann::json one = run_chute_study(s, base / "one", StudyOptions{false, true, 1});
  fs::copy(base / "one", base / "two", fs::copy_options::recursive);
  fs::remove_all(base / "two" / "cases" / "abrasive_g2_fast_seed2");  // the last case runs again
  const int saved = omp_get_max_threads();
  omp_set_num_threads(2);
  testing::internal::CaptureStderr();
  const nlohmann::json two = run_chute_study(s, base / "two", StudyOptions{false, false, 2, 0});
  const std::string log = testing::internal::GetCapturedStderr();
  omp_set_num_threads(saved);
  fs::remove_all(base);
  EXPECT_NE(log.find("abrasive_g2 fast seed 2: the other cases are done, now on 2 threads"), std::string::npos)
      << log.substr(0, 3000);
  EXPECT_EQ(one["bionic"]["per_seed_wear_volume_m3"], two["bionic"]["per_seed_wear_volume_m3"]);
  EXPECT_EQ(one["bionic"]["outlet_rate_kg_s"], two["bionic"]["outlet_rate_kg_s"]);
}

TEST(Study, AShortFedCaseIsReported) {
  // A factory box barely wider than the largest particle cannot insert the
  // S3 feed: the report and summary.json say which case ran short and by
  // how much; the default box feeds it in full (no entry).
  const std::string tail = "write_vtk = false\nwrite_stl = false\n[fidelity.fast]\nsim_time_s = 0.03\n"
                           "window_s = [0.01, 0.03]\n";
  const ShortStudy narrow = run_short_study(std::string(kHead) + "name = \"narrow\"\n" + tail +
                                                "[operating]\nfactory_height_mm = 10\nfactory_depth_mm = 10\n",
                                            "narrow");
  ASSERT_EQ(narrow.summary["short_fed_cases"].size(), 2u);
  const nlohmann::json& c = narrow.summary["short_fed_cases"][0];
  EXPECT_GT(c["feed_shortfalls"].get<int>(), 0);
  EXPECT_LT(c["fed_kg_s"].get<double>(), 0.9 * c["feed_kg_s"].get<double>());
  EXPECT_NE(narrow.report.find("the factory box was too crowded to insert the feed"), std::string::npos);
  const ShortStudy wide = run_short_study(std::string(kHead) + "name = \"wide\"\n" + tail, "wide");
  EXPECT_TRUE(wide.summary["short_fed_cases"].empty());
  EXPECT_EQ(wide.report.find("too crowded"), std::string::npos);
}

TEST(Study, CasesInALogSayHowFarTheyAre) {
  // Without a TTY (here: stderr captured) cases side by side get no
  // progress bar; each prints its simulated time every log_every_s wall
  // seconds instead, and nothing of the kind with log_every_s = 0.
  const StudySpec s = short_s3_study("log", "", 0.03, 0.01, 0.03);
  const fs::path base = scratch_dir("log");
  StudyOptions logged{false, false, 2, 1e-9}, silent{false, false, 2, 0};
  testing::internal::CaptureStderr();
  run_chute_study(s, base / "logged", logged);
  const std::string a = testing::internal::GetCapturedStderr();
  testing::internal::CaptureStderr();
  run_chute_study(s, base / "silent", silent);
  const std::string b = testing::internal::GetCapturedStderr();
  EXPECT_THROW(run_chute_study(s, base / "bad", StudyOptions{false, true, 1, -1}), InputError);
  EXPECT_FALSE(fs::exists(base / "bad"));  // refused before anything is written
  fs::remove_all(base);
  for (const char* c : {"loading_smooth fast seed 1: t = ", "abrasive_g2 fast seed 1: t = "}) {
    SCOPED_TRACE(c);
    EXPECT_NE(a.find(c), std::string::npos) << a.substr(0, 2000);
    EXPECT_EQ(b.find(c), std::string::npos);
  }
  EXPECT_NE(a.find("(window ends at 0.030 s)"), std::string::npos);  // the fixed window's end
  EXPECT_NE(b.find("abrasive_g2 fast seed 1: started"), std::string::npos);  // start and end lines stay
}

TEST(Study, OneFactorSectionGroupsDesignsByTheParameterTheyChange) {
  // A compare study with group 2 and two one-factor variants (a0 = 2, b0 = 3)
  // gets a wear-vs-parameter table per parameter, with group 2 in each.
  const std::string text =
      "[study]\nname = \"of\"\nscenario = \"s3\"\nsmooth = \"designs/loading_smooth.toml\"\n"
      "designs = [\"designs/abrasive_g2.toml\", \"designs/abrasive_a0_g1.toml\", \"designs/abrasive_b0_g4.toml\"]\n"
      "write_vtk = false\nwrite_stl = false\n[fidelity.fast]\nsim_time_s = 0.03\nwindow_s = [0.01, 0.03]\n";
  const ShortStudy st = run_short_study(text, "of");
  const nlohmann::json& sum = st.summary;
  const nlohmann::json& of = sum["levels"][0]["one_factor"];
  ASSERT_TRUE(of.contains("a0"));
  ASSERT_TRUE(of.contains("b0"));
  EXPECT_EQ(of.size(), 2u);
  ASSERT_EQ(of["a0"].size(), 2u);  // a0 = 2 and group 2's a0 = 3, in order
  EXPECT_EQ(of["a0"][0]["value_mm"].get<double>(), 2.0);
  EXPECT_EQ(of["a0"][1]["design"].get<std::string>(), "abrasive_g2");
  EXPECT_EQ(of["b0"][1]["value_mm"].get<double>(), 3.0);
  EXPECT_NE(std::find(st.files.begin(), st.files.end(), "wear_vs_a0_fast.dat"), st.files.end());
  EXPECT_NE(st.report.find("| a0 | 2 | abrasive_a0_g1 |"), std::string::npos);
}

TEST(Study, AFailedCaseDoesNotStopTheOthers) {
  // A time step beyond the stable limit makes every case fail: each case is
  // still attempted (one at a time), the failures are listed, and the first
  // is rethrown.
  const std::string text = std::string(kHead) +
                           "name = \"bad\"\nwrite_vtk = false\nwrite_stl = false\n[fidelity.fast]\n"
                           "sim_time_s = 0.06\nwindow_s = [0.02, 0.06]\ndt_s = 2e-3\n";
  const StudySpec s = study_from_toml_text(text, kStudies, "bad.toml");
  const fs::path dir = scratch_dir("bad");
  EXPECT_THROW(run_chute_study(s, dir, StudyOptions{false, true, 1}), InputError);
  std::ifstream in(dir / "failed_cases.json");
  ASSERT_TRUE(in.good());
  const nlohmann::json f = nlohmann::json::parse(in);
  ASSERT_EQ(f.size(), 2u);  // smooth and group 2: the second was attempted after the first failed
  EXPECT_EQ(f[0]["design"].get<std::string>(), "loading_smooth");
  EXPECT_EQ(f[1]["design"].get<std::string>(), "abrasive_g2");
  EXPECT_NE(f[1]["error"].get<std::string>().find("fidelity.dt_s"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Study, S4ReportStatesTheStreamAttachmentMargin) {
  // The S4 stream runs on the hood's underside: the report states how much
  // speed the hood's curvature leaves (v_t^2 / (g R2 cos theta) - 1).
  const std::string text =
      "[study]\nname = \"s4short\"\nscenario = \"s4\"\nsmooth = \"designs/impact_smooth.toml\"\n"
      "designs = [\"designs/erosive_g2.toml\"]\nwrite_vtk = false\nwrite_stl = false\n"
      "[fidelity.fast]\nsim_time_s = 0.03\nwindow_s = [0.01, 0.03]\n";
  const ShortStudy st = run_short_study(text, "s4short");
  const nlohmann::json& sum = st.summary;
  const nlohmann::json& a = sum["levels"][0]["stream_attachment"];
  // The default S4 stream arrives at 6.28 m/s along (4.92, -1.40).
  const double v = 6.28, beta = 8.71 * M_PI / 180;
  const double theta = std::atan2(1.40, 4.92) + beta;
  const double expect = std::pow(v * std::cos(beta), 2) / (9.81 * 2.8 * std::cos(theta)) - 1;
  EXPECT_NEAR(a["margin_v2"].get<double>(), expect, 2e-3);
  EXPECT_NEAR(a["beta_deg"].get<double>(), 8.71, 1e-9);
  EXPECT_GT(expect, 0.5);  // the hood holds the stream with a margin (5.12 m/s: 2 %)
  EXPECT_LT(expect, 0.6);
  // Eq. 7.2-7.3 for the study's own stream: the thesis's 37 N / 17 N.
  const nlohmann::json& im = sum["levels"][0]["impulse_momentum_forces"];
  EXPECT_NEAR(im["normal_N"].get<double>(), 37.0, 0.3);
  EXPECT_NEAR(im["tangential_N"].get<double>(), 17.0, 0.2);
  EXPECT_NE(st.report.find("Stream on the hood"), std::string::npos);
  // The report says where the feed comes from.
  EXPECT_NE(st.report.find("Feed: 27.78 kg/s (full width) from a factory box 100 × 45 mm upstream of first contact, "
                           "where the hood's tangent is 24.59° below horizontal, the stream reaching it at (6.04, "
                           "-1.72) m/s."),
            std::string::npos)
      << st.report.substr(0, 600);
}

TEST(Study, ACaseThatBlowsUpIsRerunAtASmallerStep) {
  // At `fast` the step is sized for the impacts at 1/100 stiffness; a small
  // particle squeezed hard in a texture pocket can exceed its stability
  // limit (S3 b0 = 3, seed 1).  Such a case is rerun at 0.7x the step, at
  // most twice; other errors are not retried.
  const FidelitySettings f = default_fidelity(ChuteScenario::s3_loading, Fidelity::fast, 0.030);
  const double dt0 = 1.5e-6 * std::pow(0.01, -0.4);
  EXPECT_DOUBLE_EQ(case_time_step(ChuteScenario::s3_loading, f), dt0);
  std::vector<double> seen;
  auto blow_up_until = [&](int fails) {
    return [&seen, fails](const FidelitySettings& ff) {
      seen.push_back(ff.dt_s);
      if (static_cast<int>(seen.size()) <= fails) throw SimulationError("overlap above 0.5 of the radius");
      ChuteCaseResult r;
      r.archard_m3 = 1e-12;
      return r;
    };
  };
  const ChuteCaseResult r = run_with_step_retries(ChuteScenario::s3_loading, f, blow_up_until(2));
  EXPECT_EQ(r.archard_m3, 1e-12);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0], 0.0);  // the first run at the default step
  EXPECT_NEAR(seen[1], 0.7 * dt0, 1e-18);
  EXPECT_NEAR(seen[2], 0.49 * dt0, 1e-18);
  ASSERT_EQ(r.step_retries.size(), 2u);
  EXPECT_NEAR(r.step_retries[0].dt_s, dt0, 1e-18);
  EXPECT_NEAR(r.step_retries[1].dt_s, 0.7 * dt0, 1e-18);
  EXPECT_NE(r.step_retries[0].error.find("overlap"), std::string::npos);
  EXPECT_NEAR(r.dt_s, 0.49 * dt0, 1e-18);
  // ... and says so in its JSON (result.json, the optimiser's history).
  const ChuteCaseResult back = ChuteCaseResult::from_json(r.to_json());
  ASSERT_EQ(back.step_retries.size(), 2u);
  EXPECT_EQ(back.step_retries[1].error, r.step_retries[1].error);
  EXPECT_EQ(back.dt_s, r.dt_s);
  // A case that runs clean is not rerun.
  seen.clear();
  const ChuteCaseResult clean = run_with_step_retries(ChuteScenario::s3_loading, f, blow_up_until(0));
  EXPECT_EQ(seen.size(), 1u);
  EXPECT_TRUE(clean.step_retries.empty());
  EXPECT_DOUBLE_EQ(clean.dt_s, dt0);
  // Three blow-ups: the third error is rethrown.
  seen.clear();
  EXPECT_THROW(run_with_step_retries(ChuteScenario::s3_loading, f, blow_up_until(3)), SimulationError);
  EXPECT_EQ(seen.size(), 3u);
  // Bad input is not a blow-up: no rerun.
  seen.clear();
  auto bad = [&seen](const FidelitySettings& ff) -> ChuteCaseResult {
    seen.push_back(ff.dt_s);
    throw InputError("fidelity.dt_s: bad");
  };
  EXPECT_THROW(run_with_step_retries(ChuteScenario::s3_loading, f, bad), InputError);
  EXPECT_EQ(seen.size(), 1u);
}
