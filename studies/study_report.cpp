#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "analytic/chute_flow.hpp"
#include "analytic/contact_models.hpp"
#include "analytic/impact_chute.hpp"
#include "mesher/mesher.hpp"
#include "mesher/stl_io.hpp"
#include "studies/study_summary.hpp"
#include "util/atomic_file.hpp"
#include "util/gnuplot.hpp"
#include "util/metadata.hpp"

namespace bionicwear::studies {
namespace fs = std::filesystem;

namespace {

/// One-factor sensitivity inside a compare study (thesis Figs. 6.12-6.15,
/// 7.12-7.22): the bionic designs after the first that differ from it in
/// exactly one texture parameter a0-j0 are grouped by that parameter; each
/// group with the first design gives a wear-vs-parameter table and plot.
/// `sums[0]` is the smooth design, `sums[k]` belongs to `designs[k]`.
std::string one_factor_section(const fs::path& out, const std::string& study, Fidelity level,
                               const std::vector<const StudyDesign*>& designs, const std::vector<DesignSummary>& sums,
                               nlohmann::json& lj, std::vector<std::string>& warnings) {
  if (designs.size() < 3) return "";
  static const std::vector<std::string> names = {"a0", "b0", "c0", "d0", "e0", "f0", "g0", "h0", "i0", "j0"};
  const design::DesignParams& base = designs[1]->params;
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t k = 2; k < designs.size(); ++k) {
    std::vector<std::string> diff;
    for (const auto& n : names)
      if (design::get_parameter(designs[k]->params, n) != design::get_parameter(base, n)) diff.push_back(n);
    if (diff.size() == 1) groups[diff[0]].push_back(k);
  }
  if (groups.empty()) return "";
  std::string md = fmt::format(
      "\nOne factor at a time around `{}` (thesis Figs. 6.12-6.15 / 7.12-7.22), reduction against the smooth "
      "design, paired by seed:\n\n| parameter | value (mm) | design | wear (m³) | reduction % | thesis % |\n"
      "|---|---|---|---|---|---|\n",
      sums[1].name);
  nlohmann::json jf = nlohmann::json::object();
  std::string gp;
  const std::string tag = to_string(level);
  for (auto& [par, members] : groups) {
    std::vector<size_t> ks = members;
    ks.push_back(1);
    std::sort(ks.begin(), ks.end(), [&](size_t a, size_t b) {
      return design::get_parameter(designs[a]->params, par) < design::get_parameter(designs[b]->params, par);
    });
    std::string dat = fmt::format("# {} wear_m3 se smooth_m3 reduction_percent\n", par);
    nlohmann::json pts = nlohmann::json::array();
    for (size_t k : ks) {
      const double x = design::get_parameter(designs[k]->params, par);
      const Stats red = paired_reduction(sums[0], sums[k]);
      const auto th = thesis_reduction_percent(sums[k].name);
      md += fmt::format("| {} | {:g} | {} | {} | {} | {} |\n", par, x, sums[k].name,
                        pm(sums[k].wear.mean, sums[k].wear.se), pm(red.mean, red.se, "{:.1f}"),
                        th ? fmt::format("{:.0f}", *th) : "–");
      dat += fmt::format("{} {} {} {} {}\n", x, sums[k].wear.mean, std::isfinite(sums[k].wear.se) ? sums[k].wear.se : 0.0,
                         sums[0].wear.mean, red.mean);
      pts.push_back({{"value_mm", x}, {"design", sums[k].name}, {"wear_volume_m3", jnum(sums[k].wear.mean)},
                     {"reduction_percent", jnum(red.mean)}, {"reduction_se_percent", jnum(red.se)}});
    }
    jf[par] = pts;
    const std::string dname = fmt::format("wear_vs_{}_{}.dat", par, tag);
    write_file_atomic(out / dname, dat);
    for (const char* ext : {"png", "svg"})
      gp += fmt::format(
          "set terminal {} size 900,600 noenhanced\nset datafile separator whitespace\nset output 'wear_vs_{}_{}.{}'\n"
          "set grid\nset xlabel '{} (mm)'\nset ylabel 'wear volume over the window (m^3, full width)'\n"
          "set title '{}: wear vs {} (others as {})'\nset yrange [0:*]\n"
          "plot '{}' using 1:2:3 with yerrorlines lw 2 pt 7 title 'bionic', '{}' using 1:4 with lines dt 2 lw 2 "
          "title 'smooth'\nset yrange [*:*]\n",
          std::string(ext) == "png" ? "pngcairo" : "svg", par, tag, ext, par, study, par, sums[1].name, dname, dname);
  }
  lj["one_factor"] = jf;
  std::string warn;
  if (!run_gnuplot_script(out, fmt::format("one_factor_{}.gp", tag), gp, &warn)) warnings.push_back(warn);
  md += fmt::format("\nPlots: `wear_vs_<parameter>_{}.png` / `.svg`.\n", tag);
  return md;
}

void write_plots(const StudySpec& s, const fs::path& out, const std::vector<CaseRun>& runs,
                 const std::vector<DesignSummary>& sums, std::vector<std::string>& warnings) {
  const bool s3 = s.scenario == ChuteScenario::s3_loading;
  // wear vs time and mass flow: the first seed of each design at the study level
  std::string wear_plot, flow_plot;
  int k = 0;
  for (const auto& r : runs) {
    // (a read-back case has its series on disk only)
    if (r.seed != s.seeds.front() || r.level != s.fidelity || !fs::exists(r.dir / "series.csv")) continue;
    const std::string f = fs::relative(r.dir / "series.csv", out).string();
    const std::string col = s3 ? "($2*" + fmt::format("{}", r.result.scale_to_full) + ")"
                               : fmt::format("(($3/{}+$4/{})/{}*{})", s.op.eps_c_j_kg, s.op.eps_d_j_kg,
                                             s.op.steel_density, r.result.scale_to_full);
    wear_plot += fmt::format("{}'{}' using 1:{} with lines lw 2 title '{}'", k ? ", " : "", f, col, r.design);
    flow_plot += fmt::format("{}'{}' using 1:($5*{}) with lines lw 2 title '{}'", k ? ", " : "", f,
                             r.result.scale_to_full, r.design);
    ++k;
  }
  if (k == 0) return;
  std::string gp;
  for (const char* term : {"pngcairo size 900,600", "svg size 900,600"}) {
    const std::string ext = std::string(term).substr(0, 3) == "png" ? "png" : "svg";
    gp += fmt::format("set terminal {} noenhanced\nset datafile separator ','\nset key left top\nset grid\n", term);
    gp += fmt::format("set output 'wear_vs_time.{}'\nset xlabel 'time (s)'\nset ylabel '{} (m^3, full width)'\n"
                      "set title '{}: cumulative wear (slope in the steady window = wear rate)'\nplot {}\n",
                      ext, s3 ? "Archard wear volume" : "impact wear volume", s.name, wear_plot);
    gp += fmt::format("set output 'outlet_mass.{}'\nset ylabel 'cumulative outlet mass (kg, full width)'\n"
                      "set title '{}: mass through the outlet (slope = throughput)'\nplot {}\n",
                      ext, s.name, flow_plot);
  }
  // wear vs parameter (sensitivity)
  if (s.kind == StudyKind::sensitivity && !s.parameter.empty()) {
    std::string dat = "# x wear_m3 se smooth_m3\n";
    for (size_t i = 1; i < sums.size(); ++i)
      dat += fmt::format("{} {} {} {}\n", sums[i].x, sums[i].wear.mean,
                         std::isfinite(sums[i].wear.se) ? sums[i].wear.se : 0.0, sums[0].wear.mean);
    write_file_atomic(out / "sensitivity.dat", dat);
    for (const char* ext : {"png", "svg"}) {
      gp += fmt::format("set terminal {} size 900,600 noenhanced\nset datafile separator whitespace\nset output 'sensitivity.{}'\n"
                        "set xlabel '{} (mm)'\nset ylabel 'wear volume over the window (m^3)'\n"
                        "set title '{}: wear vs {}'\nset yrange [0:*]\n"
                        "plot 'sensitivity.dat' using 1:2:3 with yerrorlines lw 2 title 'bionic', "
                        "'sensitivity.dat' using 1:4 with lines dt 2 lw 2 title 'smooth'\nset yrange [*:*]\n",
                        std::string(ext) == "png" ? "pngcairo" : "svg", ext, s.parameter, s.name, s.parameter);
    }
  }
  // wear maps: smooth and the first bionic design
  for (const auto& r : runs) {
    if (r.seed != s.seeds.front() || r.level != s.fidelity) continue;
    if (r.design != s.smooth.name && r.design != s.designs.front().name) continue;
    if (!fs::exists(r.dir / "wear_map.csv")) continue;
    const std::string f = fs::relative(r.dir / "wear_map.csv", out).string();
    gp += fmt::format(
        "set terminal pngcairo size 1100,500 noenhanced\nset datafile separator ','\nset output 'wear_map_{}.png'\n"
        "set xlabel 's along the flow (m)'\nset ylabel 'w across (m)'\nset cblabel 'wear depth (m)'\n"
        "set title '{}: wear depth over the window'\nset palette rgb 33,13,10\n"
        "plot '{}' every ::1 using 1:2:3 with points pt 5 ps 0.3 palette notitle\n",
        r.design, r.design, f);
  }
  std::string warn;
  if (!run_gnuplot_script(out, "plots.gp", gp, &warn)) warnings.push_back(warn);
}

/// The designs' statistics at one level, in the order of `designs`.
std::vector<DesignSummary> level_sums(const StudySpec& s, Fidelity level, const std::vector<const StudyDesign*>& designs,
                                      const std::vector<CaseRun>& runs) {
  std::vector<DesignSummary> sums;
  for (const StudyDesign* d : designs) {
    std::vector<const CaseRun*> rs;
    for (const auto& r : runs)
      if (r.design == d->name && r.level == level) rs.push_back(&r);
    DesignSummary ds = summarise(s, d->name, rs);
    if (!s.parameter.empty()) ds.x = design::get_parameter(d->params, s.parameter);
    sums.push_back(std::move(ds));
  }
  return sums;
}

nlohmann::json settings_json(const FidelitySettings& fset) {
  return {{"slice_width_m", fset.slice_width_m},
          {"sim_time_s", fset.sim_time_s},
          {"window", fset.steady_auto ? nlohmann::json{{"steady", "auto"},
                                                       {"length_s", fset.window_length_s},
                                                       {"span_s", fset.steady_span_s},
                                                       {"tol", fset.steady_tol}}
                                      : nlohmann::json{{"steady", "fixed"},
                                                       {"window_s", {fset.window_begin_s, fset.window_end_s}}}},
          {"stiffness_scale", fset.stiffness_scale}};
}

/// The Λ sweep of one bionic design: its reduction for each eps_c/eps_d.
nlohmann::json lambda_sweep(const StudySpec& s, Fidelity level, const std::vector<CaseRun>& runs,
                            const std::string& name) {
  nlohmann::json lam = nlohmann::json::array();
  for (double L : s.lambdas) {
    std::vector<double> rs;
    for (const auto& r0 : runs) {
      if (r0.design != s.smooth.name || r0.level != level) continue;
      for (const auto& r1 : runs)
        if (r1.design == name && r1.level == level && r1.seed == r0.seed)
          rs.push_back(100 * (1 - wear_volume(s, r1.result, L) / wear_volume(s, r0.result, L)));
    }
    const Stats st = stats(rs);
    lam.push_back({{"lambda", L}, {"reduction_percent", st.mean}, {"se", jnum(st.se)}});
  }
  return lam;
}

/// The level's heading and results table; returns the bionic designs'
/// summary.json entries.
nlohmann::json results_table(const StudySpec& s, Fidelity level, const FidelitySettings& fset,
                             const std::vector<CaseRun>& runs, const std::vector<DesignSummary>& sums,
                             std::string& report) {
  nlohmann::json cases = nlohmann::json::array();
  report += fmt::format("## Fidelity `{}`\n\n", to_string(level));
  const std::string window =
      fset.steady_auto
          ? fmt::format("window of {} s from steady state (outlet flow within {:.0f} % of the feed and hold-up "
                        "change below {:.0f} % over {} s; at most {} s simulated)",
                        fset.window_length_s, fset.steady_tol * 100, fset.steady_tol * 100, fset.steady_span_s,
                        fset.sim_time_s)
          : fmt::format("fixed window {:.2f}–{:.2f} s", fset.window_begin_s, fset.window_end_s);
  report += fmt::format("Slice width {} mm, {}, stiffness × {}.\n\n",
                        fset.slice_width_m > 0 ? fmt::format("{:.0f}", fset.slice_width_m * 1e3) : "full", window,
                        fset.stiffness_scale);
  report += "| design | wear (m³) | reduction % | thesis % | throughput ratio | max depth rate (µm/h) | "
            "liner life (h) |\n|---|---|---|---|---|---|---|\n";
  auto life = [&](const DesignSummary& d) {
    return d.depth_rate.mean > 0 ? fmt::format("{:.3g}", s.liner_thickness_m / d.depth_rate.mean / 3600) : "–";
  };
  report += fmt::format("| {} (smooth) | {} | – | – | 1 | {:.3g} | {} |\n", sums[0].name,
                        pm(sums[0].wear.mean, sums[0].wear.se), sums[0].depth_rate.mean * 1e6 * 3600, life(sums[0]));
  for (size_t i = 1; i < sums.size(); ++i) {
    const Stats red = paired_reduction(sums[0], sums[i]);
    const Stats thr = paired_ratio(sums[0].per_seed_outlet, sums[i].per_seed_outlet);
    const auto th = thesis_reduction_percent(sums[i].name);
    nlohmann::json c = sums[i].to_json(s);
    c["reduction_percent"] = jnum(red.mean);
    c["reduction_se_percent"] = jnum(red.se);
    c["throughput_ratio"] = jnum(thr.mean);
    c["throughput_ratio_se"] = jnum(thr.se);
    c["thesis_reduction_percent"] = th ? nlohmann::json(*th) : nlohmann::json(nullptr);
    if (!s.parameter.empty()) c["parameter_value_mm"] = sums[i].x;
    if (s.scenario == ChuteScenario::s4_impact && !s.lambdas.empty()) c["lambda_sweep"] = lambda_sweep(s, level, runs, sums[i].name);
    cases.push_back(c);
    report += fmt::format("| {} | {} | {} | {} | {} | {:.3g} | {} |\n", sums[i].name,
                          pm(sums[i].wear.mean, sums[i].wear.se), pm(red.mean, red.se, "{:.1f}"),
                          th ? fmt::format("{:.1f}", *th) : "–", pm(thr.mean, thr.se, "{:.3f}"),
                          sums[i].depth_rate.mean * 1e6 * 3600, life(sums[i]));
  }
  return cases;
}

std::string lambda_table(const StudySpec& s, const nlohmann::json& cases) {
  std::string report;
  // Lambda = eps_c/eps_d with eps_d fixed (thesis group 2: 25 % ... 14 % for 1/4 ... 1).
  report += "\nReduction for Λ = ε_c/ε_d (ε_d fixed; thesis, group 2: 25 % at 1/4, 22 % at 0.46, 14 % at 1):\n\n"
            "| design |";
  for (double L : s.lambdas) report += fmt::format(" Λ = {:g} |", L);
  report += "\n|---|";
  for (size_t k = 0; k < s.lambdas.size(); ++k) report += "---|";
  report += "\n";
  for (const auto& c : cases) {
    report += fmt::format("| {} |", c["name"].get<std::string>());
    for (const auto& l : c["lambda_sweep"])
      report += fmt::format(" {} |", pm(jget(l["reduction_percent"]), jget(l["se"]), "{:.1f}"));
    report += "\n";
  }
  return report;
}

std::string flow_table(const std::vector<DesignSummary>& sums) {
  std::string report;
  report += "\nFlow in the window (full width; hold-up = ore mass in the chute and its feed stream):\n\n"
            "| design | window starts (s) | steady | outlet (kg/s) | hold-up (kg) |\n|---|---|---|---|---|\n";
  for (const auto& d : sums)
    report += fmt::format("| {} | {:.2f} | {} | {} | {:.2f} |\n", d.name, d.window_begin.mean,
                          d.not_steady == 0 ? "yes" : fmt::format("NO in {} case(s)", d.not_steady),
                          pm(d.outlet.mean, d.outlet.se), d.holdup.mean);
  return report;
}

std::string zone_table(const std::vector<DesignSummary>& sums) {
  std::string report;
  report += "\nWear rate per zone (m³/s, full width):\n\n| design |";
  std::vector<std::string> znames;
  for (const auto& [z, st] : sums[0].zone_rates) znames.push_back(z);
  for (const auto& z : znames) report += " " + z + " |";
  report += "\n|---|";
  for (size_t k = 0; k < znames.size(); ++k) report += "---|";
  report += "\n";
  for (const auto& d : sums) {
    report += "| " + d.name + " |";
    for (const auto& z : znames) {
      std::string cell = "–";
      for (const auto& [zz, st] : d.zone_rates)
        if (zz == z) cell = pm(st.mean, st.se);
      report += " " + cell + " |";
    }
    report += "\n";
  }
  return report;
}

/// S3: the thesis's zone rates and zone 2 against Roberts' model.
std::string s3_zone2_section(const StudySpec& s, const std::vector<DesignSummary>& sums, nlohmann::json& lj) {
  std::string report;
  report += "\nThesis (smooth, EDEM, full width): zone 1 (impact) 0.97e-10, zone 2 (curved) 1.72e-10, zone 3 "
            "(outlet) 0.48e-10 m³/s; Roberts' analytic zone 2: 1.68e-10 m³/s.\n";
  // Zone 2 against Roberts (Eq. 6.1-6.3): with the thesis's inputs
  // (v0 = 5.34 m/s at first contact), and with the stream speed this
  // run measured where zone 2 starts (the impact's losses excluded).
  const design::ChuteParams& cp = s.smooth.params.chute;
  double z2 = std::nan(""), z2se = std::nan("");
  for (const auto& [z, st] : sums[0].zone_rates)
    if (z == "curved") {
      z2 = st.mean;
      z2se = st.se;
    }
  // The library's defaults are the thesis's inputs (mu_e 0.47, 5.34 m/s);
  // geometry, feed and alpha come from the study.
  analytic::ChuteFlowInputs thesis;
  thesis.radius_m = cp.radius_m;
  thesis.entry_angle_rad = s.op.first_contact_deg * M_PI / 180;
  thesis.start_angle_rad = cp.impact_end_deg * M_PI / 180;
  thesis.end_angle_rad = cp.arc_end_deg * M_PI / 180;
  thesis.mass_flow_kg_s = s.op.feed_kg_s;
  thesis.wear_coefficient_m2_n = s.op.alpha_m2_n;
  const auto rt = analytic::roberts_chute_wear(thesis);
  nlohmann::json rj = {{"dem_zone2_m3_s", jnum(z2)},
                       {"dem_zone2_se_m3_s", jnum(z2se)},
                       {"roberts_thesis_inputs_m3_s", rt.wear_rate_m3_s},
                       {"deviation_thesis_inputs_percent", jnum(100 * (z2 / rt.wear_rate_m3_s - 1))},
                       {"dem_speed_in_m_s", jnum(sums[0].speed_in.mean)},
                       {"dem_speed_out_m_s", jnum(sums[0].speed_out.mean)}};
  report += fmt::format("\n**Zone 2 against Roberts** (smooth): DEM {} m³/s; Roberts with the thesis's inputs "
                        "(μe {}, {} m/s at {:.2f}°) {:.3g} m³/s: {:+.1f} %.",
                        pm(z2, z2se), thesis.friction, thesis.entry_speed_m_s, s.op.first_contact_deg,
                        rt.wear_rate_m3_s,
                        100 * (z2 / rt.wear_rate_m3_s - 1));
  if (std::isfinite(sums[0].speed_in.mean)) {
    analytic::ChuteFlowInputs own = thesis;
    own.friction = s.op.mu_pw;  // the slice has no side walls: mu_e = wall friction
    own.entry_speed_m_s = sums[0].speed_in.mean;
    own.entry_angle_rad = thesis.start_angle_rad;
    const auto ro = analytic::roberts_chute_wear(own);
    rj["roberts_dem_entry_m3_s"] = ro.wear_rate_m3_s;
    rj["deviation_dem_entry_percent"] = jnum(100 * (z2 / ro.wear_rate_m3_s - 1));
    rj["roberts_speed_out_m_s"] = ro.speed_end_m_s;
    report += fmt::format(" The DEM stream enters zone 2 at {:.2f} m/s (Roberts' inputs give {:.2f} m/s{}); "
                          "Roberts from that entry speed with μ = {}: "
                          "{:.3g} m³/s ({:+.1f} %), exit speed {:.2f} m/s (DEM {:.2f} m/s).",
                          sums[0].speed_in.mean, rt.speed_start_m_s,
                          s.op.inlet == Inlet::ballistic ? ", the impact takes the difference"
                                                         : "; the stream starts on the bottom, inlet = on_bottom",
                          s.op.mu_pw, ro.wear_rate_m3_s,
                          100 * (z2 / ro.wear_rate_m3_s - 1), ro.speed_end_m_s, sums[0].speed_out.mean);
  }
  report += "\n";
  lj["zone2_vs_roberts"] = rj;
return report;
}

/// S4: the wall forces against the impulse-momentum estimate, and whether
/// the stream stays on the hood.
std::string s4_force_section(const StudySpec& s, const std::vector<DesignSummary>& sums, nlohmann::json& lj) {
  std::string report;
  // The study's own stream (speed, angle at first contact, feed) in the
  // impulse-momentum Eq. 7.2-7.3 with the ore-steel e and mu: the
  // thesis's 37 N / 17 N for the default S4 stream.
  const double v_in = std::hypot(s.op.inlet_vx_m_s, s.op.inlet_vz_m_s);
  const double theta = s.op.first_contact_deg * M_PI / 180;
  const double beta = theta - std::atan2(-s.op.inlet_vz_m_s, s.op.inlet_vx_m_s);
  const double r2 = s.smooth.params.chute.radius_m;
  const auto eq72 = analytic::stream_impact_forces(s.op.feed_kg_s, v_in, beta, s.op.e_pw, s.op.mu_pw);
  lj["impulse_momentum_forces"] = {{"normal_N", eq72.normal_force_n}, {"tangential_N", eq72.tangential_force_n}};
  report += fmt::format("\nMean wall forces (full width), smooth, whole hood: normal {:.1f} N, tangential "
                        "{:.1f} N.",
                        sums[0].fn.mean, sums[0].ft.mean);
  if (std::isfinite(sums[0].impact_fn.mean))
    report += fmt::format(" On the impact zone: normal {} N ({:+.0f} % against the impulse-momentum {:.1f} N "
                          "of Eq. 7.2 for this stream), tangential {} N ({:+.0f} % against {:.1f} N, Eq. 7.3); "
                          "thesis: EDEM 30 N / 14 N, Eq. 7.2-7.3 37 N / 17 N.",
                          pm(sums[0].impact_fn.mean, sums[0].impact_fn.se, "{:.1f}"),
                          100 * (sums[0].impact_fn.mean / eq72.normal_force_n - 1), eq72.normal_force_n,
                          pm(sums[0].impact_ft.mean, sums[0].impact_ft.se, "{:.1f}"),
                          100 * (sums[0].impact_ft.mean / eq72.tangential_force_n - 1),
                          eq72.tangential_force_n);
  else
    report += fmt::format(" (Impulse-momentum Eq. 7.2-7.3 for this stream: {:.1f} N / {:.1f} N; thesis: EDEM "
                          "30 N / 14 N on the impact area, Eq. 7.2-7.3 37 N / 17 N.)",
                          eq72.normal_force_n, eq72.tangential_force_n);
  report += "\n";
  // Does the stream stay on the hood's underside (docs/studies.md, S4)?
  const auto att = analytic::hood_attachment(v_in, beta, r2, theta);
  const double v_t = att.speed_along_m_s, v_crit = att.speed_to_stay_m_s, margin = att.margin_v2;
  lj["stream_attachment"] = {{"speed_at_impact_m_s", v_in},      {"beta_deg", beta * 180 / M_PI},
                             {"speed_along_hood_max_m_s", v_t},  {"speed_to_stay_on_m_s", v_crit},
                             {"margin_v2", margin},              {"hood_radius_m", r2}};
  report += fmt::format(
      "\nStream on the hood: it arrives at {:.2f} m/s at β = {:.1f}° and keeps at most {:.2f} m/s along the "
      "hood; the hood holds it (centripetal v²/R2 against g cos θ) while v ≥ {:.2f} m/s at the impact point "
      "(θ = {:.1f}°, R2 = {:.2f} m): a margin of {:+.0f} % in v². A texture that takes more speed than that "
      "makes the stream leave the hood, and the hood below the impact zone goes unworn.",
      v_in, beta * 180 / M_PI, v_t, v_crit, s.op.first_contact_deg, r2, 100 * margin);
  std::string below;
  for (const auto& d : sums)
    if (std::isfinite(d.below_fn.mean))
      below += fmt::format("{}{} {:.3g} N", below.empty() ? "" : ", ", d.name, d.below_fn.mean);
  if (!below.empty())
    report += " Normal force on the hood below the impact zone (full width): " + below +
              " (near 0 means the stream left the hood).";
  report += "\n";
  return report;
}

}  // namespace

CaseNotes case_notes(const StudySpec& s, const std::vector<CaseRun>& runs) {
  CaseNotes notes;
  std::vector<std::string>& warnings = notes.warnings;
  nlohmann::json& reduced = notes.reduced_step;
  nlohmann::json& short_fed = notes.short_fed;
  for (const CaseRun& r : runs) {
    const auto& retries = r.result.step_retries;
    if (retries.empty()) continue;
    reduced.push_back({{"case", r.dir.filename().string()},
                       {"dt_s", r.result.dt_s},
                       {"blew_up_at_dt_s", retries.front().dt_s},
                       {"error", retries.front().error}});
    warnings.push_back(fmt::format("{} {} seed {} blew up at dt = {:.3g} us and ran at dt = {:.3g} us: its wear "
                                   "carries the step's effect next to cases at the default step (docs/studies.md, "
                                   "\"Reduced-step reruns\")",
                                   r.design, to_string(r.level), r.seed, retries.front().dt_s * 1e6, r.result.dt_s * 1e6));
  }
  // A factory box too crowded to insert the feed: the case ran at a lower
  // feed than asked, which moves its wear and flow.
  for (const CaseRun& r : runs) {
    if (r.result.feed_shortfalls == 0) continue;
    const double fed = r.result.feed_rate_kg_s * r.result.scale_to_full;
    short_fed.push_back({{"case", r.dir.filename().string()},
                         {"feed_shortfalls", r.result.feed_shortfalls},
                         {"fed_kg_s", fed},
                         {"feed_kg_s", s.op.feed_kg_s}});
    warnings.push_back(fmt::format("{} {} seed {}: the factory box was too crowded to insert the feed in {} feed "
                                   "intervals; it fed {:.2f} kg/s over the run against {:.2f} kg/s asked ({:+.1f} %): "
                                   "a larger factory box (factory_height_mm, factory_depth_mm) feeds it",
                                   r.design, to_string(r.level), r.seed, r.result.feed_shortfalls, fed, s.op.feed_kg_s,
                                   100.0 * (fed / s.op.feed_kg_s - 1.0)));
  }
  return notes;
}

void write_design_stls(const std::vector<const StudyDesign*>& designs, const fs::path& out,
                       std::vector<std::string>& warnings) {
  for (const StudyDesign* d : designs) {
    try {
      design::Design dd = design::build_design(d->params);
      mesher::WallMesh solid = mesher::build_solid(dd);
      mesher::SolidCheck chk = mesher::check_solid(solid);
      if (!chk.ok()) {
        warnings.push_back(fmt::format("{}: liner solid failed the checks ({}); STL not written", d->name,
                                       chk.problem));
        continue;
      }
      mesher::write_stl(solid, out / "stl" / (d->name + ".stl"), true, mesher::LengthUnit::mm);
    } catch (const std::exception& e) {
      warnings.push_back(fmt::format("{}: STL export failed: {}", d->name, e.what()));
    }
  }
}

std::string metric_description(const StudySpec& s) {
  return s.scenario == ChuteScenario::s3_loading
             ? "Archard sliding wear volume over the steady window, scaled to the full chute width (m^3)"
             : "impact wear volume (E_c/eps_c + E_d/eps_d) / rho_steel over the steady window, "
               "scaled to the full chute width (m^3); the thesis's 'm^3' is this mass in kg";
}

std::string report_head(const StudySpec& s, const std::string& metric) {
  std::string report;
  report += fmt::format("# bionicwear study `{}`\n\n", s.name);
  report += fmt::format("Scenario **{}**, kind **{}**, seeds {}, bionicwear {}.\n\n",
                        s.scenario == ChuteScenario::s3_loading ? "S3 loading chute (abrasive)" : "S4 impact chute (erosive)",
                        s.resolved["kind"].get<std::string>(), fmt::join(s.seeds, ", "), version_string());
  report += "Metric: " + metric + ".\n\n";
  {
    const std::string contact =
        fmt::format("first contact, where the {}'s tangent is {:.2f}° {}",
                    s.scenario == ChuteScenario::s3_loading ? "bottom" : "hood", s.op.first_contact_deg,
                    s.scenario == ChuteScenario::s3_loading ? "from vertical" : "below horizontal");
    if (s.op.inlet == Inlet::ballistic)
      report += fmt::format("Feed: {:g} kg/s (full width) from a factory box {:g} × {:g} mm upstream of {}, the stream "
                            "reaching it at ({:.3g}, {:.3g}) m/s.\n\n",
                            s.op.feed_kg_s, s.op.factory_height_m * 1e3, s.op.factory_depth_m * 1e3, contact,
                            s.op.inlet_vx_m_s, s.op.inlet_vz_m_s);
    else
      report += fmt::format("Feed: {:g} kg/s (full width) from a factory box on the bottom, {:g} mm along it ending at "
                            "{}, and {:g} mm off it; the particles start along the bottom at {:.3g} m/s "
                            "(`inlet = \"on_bottom\"`: Roberts' entry, no impact).\n\n",
                            s.op.feed_kg_s, s.op.factory_height_m * 1e3, contact, s.op.factory_depth_m * 1e3,
                            std::hypot(s.op.inlet_vx_m_s, s.op.inlet_vz_m_s));
  }
  return report;
}

nlohmann::json level_results(const StudySpec& s, Fidelity level, const std::vector<const StudyDesign*>& designs,
                             const std::vector<CaseRun>& runs, const fs::path& out, std::string& report,
                             std::vector<std::string>& warnings) {
  const std::vector<DesignSummary> sums = level_sums(s, level, designs, runs);
  const FidelitySettings fset = resolve_fidelity(s, level, s.smooth.params);
  nlohmann::json lj;
  lj["fidelity"] = to_string(level);
  lj["settings"] = settings_json(fset);
  lj["smooth"] = sums[0].to_json(s);
  const nlohmann::json cases = results_table(s, level, fset, runs, sums, report);
  lj["cases"] = cases;
  if (s.scenario == ChuteScenario::s4_impact && !s.lambdas.empty() && !cases.empty()) report += lambda_table(s, cases);
  report += one_factor_section(out, s.name, level, designs, sums, lj, warnings);
  if (!cases.empty()) {
    lj["bionic"] = cases[0];
    lj["reduction_percent"] = cases[0]["reduction_percent"];
    lj["throughput_ratio"] = cases[0]["throughput_ratio"];
  }
  report += flow_table(sums);
  report += zone_table(sums);
  report += s.scenario == ChuteScenario::s3_loading ? s3_zone2_section(s, sums, lj) : s4_force_section(s, sums, lj);
  report += "\n";
  if (s.kind == StudyKind::sensitivity || s.kind == StudyKind::compare) write_plots(s, out, runs, sums, warnings);
  return lj;
}

std::string ladder_section(const nlohmann::json& levels_json, nlohmann::json& summary) {
  std::string report;
  // Ratio bionic/smooth and throughput ratio per level, deviation vs the finest level.
  report += "## Fidelity ladder\n\n| level | wear ratio bionic/smooth | throughput ratio | deviation of the wear "
            "ratio vs the finest level |\n|---|---|---|---|\n";
  const auto& finest = levels_json.back();
  const double ref = finest.contains("bionic") ? 1 - jget(finest["bionic"]["reduction_percent"]) / 100 : 0;
  nlohmann::json ladder = nlohmann::json::array();
  for (const auto& lj : levels_json) {
    if (!lj.contains("bionic")) continue;
    const double ratio = 1 - jget(lj["bionic"]["reduction_percent"]) / 100;
    const double dev = ref > 0 ? 100 * (ratio - ref) / ref : std::nan("");
    ladder.push_back({{"fidelity", lj["fidelity"]},
                      {"wear_ratio", ratio},
                      {"throughput_ratio", lj["bionic"]["throughput_ratio"]},
                      {"deviation_percent", jnum(dev)}});
    report += fmt::format("| {} | {:.3f} | {:.3f} | {:+.1f} % |\n", lj["fidelity"].get<std::string>(), ratio,
                          jget(lj["bionic"]["throughput_ratio"]), dev);
  }
  summary["ladder"] = ladder;
  report += "\n";
  return report;
}

}  // namespace bionicwear::studies
