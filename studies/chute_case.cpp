#include "studies/chute_case.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "dem/core/system.hpp"
#include "dem/engine/runner.hpp"
#include "studies/chute_setup.hpp"
#include "studies/warm_start.hpp"
#include "util/error.hpp"

namespace bionicwear::studies {

using dem::Vec3;

bool SteadyDetector::add(double t, double fed_kg, double outlet_kg, double holdup_kg) {
  samples_.push_back({t, fed_kg, outlet_kg, holdup_kg});
  const Sample* back = nullptr;
  for (const auto& q : samples_)
    if (q.t <= t - span_ * (1 - 1e-6)) back = &q;
  if (!back) return false;
  const double out = outlet_kg - back->outlet, in = fed_kg - back->fed;
  return in > 0 && out >= (1 - tol_) * in && std::abs(holdup_kg - back->holdup) <= tol_ * holdup_kg;
}

nlohmann::json ChuteCaseResult::to_json() const {
  nlohmann::json retries = nlohmann::json::array();
  for (const auto& r : step_retries) retries.push_back({{"dt_s", r.dt_s}, {"error", r.error}});
  nlohmann::json z = nlohmann::json::array();
  for (const auto& zt : zones)
    z.push_back({{"zone", zt.name},
                 {"archard_m3", zt.archard_m3},
                 {"archard_rate_m3_s", window_s > 0 ? zt.archard_m3 / window_s : 0.0},
                 {"cutting_J", zt.cutting_j},
                 {"deformation_J", zt.deformation_j},
                 {"impact_mass_kg", zt.impact_mass_kg},
                 {"area_m2", zt.area_m2},
                 {"normal_force_N", zt.normal_force_n},
                 {"tangential_force_N", zt.tangential_force_n}});
  nlohmann::json j = {{"zones", z},
          {"window_s", window_s},
          {"window_begin_s", window_begin_s},
          {"steady", steady},
          {"holdup_kg", holdup_kg},
          {"curved_speed_in_m_s", curved_speed_in_m_s},
          {"curved_speed_out_m_s", curved_speed_out_m_s},
          {"archard_m3", archard_m3},
          {"archard_rate_m3_s", window_s > 0 ? archard_m3 / window_s : 0.0},
          {"impact_mass_kg", impact_mass_kg},
          {"cutting_J", cutting_j},
          {"deformation_J", deformation_j},
          {"outlet_rate_kg_s", outlet_rate_kg_s},
          {"feed_rate_kg_s", feed_rate_kg_s},
          {"feed_shortfalls", feed_shortfalls},
          {"mean_normal_force_N", mean_fn_n},
          {"mean_tangential_force_N", mean_ft_n},
          {"max_depth_rate_m_s", max_depth_rate_m_s},
          {"scale_to_full", scale_to_full},
          {"triangles", mesh.num_triangles()},
          {"max_particles", max_particles},
          {"work_per_step",
           {{"particles", work.particles},
            {"pair_entries", work.pair_entries},
            {"pair_contacts", work.pair_contacts},
            {"wall_candidates", work.wall_candidates},
            {"wall_contacts", work.wall_contacts}}},
          {"steps", steps},
          {"particle_steps", particle_steps},
          {"wall_s", wall_s},
          {"wall_time_s", wall_s},
          {"simulated_time_s", simulated_time_s},
          {"warm_start", warm_start ? nlohmann::json(warm_source) : nlohmann::json(nullptr)},
          {"particle_steps_per_s", wall_s > 0 ? particle_steps / wall_s : 0.0},
          {"rebuilds", rebuilds},
          {"wall_refreshes", wall_refreshes},
          {"list_inserts", list_inserts},
          {"relists", relists},
          {"relisted_particles", relisted},
          {"seed", seed},
          {"dt_s", dt_s},
          {"step_retries", retries}};
  if (warm_start) j["warm_dropped"] = warm_dropped;
  return j;
}

std::array<double, 2> triangle_sw(const mesher::WallMesh& m, std::size_t t) {
  std::array<double, 2> c{0, 0};
  for (const auto v : m.triangles[t])
    for (int k = 0; k < 2; ++k) c[static_cast<size_t>(k)] += m.surface_coords[v][static_cast<size_t>(k)] / 3;
  return c;
}

ChuteCaseResult ChuteCaseResult::from_json(const nlohmann::json& j) {
  ChuteCaseResult r;
  r.window_s = j["window_s"];
  r.window_begin_s = j.value("window_begin_s", 0.0);
  r.steady = j.value("steady", true);
  r.holdup_kg = j.value("holdup_kg", 0.0);
  r.curved_speed_in_m_s = j.value("curved_speed_in_m_s", 0.0);
  r.curved_speed_out_m_s = j.value("curved_speed_out_m_s", 0.0);
  r.archard_m3 = j["archard_m3"];
  r.impact_mass_kg = j["impact_mass_kg"];
  r.cutting_j = j["cutting_J"];
  r.deformation_j = j["deformation_J"];
  r.outlet_rate_kg_s = j["outlet_rate_kg_s"];
  r.feed_rate_kg_s = j["feed_rate_kg_s"];
  r.feed_shortfalls = j.value("feed_shortfalls", 0);
  r.mean_fn_n = j["mean_normal_force_N"];
  r.mean_ft_n = j["mean_tangential_force_N"];
  r.max_depth_rate_m_s = j["max_depth_rate_m_s"];
  r.scale_to_full = j["scale_to_full"];
  r.max_particles = j["max_particles"];
  if (j.contains("work_per_step")) {
    const auto& w = j["work_per_step"];
    r.work = {w.value("particles", 0.0), w.value("pair_entries", 0.0), w.value("pair_contacts", 0.0),
              w.value("wall_candidates", 0.0), w.value("wall_contacts", 0.0)};
  }
  r.steps = j["steps"];
  r.particle_steps = j["particle_steps"];
  r.wall_s = j["wall_s"];
  r.simulated_time_s = j.value("simulated_time_s", 0.0);
  r.warm_start = j.contains("warm_start") && !j["warm_start"].is_null();
  if (r.warm_start) r.warm_source = j["warm_start"].is_string() ? j["warm_start"].get<std::string>() : "";
  r.warm_dropped = j.value("warm_dropped", std::size_t{0});
  r.rebuilds = j.value("rebuilds", std::int64_t{0});
  r.wall_refreshes = j.value("wall_refreshes", std::int64_t{0});
  r.list_inserts = j.value("list_inserts", std::int64_t{0});
  r.relists = j.value("relists", std::int64_t{0});
  r.relisted = j.value("relisted_particles", std::int64_t{0});
  r.seed = j["seed"];
  r.dt_s = j.value("dt_s", 0.0);
  for (const auto& q : j.value("step_retries", nlohmann::json::array()))
    r.step_retries.push_back({q.at("dt_s").get<double>(), q.at("error").get<std::string>()});
  for (const auto& z : j["zones"]) {
    ZoneTotals zt;
    zt.name = z["zone"];
    zt.archard_m3 = z["archard_m3"];
    zt.cutting_j = z["cutting_J"];
    zt.deformation_j = z["deformation_J"];
    zt.impact_mass_kg = z["impact_mass_kg"];
    zt.area_m2 = z["area_m2"];
    zt.normal_force_n = z.value("normal_force_N", 0.0);
    zt.tangential_force_n = z.value("tangential_force_N", 0.0);
    r.zones.push_back(zt);
  }
  return r;
}

ChuteCaseResult run_with_step_retries(ChuteScenario scenario, const FidelitySettings& f,
                                      const std::function<ChuteCaseResult(const FidelitySettings&)>& run,
                                      int max_retries, double factor, const CaseRetryLog& on_retry) {
  FidelitySettings f_used = f;
  std::vector<StepRetry> retries;
  for (;;) {
    try {
      ChuteCaseResult r = run(f_used);
      r.dt_s = case_time_step(scenario, f_used);
      r.step_retries = std::move(retries);
      return r;
    } catch (const SimulationError& e) {
      if (static_cast<int>(retries.size()) >= max_retries) throw;
      const double dt = case_time_step(scenario, f_used);
      retries.push_back({dt, e.what()});
      f_used.dt_s = dt * factor;
      if (on_retry) on_retry(retries.back(), f_used.dt_s);
    }
  }
}

namespace {
ChuteCaseResult run_chute_case_once(const design::DesignParams& params, const OperatingPoint& op,
                                    const FidelitySettings& fid, std::uint64_t seed, const CaseProgress& progress,
                                    const WarmStart* warm);
}  // namespace

ChuteCaseResult run_chute_case(const design::DesignParams& params, const OperatingPoint& op,
                               const FidelitySettings& fid, std::uint64_t seed, const CaseProgress& progress,
                               const CaseRetryLog& on_retry, const WarmStart* warm) {
  return run_with_step_retries(
      op.scenario, fid,
      [&](const FidelitySettings& f) { return run_chute_case_once(params, op, f, seed, progress, warm); },
      kStepRetries, kStepRetryFactor, on_retry);
}


namespace {

/// The settings one run uses, checked: a warm start measures a fixed
/// window after its re-settle.
FidelitySettings checked_settings(const design::DesignParams& params, const OperatingPoint& op,
                                  const FidelitySettings& fid_in, const WarmStart* warm) {
  FidelitySettings fid = fid_in;
  if (warm && warm->particles) {
    require(warm->resettle_s >= 0, "life.resettle_s", warm->resettle_s, "must be >= 0 (s)");
    require(fid.window_length_s > 0, "fidelity.window_length_s", fid.window_length_s, "must be > 0 (s)");
    fid.steady_auto = false;
    fid.window_begin_s = warm->resettle_s;
    fid.window_end_s = warm->resettle_s + fid.window_length_s;
    fid.sim_time_s = fid.window_end_s;
  }
  require(fid.sim_time_s > 0, "fidelity.sim_time_s", fid.sim_time_s, "must be > 0 (s)");
  if (fid.steady_auto) {
    require(fid.window_length_s > 0 && fid.window_length_s < fid.sim_time_s, "fidelity.window_length_s",
            fid.window_length_s, "must be > 0 and below sim_time_s (s)");
    require(fid.steady_span_s > 0 && fid.steady_span_s < fid.sim_time_s, "fidelity.steady_span_s", fid.steady_span_s,
            "must be > 0 and below sim_time_s (s)");
    require(fid.steady_tol > 0 && fid.steady_tol < 1, "fidelity.steady_tol", fid.steady_tol, "must lie in (0, 1)");
  } else {
    require(fid.window_begin_s >= 0 && fid.window_end_s > fid.window_begin_s &&
                fid.window_end_s <= fid.sim_time_s + 1e-12,
            "fidelity.window_s", fmt::format("[{}, {}]", fid.window_begin_s, fid.window_end_s),
            "need 0 <= begin < end <= sim_time_s");
  }
  require(fid.stiffness_scale > 0 && fid.stiffness_scale <= 1, "fidelity.stiffness_scale", fid.stiffness_scale,
          "must be in (0, 1]");
  require(op.radii_m.size() == op.mass_fractions.size() && !op.radii_m.empty(), "particles.radii_mm",
          op.radii_m.size(), "needs one mass fraction per radius");
  const bool s3 = op.scenario == ChuteScenario::s3_loading;
  const design::ChuteKind want = s3 ? design::ChuteKind::loading : design::ChuteKind::impact;
  if (params.chute.kind != want)
    throw bad_value("chute.kind", design::to_string(params.chute.kind),
                    fmt::format("scenario {} needs a {} chute", to_string(op.scenario), design::to_string(want)));
  return fid;
}

/// The measurement of one chute run, hooked into the runner after every
/// chunk (1 ms of feed and sink cadence): the steady-state test, the wear
/// window (per-triangle snapshot at its start, zone totals at its end),
/// the window means of forces, work and hold-up, the time series.
class ChuteMeter {
 public:
  ChuteMeter(const OperatingPoint& op, const FidelitySettings& fid, double dt, ChuteCaseResult& res,
             std::vector<int> tri_zone, std::vector<SpeedProbe> probes)
      : op_(op), fid_(fid), res_(res), tri_zone_(std::move(tri_zone)), probes_(std::move(probes)),
        steps_per_chunk_(std::max<std::int64_t>(1, std::llround(kChunk / dt))),
        chunk_s_(static_cast<double>(steps_per_chunk_) * dt),
        series_every_(std::max(1, static_cast<int>(std::lround(fid.series_every_s / chunk_s_)))),
        check_every_(std::max<std::int64_t>(1, std::llround(0.05 / chunk_s_))),
        win_b_(fid.steady_auto ? kNever : fid.window_begin_s), win_e_(fid.steady_auto ? kNever : fid.window_end_s),
        t_cap_(fid.steady_auto ? fid.sim_time_s : fid.window_end_s), steady_(fid.steady_span_s, fid.steady_tol) {}

  std::int64_t next_chunk(const dem::System& sys) const { return sys.time() >= t_stop() ? 0 : steps_per_chunk_; }
  void after_chunk(const dem::Runner& run);
  /// Where the run ends: the window's end once known, else the cap.
  double end_time() const { return win_e_ < kNever ? win_e_ : t_cap_; }
  /// The window means into the result.
  void finish();

 private:
  static constexpr double kChunk = 1e-3;  ///< feed / sink cadence (s)
  static constexpr double kNever = 1e300;
  static constexpr int kSensor = 0;       ///< the outlet sensor
  double t_stop() const { return end_time() - 0.5 * chunk_s_; }
  void check_steady(const dem::Runner& run, double t);
  void open_window(const dem::System& sys, double t);
  void sample_window(const dem::System& sys, std::int64_t chunk);
  void close_window(const dem::System& sys, double t);
  void add_series_point(const dem::System& sys, double t);

  const OperatingPoint& op_;
  const FidelitySettings& fid_;
  ChuteCaseResult& res_;
  std::vector<int> tri_zone_;
  std::vector<SpeedProbe> probes_;
  const std::int64_t steps_per_chunk_;
  const double chunk_s_;
  const int series_every_;
  const std::int64_t check_every_;
  // Window: fixed, or from the steady-state test (see FidelitySettings).
  double win_b_, win_e_;
  const double t_cap_;
  SteadyDetector steady_;
  bool in_window_ = false;
  std::vector<double> a0_, c0_, d0_, in0_, it0_;  // per-triangle snapshot at window start
  double outlet0_ = 0, fn_sum_ = 0, ft_sum_ = 0;
  ChuteCaseResult::Work work_;  // sums over the window's chunk ends
  std::int64_t f_samples_ = 0;
  double holdup_sum_ = 0;
  std::int64_t holdup_n_ = 0;
};

double holdup(const dem::System& sys) {
  double m = 0;
  for (size_t i = 0; i < sys.size(); ++i) m += sys.mass(i);
  return m;
}

void ChuteMeter::after_chunk(const dem::Runner& run) {
  const dem::System& sys = run.system();
  const std::int64_t c = run.counters().chunks;  // chunks done, this one included
  const double t = sys.time();
  if (fid_.steady_auto && !in_window_ && c % check_every_ == 0) check_steady(run, t);
  if (!in_window_ && t >= win_b_ - 1e-12) open_window(sys, t);
  if (in_window_ && t <= win_e_ + 1e-12) sample_window(sys, c);
  if (in_window_ && t >= win_e_ - 0.5 * chunk_s_ && res_.window_s == 0) close_window(sys, t);
  if (c % series_every_ == 0 || t >= t_stop()) add_series_point(sys, t);
}

void ChuteMeter::check_steady(const dem::Runner& run, double t) {
  const dem::System& sys = run.system();
  const bool passed = steady_.add(t, run.factory(0).state().placed_mass, sys.sensor_mass(kSensor), holdup(sys));
  if (passed || t >= fid_.sim_time_s - fid_.window_length_s - 0.5 * chunk_s_) {
    res_.steady = passed;  // not passed by the last chance: measured anyway, flagged
    win_b_ = t;
    win_e_ = t + fid_.window_length_s;
  }
}

void ChuteMeter::open_window(const dem::System& sys, double t) {
  const dem::Wall& wall = sys.walls()[0];
  in_window_ = true;
  res_.window_begin_s = t;
  a0_ = wall.wear.archard_m3;
  in0_ = wall.wear.impulse_n_ns;
  it0_ = wall.wear.impulse_t_ns;
  c0_ = wall.wear.cutting_j;
  d0_ = wall.wear.deformation_j;
  outlet0_ = sys.sensor_mass(kSensor);
}

void ChuteMeter::sample_window(const dem::System& sys, std::int64_t chunk) {
  fn_sum_ += sys.last_totals().fn;
  ft_sum_ += sys.last_totals().ft;
  work_.particles += static_cast<double>(sys.size());
  work_.pair_entries += static_cast<double>(sys.neighbor_count());
  work_.pair_contacts += static_cast<double>(sys.last_totals().pair_contacts);
  work_.wall_candidates += static_cast<double>(sys.wall_candidate_count());
  work_.wall_contacts += static_cast<double>(sys.last_totals().wall_contacts);
  ++f_samples_;
  if (chunk % check_every_ == 0) {
    holdup_sum_ += holdup(sys);
    ++holdup_n_;
    for (auto& pr : probes_) pr.sample(sys);
  }
}

void ChuteMeter::close_window(const dem::System& sys, double t) {
  const dem::Wall& wall = sys.walls()[0];
  const auto& zn = design::zone_names();
  const bool s3 = op_.scenario == ChuteScenario::s3_loading;
  const size_t nt = tri_zone_.size();
  ChuteCaseResult& res = res_;
  if (holdup_n_ == 0) {  // a window shorter than the 0.05 s sampling: its end is the sample
    holdup_sum_ += holdup(sys);
    ++holdup_n_;
    for (auto& pr : probes_) pr.sample(sys);
  }
  res.window_s = t - res.window_begin_s;
  res.outlet_rate_kg_s = (sys.sensor_mass(kSensor) - outlet0_) / res.window_s;
  res.tri_wear_m3.assign(nt, 0);
  res.tri_archard_m3.assign(nt, 0);
  res.tri_cutting_j.assign(nt, 0);
  res.tri_deformation_j.assign(nt, 0);
  std::map<int, ZoneTotals> zt;
  for (size_t k = 0; k < nt; ++k) {
    auto& z = zt[tri_zone_[k]];
    z.name = zn[static_cast<size_t>(tri_zone_[k])];
    const double da = wall.wear.archard_m3[k] - a0_[k];
    const double dc = wall.wear.cutting_j[k] - c0_[k];
    const double dd = wall.wear.deformation_j[k] - d0_[k];
    const double mass = dc / op_.eps_c_j_kg + dd / op_.eps_d_j_kg;
    z.archard_m3 += da;
    z.cutting_j += dc;
    z.deformation_j += dd;
    z.impact_mass_kg += mass;
    z.area_m2 += wall.area(k);
    z.normal_force_n += wall.wear.impulse_n_ns[k] - in0_[k];  // impulse; divided by the window below
    z.tangential_force_n += wall.wear.impulse_t_ns[k] - it0_[k];
    res.archard_m3 += da;
    res.cutting_j += dc;
    res.deformation_j += dd;
    res.impact_mass_kg += mass;
    res.tri_wear_m3[k] = s3 ? da : mass / op_.steel_density;
    res.tri_archard_m3[k] = da;
    res.tri_cutting_j[k] = dc;
    res.tri_deformation_j[k] = dd;
  }
  for (auto& [id, z] : zt) {
    z.normal_force_n /= res.window_s;
    z.tangential_force_n /= res.window_s;
    res.zones.push_back(z);
  }
}

void ChuteMeter::add_series_point(const dem::System& sys, double t) {
  const dem::Wall& wall = sys.walls()[0];
  SeriesPoint p;
  p.t = t;
  p.archard_m3 = dem::sum_of(wall.wear.archard_m3);
  p.cutting_j = dem::sum_of(wall.wear.cutting_j);
  p.deformation_j = dem::sum_of(wall.wear.deformation_j);
  p.outlet_kg = sys.sensor_mass(kSensor);
  p.fn_n = sys.last_totals().fn;
  p.ft_n = sys.last_totals().ft;
  p.particles = sys.size();
  res_.series.push_back(p);
}

void ChuteMeter::finish() {
  if (holdup_n_ > 0) res_.holdup_kg = holdup_sum_ / static_cast<double>(holdup_n_);
  if (probes_.size() == 2) {
    res_.curved_speed_in_m_s = probes_[0].speed();
    res_.curved_speed_out_m_s = probes_[1].speed();
  }
  if (f_samples_ > 0) {
    const double samples = static_cast<double>(f_samples_);
    res_.mean_fn_n = fn_sum_ / samples;
    res_.mean_ft_n = ft_sum_ / samples;
    res_.work = {work_.particles / samples, work_.pair_entries / samples, work_.pair_contacts / samples,
                 work_.wall_candidates / samples, work_.wall_contacts / samples};
  }
}

/// The liner's critical spot: wear depth rate binned along s (25 mm bins
/// over the bottom), so single small triangles do not dominate.
double max_depth_rate(const ChuteCaseResult& res, const dem::Wall& wall) {
  if (res.mesh.surface_coords.empty() || !(res.window_s > 0)) return 0;
  const double bin = 0.025;
  std::map<long, std::pair<double, double>> bins;  // volume, area
  for (size_t k = 0; k < res.mesh.num_triangles(); ++k) {
    auto& b = bins[static_cast<long>(std::floor(triangle_sw(res.mesh, k)[0] / bin))];
    b.first += res.tri_wear_m3[k];
    b.second += wall.area(k);
  }
  double most = 0;
  for (const auto& [key, b] : bins)
    if (b.second > 0) most = std::max(most, b.first / b.second / res.window_s);
  return most;
}

/// The run's counts, final state and list work into the result.
void record_run(ChuteCaseResult& res, const dem::Runner& run) {
  const dem::System& sys = run.system();
  const dem::RunCounters& n = run.counters();
  res.steps = n.steps;
  res.particle_steps = n.particle_steps;
  res.max_particles = n.max_particles;
  res.feed_shortfalls = static_cast<int>(n.feed_shortfalls);
  res.max_depth_rate_m_s = max_depth_rate(res, sys.walls()[0]);
  res.feed_rate_kg_s = run.factory(0).state().placed_mass / sys.time();
  res.simulated_time_s = sys.time();
  res.final_particles.resize(sys.size());
  for (size_t i = 0; i < sys.size(); ++i) {
    const Vec3 &x = sys.position(i), &v = sys.velocity(i), &w = sys.omega(i);
    res.final_particles[i] = {{x[0], x[1], x[2]}, {v[0], v[1], v[2]}, {w[0], w[1], w[2]}, sys.radius(i)};
  }
  res.rebuilds = sys.rebuild_count();
  res.wall_refreshes = sys.wall_refresh_count();
  res.list_inserts = sys.list_insert_count();
  res.relists = sys.relist_count();
  res.relisted = sys.relisted_particles();
}

ChuteCaseResult run_chute_case_once(const design::DesignParams& params, const OperatingPoint& op,
                                    const FidelitySettings& fid_in, std::uint64_t seed, const CaseProgress& progress,
                                    const WarmStart* warm) {
  const auto t_start = std::chrono::steady_clock::now();
  const FidelitySettings fid = checked_settings(params, op, fid_in, warm);
  ChuteGeometry geo = chute_geometry(params, fid, warm);
  ChuteCaseResult res;
  res.seed = seed;
  res.warm_start = warm && warm->particles;
  res.scale_to_full = geo.scale_to_full;
  // A state from another design or slice, laid onto this one.
  WarmStart laid;
  std::vector<CaseParticle> laid_particles;
  if (res.warm_start) {
    res.warm_source = warm->source;
    if (warm->max_overlap_fraction >= 0 || (warm->slice_width_m > 0 && warm->slice_width_m != geo.width_m)) {
      const double rmax = *std::max_element(op.radii_m.begin(), op.radii_m.end());
      laid = *warm;
      std::size_t cut = 0, overlapping = 0;
      laid_particles = geo.slice && warm->slice_width_m > 0
                           ? relay_periodic_slice(*warm->particles, warm->slice_width_m, geo.width_m,
                                                  std::max(0.0, warm->max_overlap_fraction), &cut)
                           : *warm->particles;
      if (warm->max_overlap_fraction >= 0)
        overlapping = drop_wall_overlaps(laid_particles, geo.mesh, warm->max_overlap_fraction, 2 * rmax,
                                         geo.slice ? geo.width_m : 0.0);
      res.warm_dropped = cut + overlapping;
      laid.particles = &laid_particles;
      warm = &laid;
    }
  }
  res.feed_rate_kg_s = op.feed_kg_s / res.scale_to_full;

  ChuteMaterials mats;
  dem::Runner run(chute_system(op, fid, geo, seed, warm, &mats));
  const dem::SimParams& sp = run.system().params();
  const double rmax = *std::max_element(op.radii_m.begin(), op.radii_m.end());
  run.add_factory(inlet_factory(op, geo, sp, res.feed_rate_kg_s, mats.ore, seed),
                  {dem::FeedSchedule::When::chunk_start, 1, 0, 1e300});
  run.set_sinks(chute_sinks(geo, rmax), 1);

  ChuteMeter meter(op, fid, sp.dt, res, report_zones(geo), curved_zone_probes(geo.surface()));
  dem::LoopHooks hooks;
  hooks.next_chunk = [&](const dem::System& sys) { return meter.next_chunk(sys); };
  hooks.after_chunk = [&](dem::Runner& r) { meter.after_chunk(r); };
  if (progress)
    hooks.progress = [&](const dem::Runner& r) { progress(r.system().time(), meter.end_time(), r.system().size()); };
  res.mesh = std::move(geo.mesh);
  run.run(hooks);
  meter.finish();
  record_run(res, run);
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace

}  // namespace bionicwear::studies
