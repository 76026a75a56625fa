#pragma once
// What a study makes of its cases: per-design statistics over the seeds
// (mean and standard error), paired reductions, and the sections of the
// study report (tables, the thesis comparisons, plots).  Used by
// studies/study.cpp; not part of the studies interface.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "studies/study.hpp"

namespace bionicwear::studies {

struct Stats {
  double mean = 0, se = std::nan("");  ///< mean and its standard error (NaN for one sample)
  int n = 0;
};
/// Mean and standard error of a sample (NaN mean for an empty one).
Stats stats(const std::vector<double>& v);
/// A JSON number, or null for NaN / infinity.
nlohmann::json jnum(double v);
/// A JSON number as a double (NaN for null).
double jget(const nlohmann::json& j);
/// "mean ± se" in the format `f` ("–" for NaN).
std::string pm(double mean, double se, const char* f = "{:.3g}");

/// The study's objective value for one case: S3 Archard volume, S4 impact
/// wear volume (mass / rho_steel), both over the window, scaled to the full
/// chute width.
/// `lambda` > 0: S4 wear with eps_c = lambda eps_d (the Λ sweep).
double wear_volume(const StudySpec& s, const ChuteCaseResult& r, double lambda = 0);

/// One finished (or read-back) case of a study.
struct CaseRun {
  std::string design;
  Fidelity level;
  std::uint64_t seed;
  ChuteCaseResult result;
  std::filesystem::path dir;
};

/// One design's results at one level, over its seeds.
struct DesignSummary {
  std::string name;
  double x = std::nan("");  ///< sensitivity parameter value
  Stats wear, outlet, fn, ft, depth_rate, holdup, speed_in, speed_out, window_begin;
  Stats impact_fn, impact_ft;  ///< window-mean force on the impact zone, full width (NaN: not recorded)
  Stats below_fn;              ///< S4: normal force on the hood below the impact zone (NaN: not recorded)
  int not_steady = 0;
  std::vector<double> per_seed_wear, per_seed_outlet;
  std::vector<std::pair<std::string, Stats>> zone_rates;  ///< m3/s scaled to full width
  nlohmann::json to_json(const StudySpec& s) const {
    nlohmann::json zr = nlohmann::json::object();
    for (const auto& [z, st] : zone_rates) zr[z] = {{"rate_m3_s", st.mean}, {"se", jnum(st.se)}};
    return {{"name", name},
            {"wear_volume_m3", wear.mean},
            {"wear_volume_se_m3", jnum(wear.se)},
            {"wear_mass_kg", wear.mean * s.op.steel_density},
            {"per_seed_wear_volume_m3", per_seed_wear},
            {"outlet_rate_kg_s", outlet.mean},
            {"outlet_rate_se_kg_s", jnum(outlet.se)},
            {"mean_normal_force_N", fn.mean},
            {"mean_tangential_force_N", ft.mean},
            {"max_depth_rate_m_s", depth_rate.mean},
            {"service_life_h",
             depth_rate.mean > 0 ? jnum(s.liner_thickness_m / depth_rate.mean / 3600.0) : nlohmann::json(nullptr)},
            {"zone_rates", zr},
            {"holdup_kg", holdup.mean},
            {"impact_zone_normal_force_N", jnum(impact_fn.mean)},
            {"impact_zone_tangential_force_N", jnum(impact_ft.mean)},
            {"below_impact_zone_normal_force_N", jnum(below_fn.mean)},
            {"window_begin_s", window_begin.mean},
            {"cases_not_steady", not_steady},
            {"curved_speed_in_m_s", jnum(speed_in.mean)},
            {"curved_speed_out_m_s", jnum(speed_out.mean)}};
  }
};

/// The statistics of one design's cases.
DesignSummary summarise(const StudySpec& s, const std::string& name, const std::vector<const CaseRun*>& runs);
/// Paired (common random numbers) reduction % per seed: 100 (1 - B_i / S_i).
Stats paired_reduction(const DesignSummary& smooth, const DesignSummary& b);
/// Paired ratio b_i / a_i per seed.
Stats paired_ratio(const std::vector<double>& a, const std::vector<double>& b);

/// Warnings about cases that ran other than asked (a reduced step, a short
/// feed), with their JSON records for summary.json.
struct CaseNotes {
  std::vector<std::string> warnings;
  nlohmann::json reduced_step = nlohmann::json::array();
  nlohmann::json short_fed = nlohmann::json::array();
};
CaseNotes case_notes(const StudySpec& s, const std::vector<CaseRun>& runs);

/// Writes the closed, CGAL-checked liner solid of every design as STL
/// (millimetres) under out/stl; a failure is a warning, not an error.
void write_design_stls(const std::vector<const StudyDesign*>& designs, const std::filesystem::path& out,
                       std::vector<std::string>& warnings);

/// The report's title, scenario, metric and feed paragraphs.
std::string report_head(const StudySpec& s, const std::string& metric);
/// summary.json's "metric" text.
std::string metric_description(const StudySpec& s);

/// One fidelity level: its summary.json entry (levels[]) and its report
/// section (results, Λ sweep, one-factor tables, flow, zones, the thesis
/// comparisons); plots for compare and sensitivity studies.
nlohmann::json level_results(const StudySpec& s, Fidelity level, const std::vector<const StudyDesign*>& designs,
                             const std::vector<CaseRun>& runs, const std::filesystem::path& out, std::string& report,
                             std::vector<std::string>& warnings);
/// Validation studies: the bionic/smooth wear ratio per level against the
/// finest (summary.json "ladder" and the report's table).
std::string ladder_section(const nlohmann::json& levels_json, nlohmann::json& summary);

}  // namespace bionicwear::studies
