#include "studies/single_particle.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "dem/cases/verify.hpp"
#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/gnuplot.hpp"

namespace bionicwear::studies {
namespace fs = std::filesystem;

namespace {

// Track radius of the pin-on-disk (Table 5.9): the thesis's rotating speeds
// 2.27-15.91 rad/s are 0.05-0.35 m/s sliding speed on it.
constexpr double kTrackRadius = 0.022;

nlohmann::json s1_result(const dem::CaseParams& p) {
  const dem::PinOnDiskResult r = dem::run_pin_on_disk(p);
  return {{"wear_per_revolution_m3", r.wear_per_revolution_m3},
          {"wear_per_revolution_analytic_m3", r.expected_per_revolution_m3},
          {"relative_error", r.wear_per_revolution_m3 / r.expected_per_revolution_m3 - 1},
          {"normal_force_N", r.normal_force_n},
          {"dt_over_rayleigh", p.dt_s / r.rayleigh_step_s}};
}

nlohmann::json s2_result(const dem::CaseParams& p) {
  const dem::ImpactResult r = dem::run_impact(p);
  return {{"cutting_energy_J", r.cutting_energy_j},
          {"deformation_energy_J", r.deformation_energy_j},
          {"mean_normal_force_N", r.mean_normal_force_n},
          {"mean_tangential_force_N", r.mean_tangential_force_n},
          {"impulse_momentum_normal_force_N", r.impulse_normal_force_n},
          {"contact_time_s", r.contact_time_s},
          {"restitution_measured", r.restitution_measured}};
}

/// Trend of y over the factor's values: "flat" (all within 0.05 % of the
/// reference), "rises"/"falls" (monotonic), "peak at X", or "mixed".
std::string trend(const std::vector<double>& x, const std::vector<double>& y, double ref) {
  if (y.size() < 2) return "-";
  double dev = 0;
  for (double v : y) dev = std::max(dev, std::abs(v / ref - 1));
  if (dev < 5e-4) return fmt::format("flat (within {:.3f} %)", 100 * dev);
  bool up = true, down = true;
  for (size_t i = 1; i < y.size(); ++i) {
    up = up && y[i] >= y[i - 1];
    down = down && y[i] <= y[i - 1];
  }
  const double change = 100 * (y.back() / y.front() - 1);
  if (up) return fmt::format("rises ({:+.{}f} %)", change, std::abs(change) < 1 ? 2 : 1);
  if (down) return fmt::format("falls ({:+.{}f} %)", change, std::abs(change) < 1 ? 2 : 1);
  const size_t imax = static_cast<size_t>(std::max_element(y.begin(), y.end()) - y.begin());
  if (imax > 0 && imax + 1 < y.size()) {
    // The span around the peak within 5 % of it (a plateau reads as one).
    size_t lo = imax, hi = imax;
    while (lo > 0 && y[lo - 1] >= 0.95 * y[imax]) --lo;
    while (hi + 1 < y.size() && y[hi + 1] >= 0.95 * y[imax]) ++hi;
    if (lo == hi) return fmt::format("peak at {:g}", x[imax]);
    return fmt::format("peak at {:g}, within 5 % of it over {:g}-{:g}", x[imax], x[lo], x[hi]);
  }
  return "mixed";
}

}  // namespace

std::vector<SensitivityFactor> s1_factors() {
  return {
      {"radius_m", "particle radius", "mm", 1e-3, {1, 2, 3, 4}, "polynomial increase (gravity, m ~ r^3)", "Fig. 5.14"},
      {"density_kg_m3", "particle density", "kg/m3", 1, {4750, 4850, 4950, 5050}, "linear increase (gravity)",
       "Fig. 5.15"},
      {"poisson", "particle Poisson ratio", "-", 1, {0.23, 0.24, 0.25, 0.26}, "no influence", "Table 5.11"},
      {"shear_modulus_Pa", "particle shear modulus", "GPa", 1e9, {60, 65, 70, 75}, "no influence", "Table 5.11"},
      {"velocity_m_s", "rotating speed", "rad/s", kTrackRadius, {2.27, 6.82, 11.36, 15.91}, "no influence",
       "Table 5.11"},
      {"mesh_size_m", "mesh size", "mm", 1e-3, {0.55, 1.1, 2.2, 4.4}, "no influence (wear spread changes)",
       "Table 5.11"},
      {"restitution", "coefficient of restitution", "-", 1, {0.35, 0.40, 0.45, 0.50}, "no influence", "Table 5.11"},
      {"force_N", "indentation force", "N", 1, {3, 5, 7, 9}, "linear increase, y = 0.8992 x + 0.0017 (1e-12 m3)",
       "Fig. 5.16"},
      {"dt_s", "time step", "us", 1e-6, {1.0, 1.5, 2.0, 2.5}, "no influence", "Table 5.11"},
      {"shear_modulus_Pa", "lowered shear modulus (65 GPa x 1, 1/10, 1/40, 1/70, 1/100)", "GPa", 1e9,
       {65, 6.5, 1.625, 65.0 / 70, 0.65}, "wear unchanged at steady state; longer unsteady start", "Fig. 5.17"},
      {"dt_s", "larger time step (160-240 % t_R)", "us", 1e-6, {3.0, 3.5, 4.0, 4.5},
       "accurate up to 3.5 us (187 % t_R)", "Fig. 5.18"},
  };
}

std::vector<SensitivityFactor> s2_factors() {
  return {
      {"radius_m", "particle radius", "mm", 1e-3, {1, 2, 3, 4}, "E_c, E_d: polynomial increase", "Fig. 5.24"},
      {"density_kg_m3", "particle density", "kg/m3", 1, {4750, 4850, 4950, 5050}, "E_c, E_d: ~linear increase",
       "Fig. 5.25"},
      {"poisson", "particle Poisson ratio", "-", 1, {0.23, 0.24, 0.25, 0.26}, "E_c, E_d: slight linear increase",
       "Fig. 5.26"},
      {"shear_modulus_Pa", "particle shear modulus", "GPa", 1e9, {60, 65, 70, 75},
       "E_c: no difference; E_d: very minor increase", "Fig. 5.27"},
      {"velocity_m_s", "particle velocity", "m/s", 1, {1, 3, 5, 7}, "E_c, E_d: steep rise (E_d more)", "Fig. 5.28"},
      {"restitution", "coefficient of restitution", "-", 1, {0.35, 0.40, 0.45, 0.50}, "E_c: increase; E_d: constant",
       "Fig. 5.29"},
      {"friction", "coefficient of static friction", "-", 1, {0.5, 0.6, 0.7, 0.8}, "E_c: increase; E_d: constant",
       "Fig. 5.30"},
      {"angle_deg", "impact angle", "deg", 1, {15, 30, 45, 60}, "E_c: peak at 30 deg; E_d: polynomial increase",
       "Fig. 5.31"},
      {"angle_deg", "impact angle, 5 deg steps", "deg", 1, {5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60},
       "(the thesis ran 15/30/45/60 only)", "Fig. 5.31"},
      {"dt_s", "time step", "us", 1e-6, {0.5, 1.0, 1.5, 2.0}, "E_c, E_d: increasing", "Fig. 5.32"},
      {"dt_s", "larger time step", "us", 1e-6, {2.0, 2.5, 3.0, 3.5, 4.0, 4.5},
       "about constant up to 3.5 us (187 % t_R), unsteady beyond", "Fig. 5.33"},
  };
}

SensitivityStudy run_single_particle_sensitivity(const std::string& scenario) {
  if (scenario != "s1" && scenario != "s2")
    throw InputError(fmt::format("sensitivity scenario '{}': must be s1 (pin-on-disk) or s2 (impact)", scenario));
  const bool s1 = scenario == "s1";
  SensitivityStudy st;
  st.scenario = scenario;
  st.factors = s1 ? s1_factors() : s2_factors();
  const dem::CaseParams base = s1 ? dem::pin_on_disk_defaults() : dem::impact_defaults();
  st.reference = s1 ? s1_result(base) : s2_result(base);
  for (const auto& f : st.factors)
    for (double v : f.values) {
      SensitivityPoint pt;
      pt.key = f.key;
      pt.value = v;
      dem::CaseParams p = base;
      p.apply({{f.key, fmt::format("{:.17g}", v * f.to_si)}});
      try {
        pt.result = s1 ? s1_result(p) : s2_result(p);
      } catch (const std::exception& e) {  // e.g. an unstable step: reported, not fatal
        pt.ok = false;
        pt.error = e.what();
      }
      st.points.push_back(std::move(pt));
    }
  return st;
}

std::string write_single_particle_sensitivity(const SensitivityStudy& st, const fs::path& dir,
                                              std::vector<std::string>& warnings) {
  const bool s1 = st.scenario == "s1";
  const std::vector<std::string> cols =
      s1 ? std::vector<std::string>{"wear_per_revolution_m3", "wear_per_revolution_analytic_m3", "relative_error",
                                    "normal_force_N", "dt_over_rayleigh"}
         : std::vector<std::string>{"cutting_energy_J",         "deformation_energy_J",
                                    "mean_normal_force_N",      "mean_tangential_force_N",
                                    "impulse_momentum_normal_force_N", "contact_time_s", "restitution_measured"};
  std::string csv = "factor,key,value,unit,ok";
  for (const auto& c : cols) csv += "," + c;
  csv += ",error\n";
  std::string md = fmt::format(
      "## {} sensitivity ({})\n\n",
      s1 ? "S1 pin-on-disk" : "S2 single-particle impact",
      s1 ? "thesis Tables 5.10-5.11, Figs. 5.14-5.18; one factor at a time around Table 5.9; analytic = "
           "alpha (F + m g) l per revolution (Eq. 5.7)"
         : "thesis Table 5.13, Figs. 5.24-5.33; one factor at a time around Table 5.12");
  if (s1)
    md += "| factor | values | wear per revolution (1e-12 m3) | worst error vs analytic | ours | thesis |\n"
          "|---|---|---|---|---|---|\n";
  else
    md += "| factor | values | E_c (1e-3 J) | E_d (1e-3 J) | ours: E_c / E_d | thesis |\n|---|---|---|---|---|---|\n";
  std::string gp;
  size_t idx = 0;
  int fi = 0;
  std::vector<std::string> panels;
  for (const auto& f : st.factors) {
    std::vector<double> x, y1, y2;
    std::string vals, c1, c2, dat = fmt::format("# {} ({})\n", f.label, f.unit);
    double worst = 0;
    std::vector<std::string> failed;
    for (size_t k = 0; k < f.values.size(); ++k, ++idx) {
      const SensitivityPoint& p = st.points[idx];
      csv += fmt::format("\"{}\",{},{},{},{}", f.label, f.key, p.value, f.unit, p.ok ? 1 : 0);
      for (const auto& c : cols) csv += p.ok ? fmt::format(",{:.10g}", p.result[c].get<double>()) : ",";
      csv += fmt::format(",\"{}\"\n", p.error);
      vals += fmt::format("{}{:g}", k ? ", " : "", p.value);
      if (!p.ok) {
        c1 += fmt::format("{}fails", k ? ", " : "");
        c2 += fmt::format("{}fails", k ? ", " : "");
        failed.push_back(fmt::format("{:g} {}", p.value, f.unit));
        continue;
      }
      x.push_back(p.value);
      if (s1) {
        y1.push_back(p.result["wear_per_revolution_m3"].get<double>());
        y2.push_back(p.result["wear_per_revolution_analytic_m3"].get<double>());
        worst = std::max(worst, std::abs(p.result["relative_error"].get<double>()));
        c1 += fmt::format("{}{:.4f}", k ? ", " : "", y1.back() * 1e12);
      } else {
        y1.push_back(p.result["cutting_energy_J"].get<double>());
        y2.push_back(p.result["deformation_energy_J"].get<double>());
        c1 += fmt::format("{}{:.3f}", k ? ", " : "", y1.back() * 1e3);
        c2 += fmt::format("{}{:.3f}", k ? ", " : "", y2.back() * 1e3);
      }
      dat += fmt::format("{} {:.10g} {:.10g}\n", p.value, y1.back(), y2.back());
    }
    std::string ours;
    if (s1) {
      // Wear follows the analytic value when the relative error is flat;
      // the trend column says how the wear itself moves.
      ours = trend(x, y1, st.reference["wear_per_revolution_m3"].get<double>());
      if (!failed.empty()) ours += "; fails at " + fmt::format("{}", fmt::join(failed, ", "));
      md += fmt::format("| {} ({}) | {} | {} | {:.3f} % | {} | {} ({}) |\n", f.label, f.unit, vals, c1, 100 * worst,
                        ours, f.thesis, f.figure);
    } else {
      ours = trend(x, y1, st.reference["cutting_energy_J"].get<double>()) + " / " +
             trend(x, y2, st.reference["deformation_energy_J"].get<double>());
      if (!failed.empty()) ours += "; fails at " + fmt::format("{}", fmt::join(failed, ", "));
      md += fmt::format("| {} ({}) | {} | {} | {} | {} | {} ({}) |\n", f.label, f.unit, vals, c1, c2, ours,
                        f.thesis, f.figure);
    }
    const std::string name = fmt::format("{}_factor{}.dat", st.scenario, fi++);
    write_file_atomic(dir / name, dat);
    panels.push_back(fmt::format(
        "set title '{} ({})'\nset xlabel '{} ({})'\nplot '{}' using 1:2 with linespoints lw 2 pt 7 title '{}', "
        "'{}' using 1:3 with linespoints lw 2 pt 5 dt 2 title '{}'\n",
        f.label, f.figure, f.label, f.unit, name, s1 ? "DEM" : "E_c", name, s1 ? "alpha (F + m g) l" : "E_d"));
  }
  write_file_atomic(dir / (st.scenario + "_sensitivity.csv"), csv);
  for (const char* ext : {"png", "svg"}) {
    gp += fmt::format("set terminal {} size 1600,1100 noenhanced font ',9'\nset output '{}_sensitivity.{}'\n"
                      "set grid\nset key top left\nset format y '%.4g'\nset ylabel '{}'\nset multiplot layout 3,4 title '{}'\n",
                      std::string(ext) == "png" ? "pngcairo" : "svg", st.scenario, ext,
                      s1 ? "wear per revolution (m^3)" : "energy (J)",
                      s1 ? "S1 pin-on-disk sensitivity (thesis Tables 5.10-5.11)"
                         : "S2 impact sensitivity (thesis Table 5.13, Figs. 5.24-5.33)");
    for (const auto& p : panels) gp += p;
    gp += "unset multiplot\n";
  }
  std::string warn;
  if (!run_gnuplot_script(dir, st.scenario + "_sensitivity.gp", gp, &warn)) warnings.push_back(warn);
  md += fmt::format("\nReference case: {}.  Data: `{}_sensitivity.csv`; plots: `{}_sensitivity.png` / `.svg`.\n\n",
                    st.reference.dump(), st.scenario, st.scenario);
  return md;
}

}  // namespace bionicwear::studies
