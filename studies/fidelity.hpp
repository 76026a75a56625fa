#pragma once
// The chute case's fidelity ladder (DESIGN.md "fidelity ladder",
// docs/studies.md): the run settings of each level, their defaults per
// scenario, the TOML keys that override them, and the DEM step they give.
#include <string>

#include <nlohmann/json.hpp>

namespace bionicwear {
class TomlReader;
}

namespace bionicwear::studies {

enum class ChuteScenario { s3_loading, s4_impact };
enum class Fidelity { full, slice, fast };
std::string to_string(ChuteScenario s);
std::string to_string(Fidelity f);
ChuteScenario chute_scenario_from_string(const std::string& key, const std::string& v);
Fidelity fidelity_from_string(const std::string& key, const std::string& v);

/// Fidelity-dependent run settings.
struct FidelitySettings {
  Fidelity level = Fidelity::fast;
  double slice_width_m = 0;       ///< 0 = full chute with sides; > 0 periodic strip (whole texture periods)
  /// Simulated time; with `steady_auto` the cap (the run stops at the
  /// window's end, and a flow not steady by sim_time_s - window_length_s
  /// is measured there and flagged `steady = false`).
  double sim_time_s = 4.0;
  /// Fixed window for wear and throughput (used when steady_auto is off).
  double window_begin_s = 1.6, window_end_s = 2.4;
  /// Steady-state detection (docs/studies.md, "Steady state"): every
  /// 0.05 s the run compares, over the last `steady_span_s`, the outlet
  /// mass flow with the feed and the hold-up (mass in the system) with its
  /// value a span earlier; the window of `window_length_s` starts at the
  /// first check where outlet >= (1 - tol) feed and |change| <= tol hold-up.
  bool steady_auto = true;
  double window_length_s = 0.4;
  double steady_span_s = 0.1;
  double steady_tol = 0.04;
  double stiffness_scale = 1.0;   ///< shear moduli multiplied by this (fast: 0.01)
  double dt_s = 0;                ///< 0 = thesis step (S3 1.5e-6, S4 1e-6) x stiffness_scale^(-2/5)
  double max_edge_m = 0;          ///< 0 = the design's
  double chord_error_m = 0;       ///< bump facet deviation; 0 = the design's (fast: 0.05 mm)
  double series_every_s = 0.01;   ///< time-series cadence
  double skin_m = 0;              ///< Verlet skin; 0 = 0.3 x the largest radius
  double wall_skin_m = 0;         ///< wall-candidate skin; 0 = 1 x the Verlet skin
  bool thesis_like_coarse = false;  ///< bumps as coarse as the thesis's meshes (mesher option; docs/geometry.md)
};
/// A study's or an optimisation's fidelity keys over the defaults of a
/// level.  The slice width depends on the design's texture period, so
/// `for_design` resolves it per design unless the keys set it.
struct FidelitySpec {
  ChuteScenario scenario = ChuteScenario::s3_loading;
  Fidelity level = Fidelity::fast;
  FidelitySettings keys;        ///< default_fidelity(scenario, level, 0) with the keys read over it
  bool slice_set = false;
  FidelitySettings for_design(double period_m) const;
};
/// Reads the fidelity keys of one TOML table (sim_time_s, window_s,
/// steady, window_length_s, steady_span_s, steady_tol, stiffness_scale,
/// slice_width_mm, dt_s, max_edge_mm, chord_error_mm, series_every_s,
/// skin_mm, wall_skin_mm; docs/studies.md) over the level's defaults.  Giving window_s
/// without steady = "auto" fixes the window.  Range errors name the key.
FidelitySpec read_fidelity(TomlReader& k, ChuteScenario s, Fidelity level);
/// Every field, for provenance and cache keys.
nlohmann::json fidelity_to_json(const FidelitySettings& f);

/// Defaults for a scenario and level (see docs/studies.md for the table).
/// `period_m` is the texture period across the width (d0 or f0) used to
/// size slices (0 = smooth: a default period is used).
FidelitySettings default_fidelity(ChuteScenario s, Fidelity f, double period_m);

/// The DEM step of a case: `f.dt_s`, or (0) the thesis step (S3 and every
/// `fast` case 1.5 us, S4 slice/full 1 us) x stiffness_scale^(-2/5), the
/// factor that keeps the steps per Hertz impact at reduced stiffness.
double case_time_step(ChuteScenario scenario, const FidelitySettings& f);

}  // namespace bionicwear::studies
