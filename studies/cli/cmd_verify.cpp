// bionicwear verify: the single-particle DEM verification cases (thesis
// ch. 5; SPEC S1, S2) and the Hertz head-on rebound, thesis vs ours vs
// analytic.
#include <chrono>
#include <filesystem>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dem/cases/verify.hpp"
#include "util/error.hpp"
#include "util/output_dir.hpp"
#include "util/params.hpp"
#include "util/atomic_file.hpp"
#include "util/metadata.hpp"
#include "studies/cli/commands.hpp"
#include "studies/single_particle.hpp"

namespace bionicwear::cli {
namespace {

struct VerifyOptions {
  std::string which;
  std::vector<std::string> sets;
  bool json = false;
  std::string sensitivity;
  std::string out;
  bool force = false;
};

/// `verify --sensitivity s1|s2|all -o DIR`: the thesis's single-particle
/// sensitivity tables (studies/single_particle.hpp).
void run_sensitivity(const VerifyOptions& o) {
  if (o.out.empty()) throw InputError("verify --sensitivity: -o DIR is required (where the tables and plots go)");
  const std::filesystem::path dir = o.out;
  // The same tables again rewrite the folder; another run's folder is refused unless --force.
  const OutputDir claim(dir, {"verify", "sensitivity " + o.sensitivity, o.force, true});
  std::vector<std::string> scenarios = o.sensitivity == "all" ? std::vector<std::string>{"s1", "s2"}
                                                              : std::vector<std::string>{o.sensitivity};
  nlohmann::json summary = {{"metadata", run_metadata()}, {"model_version", model_version()}};
  std::string md = "# Single-particle sensitivity studies (thesis ch. 5)\n\n";
  std::vector<std::string> warnings;
  for (const auto& sc : scenarios) {
    const auto t0 = std::chrono::steady_clock::now();
    const studies::SensitivityStudy st = studies::run_single_particle_sensitivity(sc);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    fmt::print(stderr, "{}: {} DEM runs in {:.1f} s\n", sc, st.points.size(), secs);
    md += studies::write_single_particle_sensitivity(st, dir, warnings);
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : st.points)
      pts.push_back({{"key", p.key}, {"value", p.value}, {"ok", p.ok}, {"error", p.error}, {"result", p.result}});
    nlohmann::json fs = nlohmann::json::array();
    for (const auto& f : st.factors)
      fs.push_back({{"key", f.key}, {"label", f.label}, {"unit", f.unit}, {"to_si", f.to_si}, {"values", f.values},
                    {"thesis", f.thesis}, {"figure", f.figure}});
    summary[sc] = {{"factors", fs}, {"points", pts}, {"reference", st.reference}, {"run_time_s", secs}};
  }
  for (const auto& w : warnings) {
    fmt::print(stderr, "warning: {}\n", w);
    md += "Warning: " + w + "\n\n";
  }
  summary["warnings"] = warnings;
  write_file_atomic(dir / "summary.json", summary.dump(2) + "\n");
  write_file_atomic(dir / "report.md", md);
  fmt::print("sensitivity tables: {}\n", (dir / "report.md").string());
}

nlohmann::json pin_on_disk(const std::map<std::string, std::string>& kv, bool print) {
  dem::CaseParams p = dem::pin_on_disk_defaults();
  p.apply(kv);
  const auto t0 = std::chrono::steady_clock::now();
  const dem::PinOnDiskResult r = dem::run_pin_on_disk(p);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double err = r.wear_per_revolution_m3 / r.expected_per_revolution_m3 - 1.0;
  if (print) {
    fmt::print("pin-on-disk (S1, thesis Table 5.9; holder = kinematic constraint of x, y; rotation off)\n");
    fmt::print("  normal force          ours {:.5f} N (std {:.2g})   analytic F + m g = {:.5f} N\n", r.normal_force_n,
               r.normal_force_std_n, r.expected_per_revolution_m3 / (p.alpha_m2_n * r.sliding_per_revolution_m));
    fmt::print("  wear per revolution   ours {:.4e} m3   analytic alpha F l = {:.4e} m3   thesis 4.50e-12 m3   "
               "error {:+.3f} %\n",
               r.wear_per_revolution_m3, r.expected_per_revolution_m3, 100 * err);
    fmt::print("  dt = {:.3g} s ({:.0f} % t_R), mesh {:.3g} m, {} steps, {:.2f} s\n", p.dt_s,
               100 * p.dt_s / r.rayleigh_step_s, p.mesh_size_m, r.steps, secs);
  }
  return {{"case", "pin-on-disk"},
          {"wear_per_revolution_m3", r.wear_per_revolution_m3},
          {"wear_per_revolution_analytic_m3", r.expected_per_revolution_m3},
          {"wear_per_revolution_thesis_m3", 4.50e-12},
          {"relative_error", err},
          {"normal_force_N", r.normal_force_n},
          {"normal_force_std_N", r.normal_force_std_n},
          {"sliding_per_revolution_m", r.sliding_per_revolution_m},
          {"wear_rate_m3_s", r.wear_rate_m3_s},
          {"dt_s", p.dt_s},
          {"rayleigh_step_s", r.rayleigh_step_s},
          {"steps", r.steps},
          {"run_time_s", secs}};
}

nlohmann::json impact(const std::map<std::string, std::string>& kv, bool print) {
  dem::CaseParams p = dem::impact_defaults();
  p.apply(kv);
  const dem::ImpactResult r = dem::run_impact(p);
  if (print) {
    fmt::print("impact (S2, thesis Table 5.12; free rotation, no rolling friction)\n");
    fmt::print("  cutting energy        ours {:.4e} J   thesis 0.21e-3 J   fine-step reference 0.177e-3 J\n",
               r.cutting_energy_j);
    fmt::print("  deformation energy    ours {:.4e} J   thesis 0.23e-3 J   fine-step reference 0.235e-3 J\n",
               r.deformation_energy_j);
    fmt::print("  mean normal force     ours {:.2f} N   thesis 25.2 N   impulse-momentum (Eq. 5.22) {:.2f} N "
               "(thesis 28.4 N)\n",
               r.mean_normal_force_n, r.impulse_normal_force_n);
    fmt::print("  mean tangential force ours {:.2f} N   thesis 15.1 N   mu F_n (Eq. 5.23) {:.2f} N (thesis 17.2 N)\n",
               r.mean_tangential_force_n, r.impulse_tangential_force_n);
    fmt::print("  contact time          ours {:.3e} s (steps x dt, dt = {:.2g} s)   fine-step 12.8e-6 s\n",
               r.contact_time_s, p.dt_s);
    fmt::print("  rebound               e = {:.4f} (input {:.3g}), speed {:.3f} m/s at {:.1f} deg, spin {:.1f} rad/s\n",
               r.restitution_measured, p.restitution, r.rebound_speed_m_s, r.rebound_angle_deg, r.spin_rad_s);
  }
  return {{"case", "impact"},
          {"cutting_energy_J", r.cutting_energy_j},
          {"deformation_energy_J", r.deformation_energy_j},
          {"cutting_energy_thesis_J", 0.21e-3},
          {"deformation_energy_thesis_J", 0.23e-3},
          {"mean_normal_force_N", r.mean_normal_force_n},
          {"mean_tangential_force_N", r.mean_tangential_force_n},
          {"impulse_momentum_normal_force_N", r.impulse_normal_force_n},
          {"impulse_momentum_tangential_force_N", r.impulse_tangential_force_n},
          {"contact_time_s", r.contact_time_s},
          {"restitution_measured", r.restitution_measured},
          {"rebound_speed_m_s", r.rebound_speed_m_s},
          {"rebound_angle_deg", r.rebound_angle_deg},
          {"dt_s", p.dt_s}};
}

nlohmann::json rebound(const std::map<std::string, std::string>& kv, bool print) {
  dem::CaseParams p = dem::hertz_rebound_defaults();
  p.apply(kv);
  const dem::ReboundResult r = dem::run_hertz_rebound(p);
  if (print) {
    fmt::print("hertz-rebound (r = {:.3g} m ore, normal incidence {:.3g} m/s on a triangulated mild-steel plane)\n",
               p.radius_m, p.velocity_m_s);
    fmt::print("  restitution           ours {:.4f}   input e = {:.4g}\n", r.restitution_measured, p.restitution);
    fmt::print("  contact time          ours {:.4e} s   elastic Hertz {:.4e} s (damped contacts last longer)\n",
               r.contact_time_s, r.contact_time_analytic_s);
    fmt::print("  peak overlap          ours {:.4e} m   elastic Hertz {:.4e} m\n", r.peak_overlap_m,
               r.peak_overlap_analytic_m);
  }
  return {{"case", "hertz-rebound"},
          {"restitution_input", p.restitution},
          {"restitution_measured", r.restitution_measured},
          {"contact_time_s", r.contact_time_s},
          {"contact_time_analytic_s", r.contact_time_analytic_s},
          {"peak_overlap_m", r.peak_overlap_m},
          {"peak_overlap_analytic_m", r.peak_overlap_analytic_m},
          {"dt_s", p.dt_s}};
}

}  // namespace

void add_verify_command(CLI::App& app) {
  auto opt = std::make_shared<VerifyOptions>();
  auto* sub = app.add_subcommand("verify", "Single-particle DEM verification cases (thesis ch. 5) vs analytic values");
  sub->add_option("--case", opt->which, "pin-on-disk | impact | hertz-rebound (default: all three)")
      ->check(CLI::IsMember({"pin-on-disk", "impact", "hertz-rebound"}));
  sub->add_option("--set", opt->sets,
                  "override key=value: radius_m density_kg_m3 shear_modulus_Pa poisson velocity_m_s angle_deg "
                  "force_N restitution friction dt_s mesh_size_m");
  sub->add_flag("--json", opt->json, "one JSON object per case, one per line");
  sub->add_option("--sensitivity", opt->sensitivity,
                  "s1 | s2 | all: the thesis's one-factor sensitivity tables (Tables 5.10-5.13) with plots, to -o DIR")
      ->check(CLI::IsMember({"s1", "s2", "all"}));
  sub->add_option("-o,--out", opt->out, "output folder for --sensitivity");
  sub->add_flag("--force", opt->force, "with --sensitivity: clear an output folder that holds another run's results");
  sub->callback([opt] {
    if (!opt->sensitivity.empty()) {
      run_sensitivity(*opt);
      return;
    }
    const auto kv = parse_key_values(opt->sets);
    std::vector<std::string> cases;
    if (opt->which.empty()) cases = {"pin-on-disk", "impact", "hertz-rebound"};
    else cases = {opt->which};
    for (const auto& c : cases) {
      nlohmann::json j;
      if (c == "pin-on-disk") j = pin_on_disk(kv, !opt->json);
      else if (c == "impact") j = impact(kv, !opt->json);
      else j = rebound(kv, !opt->json);
      if (opt->json) std::printf("%s\n", j.dump().c_str());
      else std::printf("\n");
    }
  });
}

}  // namespace bionicwear::cli
