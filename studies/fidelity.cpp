#include "studies/fidelity.hpp"

#include <cmath>

#include "util/toml_reader.hpp"
#include "util/error.hpp"

namespace bionicwear::studies {

std::string to_string(ChuteScenario s) { return s == ChuteScenario::s3_loading ? "s3" : "s4"; }
std::string to_string(Fidelity f) {
  switch (f) {
    case Fidelity::full: return "full";
    case Fidelity::slice: return "slice";
    case Fidelity::fast: return "fast";
  }
  return "?";
}
ChuteScenario chute_scenario_from_string(const std::string& key, const std::string& v) {
  if (v == "s3" || v == "s3_loading" || v == "loading") return ChuteScenario::s3_loading;
  if (v == "s4" || v == "s4_impact" || v == "impact") return ChuteScenario::s4_impact;
  throw bad_value(key, "'" + v + "'", "one of s3 (loading chute, abrasive), s4 (impact chute, erosive)");
}
Fidelity fidelity_from_string(const std::string& key, const std::string& v) {
  if (v == "full") return Fidelity::full;
  if (v == "slice") return Fidelity::slice;
  if (v == "fast") return Fidelity::fast;
  throw bad_value(key, "'" + v + "'", "one of full, slice, fast");
}

FidelitySettings default_fidelity(ChuteScenario s, Fidelity f, double period_m) {
  FidelitySettings fs;
  fs.level = f;
  const bool s3 = s == ChuteScenario::s3_loading;
  if (period_m <= 0) period_m = s3 ? 0.030 : 0.007;
  // Slices hold whole texture periods: >= 30 mm (S3) / >= 28 mm (S4).
  const double min_slice = s3 ? 0.030 : 0.028;
  const double slice = std::ceil(min_slice / period_m - 1e-9) * period_m;
  // The thesis's windows (S3 1.6-2.4 s, S4 0.9-1.5 s) at its stiffness.
  const double thesis_begin = s3 ? 1.6 : 0.9, thesis_end = s3 ? 2.4 : 1.5;
  switch (f) {
    case Fidelity::full:
      fs.slice_width_m = 0;
      fs.sim_time_s = s3 ? 4.0 : thesis_end;
      fs.window_begin_s = thesis_begin;
      fs.window_end_s = thesis_end;
      break;
    case Fidelity::slice:
      fs.slice_width_m = slice;
      fs.sim_time_s = thesis_end;
      fs.window_begin_s = thesis_begin;
      fs.window_end_s = thesis_end;
      break;
    case Fidelity::fast:
      fs.slice_width_m = slice;
      fs.stiffness_scale = 0.01;
      fs.chord_error_m = 5e-5;  // half the triangles of 0.01 mm; bump volume -0.1 % (docs/geometry.md)
      fs.sim_time_s = s3 ? 1.5 : 1.2;  // cap; the run ends at the window's end
      fs.window_begin_s = s3 ? 0.5 : 0.35;
      fs.window_end_s = s3 ? 0.9 : 0.7;
      break;
  }
  // Steady window length: the thesis's windows (0.8 s S3, 0.6 s S4) at
  // thesis fidelity; at `fast` half of S3's and a quarter of S4's (0.15 s:
  // the seed-to-seed spread of group 2's wear is ~3 % there, docs/optimize.md,
  // and an S4 fast case takes ~9 min on one core here).
  fs.window_length_s = f == Fidelity::fast ? (s3 ? 0.4 : 0.15) : (s3 ? 0.8 : 0.6);
  return fs;
}

FidelitySettings FidelitySpec::for_design(double period_m) const {
  FidelitySettings f = keys;
  if (!slice_set) f.slice_width_m = default_fidelity(scenario, level, period_m).slice_width_m;
  return f;
}

nlohmann::json fidelity_to_json(const FidelitySettings& f) {
  nlohmann::json j = {{"level", to_string(f.level)},
                      {"slice_width_m", f.slice_width_m},
                      {"sim_time_s", f.sim_time_s},
                      {"steady", f.steady_auto ? "auto" : "fixed"},
                      {"window_s", {f.window_begin_s, f.window_end_s}},
                      {"window_length_s", f.window_length_s},
                      {"steady_span_s", f.steady_span_s},
                      {"steady_tol", f.steady_tol},
                      {"stiffness_scale", f.stiffness_scale},
                      {"dt_s", f.dt_s},
                      {"max_edge_m", f.max_edge_m},
                      {"chord_error_m", f.chord_error_m},
                      {"series_every_s", f.series_every_s},
                      {"skin_m", f.skin_m},
                      {"wall_skin_m", f.wall_skin_m}};
  if (f.thesis_like_coarse) j["thesis_like_coarse"] = true;  // only when set: older case folders stay comparable
  return j;
}

FidelitySpec read_fidelity(TomlReader& k, ChuteScenario s, Fidelity level) {
  FidelitySpec spec;
  spec.scenario = s;
  spec.level = level;
  FidelitySettings& f = spec.keys;
  f = default_fidelity(s, level, 0);
  f.sim_time_s = k.number("sim_time_s", f.sim_time_s);
  const auto given_window = k.get("window_s") != nullptr;
  auto w = k.numbers("window_s", {f.window_begin_s, f.window_end_s});
  if (w.size() != 2) throw bad_value(k.path("window_s"), w.size(), "needs [begin, end] in seconds");
  f.window_begin_s = w[0];
  f.window_end_s = w[1];
  const std::string steady = k.string("steady", given_window ? "fixed" : "auto");
  if (steady != "auto" && steady != "fixed")
    throw bad_value(k.path("steady"), "'" + steady + "'", "one of auto (window after steady state), fixed (window_s)");
  f.steady_auto = steady == "auto";
  f.window_length_s = k.number("window_length_s", f.window_length_s);
  f.steady_span_s = k.number("steady_span_s", f.steady_span_s);
  f.steady_tol = k.number("steady_tol", f.steady_tol);
  f.stiffness_scale = k.number("stiffness_scale", f.stiffness_scale);
  if (auto sw = k.number("slice_width_mm")) {
    f.slice_width_m = *sw * 1e-3;
    spec.slice_set = true;
  }
  f.dt_s = k.number("dt_s", f.dt_s);
  if (auto me = k.number("max_edge_mm")) f.max_edge_m = *me * 1e-3;
  if (auto ce = k.number("chord_error_mm")) f.chord_error_m = *ce * 1e-3;
  f.series_every_s = k.number("series_every_s", f.series_every_s);
  if (auto sk = k.number("skin_mm")) f.skin_m = *sk * 1e-3;
  if (auto sk = k.number("wall_skin_mm")) f.wall_skin_m = *sk * 1e-3;
  f.thesis_like_coarse = k.boolean("thesis_like_coarse", f.thesis_like_coarse);
  return spec;
}

double case_time_step(ChuteScenario scenario, const FidelitySettings& f) {
  // Reduced stiffness: the Hertz contact time grows as E^(-2/5), so the
  // step grows by the same factor to keep the steps per impact (not the
  // Rayleigh ratio, which would grow as E^(-1/2) and under-resolve impacts).
  // The thesis's steps are 1.5 us (S3) and 1 us (S4); `fast` starts from
  // 1.5 us for both: the S4 stream hits the hood at 0.8 m/s normal speed,
  // gentler than S3's 2.4 m/s, so its impacts take more steps at the same
  // step (the Hertz contact time grows as v^(-1/5)).
  const double base = (scenario == ChuteScenario::s3_loading || f.level == Fidelity::fast) ? 1.5e-6 : 1.0e-6;
  return f.dt_s > 0 ? f.dt_s : base * std::pow(f.stiffness_scale, -0.4);
}

}  // namespace bionicwear::studies
