#pragma once
// The thesis's single-particle sensitivity studies, regenerated: S1
// pin-on-disk sliding wear (Table 5.10 -> Table 5.11, Figs. 5.14-5.18) and
// S2 single-particle impact wear (Table 5.13, Figs. 5.24-5.33), one factor
// at a time around the reference cases (Tables 5.9, 5.12), each point run
// in the DEM core (dem/cases/verify.hpp) next to its analytic value.
//   bionicwear verify --sensitivity s1|s2|all -o DIR
// writes DIR/summary.json, DIR/<s1|s2>_sensitivity.csv, DIR/report.md and
// plots (PNG + SVG, gnuplot).  See docs/dem.md "Single-particle sensitivities".
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bionicwear::studies {

/// One factor of a sensitivity table: the values swept and what the thesis
/// reports for it.
struct SensitivityFactor {
  std::string key;        ///< dem::CaseParams key (verify --set), e.g. "radius_m"
  std::string label;      ///< "particle radius"
  std::string unit;       ///< unit of `values` as printed
  double to_si = 1;       ///< values * to_si = the key's SI value
  std::vector<double> values;
  std::string thesis;     ///< the thesis's finding (Table 5.11 / the text of Figs. 5.24-5.33)
  std::string figure;     ///< "Fig. 5.14"
};

/// One DEM run of a sweep.  `ok` = false when the run failed (e.g. a time
/// step beyond the stable range); `error` says why.
struct SensitivityPoint {
  std::string key;
  double value = 0;       ///< in the factor's unit
  bool ok = true;
  std::string error;
  nlohmann::json result;  ///< the case's measured and analytic quantities
};

struct SensitivityStudy {
  std::string scenario;   ///< "s1" | "s2"
  std::vector<SensitivityFactor> factors;
  std::vector<SensitivityPoint> points;
  nlohmann::json reference;  ///< the reference case's result
};

/// The factors of Table 5.10 plus the lower shear moduli (Fig. 5.17) and
/// the larger steps (Fig. 5.18); rotating speed in rad/s on the 22 mm track.
std::vector<SensitivityFactor> s1_factors();
/// The factors of Table 5.13, the impact angle in 5 deg steps and the
/// larger steps of Fig. 5.33.
std::vector<SensitivityFactor> s2_factors();

/// Runs every point (cheap: < 1 s each here).  `scenario` = "s1" or "s2".
SensitivityStudy run_single_particle_sensitivity(const std::string& scenario);

/// Writes CSV, plots and a Markdown section; returns the section.
std::string write_single_particle_sensitivity(const SensitivityStudy& s, const std::filesystem::path& dir,
                                              std::vector<std::string>& warnings);

}  // namespace bionicwear::studies
