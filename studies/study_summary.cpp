#include "studies/study_summary.hpp"

#include <map>
#include <numeric>

#include <fmt/format.h>

namespace bionicwear::studies {

Stats stats(const std::vector<double>& v) {
  Stats s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) {
    s.mean = std::nan("");  // e.g. a throughput ratio before any mass reached the outlet
    return s;
  }
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / s.n;
  if (s.n > 1) {
    double ss = 0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.se = std::sqrt(ss / (s.n - 1) / s.n);
  }
  return s;
}
nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double jget(const nlohmann::json& j) { return j.is_number() ? j.get<double>() : std::nan(""); }
std::string pm(double mean, double se, const char* f) {
  if (!std::isfinite(mean)) return "–";
  std::string s = fmt::format(fmt::runtime(f), mean);
  if (std::isfinite(se)) s += " ± " + fmt::format(fmt::runtime(f), se);
  return s;
}

/// The study's objective value for one case: S3 Archard volume, S4 impact
/// wear volume (mass / rho_steel), both over the window, scaled to the full
/// chute width.
double wear_volume(const StudySpec& s, const ChuteCaseResult& r, double lambda) {
  if (s.scenario == ChuteScenario::s3_loading) return r.archard_m3 * r.scale_to_full;
  double mass = r.impact_mass_kg;
  if (lambda > 0) mass = (r.cutting_j / (lambda * s.op.eps_d_j_kg) + r.deformation_j / s.op.eps_d_j_kg);
  return mass / s.op.steel_density * r.scale_to_full;
}

DesignSummary summarise(const StudySpec& s, const std::string& name, const std::vector<const CaseRun*>& runs) {
  DesignSummary d;
  d.name = name;
  std::vector<double> out, fn, ft, dr, hu, vi, vo, wb, ifn, ift, bfn;
  std::map<std::string, std::vector<double>> zr;
  for (const CaseRun* r : runs) {
    const ChuteCaseResult& x = r->result;
    hu.push_back(x.holdup_kg * x.scale_to_full);
    wb.push_back(x.window_begin_s);
    if (x.curved_speed_in_m_s > 0) vi.push_back(x.curved_speed_in_m_s);
    if (x.curved_speed_out_m_s > 0) vo.push_back(x.curved_speed_out_m_s);
    if (!x.steady) ++d.not_steady;
    d.per_seed_wear.push_back(wear_volume(s, x));
    d.per_seed_outlet.push_back(x.outlet_rate_kg_s * x.scale_to_full);
    fn.push_back(x.mean_fn_n * x.scale_to_full);
    ft.push_back(x.mean_ft_n * x.scale_to_full);
    dr.push_back(x.max_depth_rate_m_s);
    bool forces_recorded = false;  // per-zone forces exist from commit f0119b2 on
    for (const auto& z : x.zones)
      if (z.name == "impact" && z.normal_force_n > 0) {
        forces_recorded = true;
        ifn.push_back(z.normal_force_n * x.scale_to_full);
        ift.push_back(z.tangential_force_n * x.scale_to_full);
      }
    if (forces_recorded && s.scenario == ChuteScenario::s4_impact)
      for (const auto& z : x.zones)
        if (z.name == "curved") bfn.push_back(z.normal_force_n * x.scale_to_full);
    for (const auto& z : x.zones) {
      const double v = s.scenario == ChuteScenario::s3_loading ? z.archard_m3 : z.impact_mass_kg / s.op.steel_density;
      zr[z.name].push_back(x.window_s > 0 ? v / x.window_s * x.scale_to_full : 0.0);
    }
  }
  d.wear = stats(d.per_seed_wear);
  d.outlet = stats(d.per_seed_outlet);
  d.fn = stats(fn);
  d.ft = stats(ft);
  d.depth_rate = stats(dr);
  d.holdup = stats(hu);
  d.impact_fn = stats(ifn);
  d.impact_ft = stats(ift);
  d.below_fn = stats(bfn);
  d.window_begin = stats(wb);
  d.speed_in = stats(vi);  // empty: NaN (no curved zone)
  d.speed_out = stats(vo);
  for (auto& [z, v] : zr) d.zone_rates.emplace_back(z, stats(v));
  return d;
}

/// Paired (common random numbers) reduction % per seed: 100 (1 - B_i / S_i).
Stats paired_reduction(const DesignSummary& smooth, const DesignSummary& b) {
  std::vector<double> r;
  for (size_t i = 0; i < std::min(smooth.per_seed_wear.size(), b.per_seed_wear.size()); ++i)
    if (smooth.per_seed_wear[i] > 0) r.push_back(100.0 * (1.0 - b.per_seed_wear[i] / smooth.per_seed_wear[i]));
  return stats(r);
}
Stats paired_ratio(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    if (a[i] > 0) r.push_back(b[i] / a[i]);
  return stats(r);
}

}  // namespace bionicwear::studies
