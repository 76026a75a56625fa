#include "studies/chute_case.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <mutex>
#include <random>

#include <fmt/format.h>

#include "dem/contact/material.hpp"
#include "dem/contact/timestep.hpp"
#include "dem/core/system.hpp"
#include "dem/walls/wall.hpp"
#include "analytic/contact_models.hpp"
#include "analytic/impact_chute.hpp"
#include "util/error.hpp"
#include "mesher/mesher.hpp"
#include "optimize/evaluator.hpp"

namespace bionicwear::studies {

using dem::Vec3;

std::string to_string(Scenario s) { return s == Scenario::s3_loading ? "s3" : "s4"; }
std::string to_string(Fidelity f) {
  switch (f) {
    case Fidelity::full: return "full";
    case Fidelity::slice: return "slice";
    case Fidelity::fast: return "fast";
  }
  return "?";
}
Scenario scenario_from_string(const std::string& key, const std::string& v) {
  if (v == "s3" || v == "s3_loading" || v == "loading") return Scenario::s3_loading;
  if (v == "s4" || v == "s4_impact" || v == "impact") return Scenario::s4_impact;
  throw bad_value(key, "'" + v + "'", "one of s3 (loading chute, abrasive), s4 (impact chute, erosive)");
}
std::string to_string(Inlet i) { return i == Inlet::on_bottom ? "on_bottom" : "ballistic"; }
Inlet inlet_from_string(const std::string& key, const std::string& v) {
  if (v == "ballistic") return Inlet::ballistic;
  if (v == "on_bottom") return Inlet::on_bottom;
  throw bad_value(key, "'" + v + "'",
                  "one of ballistic (the box upstream on the stream's flight path, the thesis's factory), "
                  "on_bottom (the box on the bottom ending at first contact, particles along its tangent: "
                  "Roberts' entry)");
}
Fidelity fidelity_from_string(const std::string& key, const std::string& v) {
  if (v == "full") return Fidelity::full;
  if (v == "slice") return Fidelity::slice;
  if (v == "fast") return Fidelity::fast;
  throw bad_value(key, "'" + v + "'", "one of full, slice, fast");
}

OperatingPoint s3_operating_point() { return OperatingPoint{}; }

OperatingPoint s4_operating_point() {
  OperatingPoint op;
  op.scenario = Scenario::s4_impact;
  // Direction: the thesis's factory velocity (4.92, 1.40) m/s read downwards,
  // 15.88 deg below horizontal, which gives beta = 8.71 deg on the hood.
  // Speed: the stream's speed at the hood, 6.28 m/s, from the head-pulley
  // trajectory (Eq. 2.49-2.52, reconstructed in analytic::ImpactChuteInputs)
  // that also gives the thesis's 37 N (Eq. 7.2).  |(4.92, 1.40)| = 5.12 m/s
  // read as the speed at the hood gives 20 N in our DEM (EDEM: 30 N) and a
  // stream with only 2 % speed margin to stay on the hood's underside; at
  // 6.28 m/s our smooth hood gives the thesis's EDEM 30 / 14 N (docs/studies.md
  // "S4 reading").
  const double speed = analytic::impact_chute_trajectory(analytic::ImpactChuteInputs{}).impact_speed_m_s;
  const double dir = std::hypot(4.92, 1.40);
  op.inlet_vx_m_s = 4.92 * speed / dir;
  op.inlet_vz_m_s = -1.40 * speed / dir;
  // beta = 8.71 deg between the stream (15.88 deg below horizontal) and the
  // hood tangent => tangent 24.59 deg below horizontal at impact.
  op.first_contact_deg = std::atan2(1.40, 4.92) * 180.0 / M_PI + 8.71;
  op.factory_height_m = 0.1;
  // 45 mm across the stream: 100 t/h through the 0.1 m hood at 6.3 m/s is a
  // 20 % solid stream (at 5.1 m/s and 30 mm, 37 %, random insertion could
  // not place the feed: it delivered 80 %).
  op.factory_depth_m = 0.045;
  return op;
}

FidelitySettings default_fidelity(Scenario s, Fidelity f, double period_m) {
  FidelitySettings fs;
  fs.level = f;
  const bool s3 = s == Scenario::s3_loading;
  if (period_m <= 0) period_m = s3 ? 0.030 : 0.007;
  // Slices hold whole texture periods: >= 30 mm (S3) / >= 28 mm (S4).
  const double min_slice = s3 ? 0.030 : 0.028;
  const double slice = std::ceil(min_slice / period_m - 1e-9) * period_m;
  switch (f) {
    case Fidelity::full:
      fs.slice_width_m = 0;
      fs.sim_time_s = s3 ? 4.0 : 1.5;
      fs.window_begin_s = s3 ? 1.6 : 0.9;
      fs.window_end_s = s3 ? 2.4 : 1.5;
      break;
    case Fidelity::slice:
      fs.slice_width_m = slice;
      fs.sim_time_s = s3 ? 2.4 : 1.5;
      fs.window_begin_s = s3 ? 1.6 : 0.9;
      fs.window_end_s = s3 ? 2.4 : 1.5;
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

bool SteadyDetector::add(double t, double fed_kg, double outlet_kg, double holdup_kg) {
  samples_.push_back({t, fed_kg, outlet_kg, holdup_kg});
  const Sample* back = nullptr;
  for (const auto& q : samples_)
    if (q.t <= t - span_ * (1 - 1e-6)) back = &q;
  if (!back) return false;
  const double out = outlet_kg - back->outlet, in = fed_kg - back->fed;
  return in > 0 && out >= (1 - tol_) * in && std::abs(holdup_kg - back->holdup) <= tol_ * holdup_kg;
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

FidelitySpec read_fidelity(TomlReader& k, Scenario s, Fidelity level) {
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
  return {{"zones", z},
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
          {"warm_start", warm_start ? nlohmann::json("previous epoch's particle state") : nlohmann::json(nullptr)},
          {"particle_steps_per_s", wall_s > 0 ? particle_steps / wall_s : 0.0},
          {"rebuilds", rebuilds},
          {"wall_refreshes", wall_refreshes},
          {"list_inserts", list_inserts},
          {"relists", relists},
          {"relisted_particles", relisted},
          {"seed", seed},
          {"dt_s", dt_s},
          {"step_retries", retries}};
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

namespace {

Vec3 v3(const design::Vec3& a) { return {a[0], a[1], a[2]}; }

/// Rate-driven box factory (thesis Sec. 6.3.1: a box 0.1 m high across the
/// chute width just above first contact): every feed interval it inserts
/// the mass due at random positions in the box, with the inlet velocity.
class Feeder {
 public:
  Feeder(const OperatingPoint& op, Vec3 centre, Vec3 along, Vec3 across_xz, Vec3 velocity, double width,
         double rate, std::uint64_t seed)
      : op_(op), centre_(centre), along_(along), across_(across_xz), velocity_(velocity), width_(width),
        rate_(rate), rng_(seed) {
    // Number fractions from mass fractions (discrete_distribution normalises).
    for (size_t k = 0; k < op.radii_m.size(); ++k)
      number_fraction_.push_back(op.mass_fractions[k] / analytic::sphere_mass(op.radii_m[k], op.ore_density));
  }

  /// Inserts the mass due up to time t at random positions in the box,
  /// without overlapping each other or particles already in the box.
  /// Returns false when the box is too crowded to take what is due.
  bool feed(dem::System& sys, double t, int material) {
    const double due = rate_ * t - inserted_;
    if (due <= 0) return true;
    std::uniform_real_distribution<double> U(0, 1);
    std::discrete_distribution<int> pick(number_fraction_.begin(), number_fraction_.end());
    const double rmax = *std::max_element(op_.radii_m.begin(), op_.radii_m.end());
    // Particles already in (or near) the box.
    std::vector<std::pair<Vec3, double>> near;
    for (size_t i = 0; i < sys.size(); ++i) {
      const Vec3 d = sys.position(i) - centre_;
      if (std::abs(dot(d, along_)) < 0.5 * op_.factory_height_m + 2 * rmax &&
          std::abs(dot(d, across_)) < 0.5 * op_.factory_depth_m + 2 * rmax)
        near.emplace_back(sys.position(i), sys.radius(i));
    }
    const size_t n_old = near.size();
    double mass = 0;
    int fails = 0;
    while (mass < due && fails < 5000) {
      const double r = op_.radii_m[static_cast<size_t>(pick(rng_))];
      const double a = (U(rng_) - 0.5) * (op_.factory_height_m - 2 * r);
      const double b = (U(rng_) - 0.5) * (op_.factory_depth_m - 2 * r);
      const double c = (U(rng_) - 0.5) * (width_ - 2 * r);
      const Vec3 p = centre_ + along_ * a + across_ * b + Vec3{0, c, 0};
      bool ok = true;
      for (const auto& [q, rq] : near)
        if (norm2(p - q) < (r + rq) * (r + rq)) { ok = false; break; }
      if (!ok) { ++fails; continue; }
      near.emplace_back(p, r);
      mass += analytic::sphere_mass(r, op_.ore_density);
    }
    for (size_t k = n_old; k < near.size(); ++k) {
      dem::ParticleInit pi;
      pi.position = near[k].first;
      pi.velocity = velocity_;
      pi.radius = near[k].second;
      pi.material = material;
      sys.add_particle(pi);
    }
    inserted_ += mass;
    return mass >= due;
  }
  double inserted() const { return inserted_; }

 private:
  OperatingPoint op_;
  Vec3 centre_, along_, across_, velocity_;
  double width_, rate_;
  std::mt19937_64 rng_;
  std::vector<double> number_fraction_;
  double inserted_ = 0;
};

/// Wall meshes by (design, options), so that every evaluation of one design
/// in a process runs on the identical wall.  CGAL's constrained Delaunay
/// triangulation resolves the many cocircular lattice/ring points in an
/// order that depends on memory addresses: two meshes of the same design in
/// one process could differ in some diagonals (same vertices), which moved
/// the wear by ~2 % (see docs/studies.md, "Known limits").
mesher::WallMesh cached_wall_mesh(const design::Design& d, const mesher::MeshOptions& mo) {
  static std::mutex mu;
  static std::map<std::string, mesher::WallMesh> cache;
  const std::string key = design::design_to_toml(d.params) +
                          fmt::format("|{}|{}|{}|{}|{}", mo.max_edge_m, mo.slice_width_m, mo.include_sides,
                                      mo.chord_error_m, mo.thesis_like_coarse);
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  if (cache.size() > 32) cache.clear();
  return cache.emplace(key, mesher::build_wall_mesh(d, mo)).first->second;
}

}  // namespace

double case_time_step(Scenario scenario, const FidelitySettings& f) {
  // Reduced stiffness: the Hertz contact time grows as E^(-2/5), so the
  // step grows by the same factor to keep the steps per impact (not the
  // Rayleigh ratio, which would grow as E^(-1/2) and under-resolve impacts).
  // The thesis's steps are 1.5 us (S3) and 1 us (S4); `fast` starts from
  // 1.5 us for both: the S4 stream hits the hood at 0.8 m/s normal speed,
  // gentler than S3's 2.4 m/s, so its impacts take more steps at the same
  // step (the Hertz contact time grows as v^(-1/5)).
  const double base = (scenario == Scenario::s3_loading || f.level == Fidelity::fast) ? 1.5e-6 : 1.0e-6;
  return f.dt_s > 0 ? f.dt_s : base * std::pow(f.stiffness_scale, -0.4);
}

ChuteCaseResult run_with_step_retries(Scenario scenario, const FidelitySettings& f,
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
ChuteCaseResult run_chute_case_once(const design::DesignParams& params, const OperatingPoint& op,
                                    const FidelitySettings& fid_in, std::uint64_t seed, const CaseProgress& progress,
                                    const WarmStart* warm) {
  const auto t_start = std::chrono::steady_clock::now();
  // A warm start measures a fixed window after its re-settle.
  FidelitySettings fid = fid_in;
  if (warm && warm->particles) {
    require(warm->wall != nullptr, "warm start", "(incomplete)", "needs a wall");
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
  const bool s3 = op.scenario == Scenario::s3_loading;
  const design::ChuteKind want = s3 ? design::ChuteKind::loading : design::ChuteKind::impact;
  if (params.chute.kind != want)
    throw bad_value("chute.kind", design::to_string(params.chute.kind),
                    fmt::format("scenario {} needs a {} chute", to_string(op.scenario), design::to_string(want)));

  // --- geometry ---------------------------------------------------------------
  const bool slice = fid.slice_width_m > 0;
  design::Region slice_region;
  design::Design d;
  mesher::MeshOptions mo;
  mo.max_edge_m = fid.max_edge_m;
  mo.chord_error_m = fid.chord_error_m;
  mo.thesis_like_coarse = fid.thesis_like_coarse;
  if (slice) {
    mo.slice_width_m = fid.slice_width_m;
    mo.include_sides = false;
  }
  // build_design lays the texture over the default region; for slices the
  // mesher re-lays it periodically in the strip.
  d = design::build_design(params);
  ChuteCaseResult res;
  res.seed = seed;
  res.mesh = warm && warm->wall ? *warm->wall : cached_wall_mesh(d, mo);
  res.warm_start = warm && warm->particles;
  const design::ChuteSurface& surf = d.surface;
  const double width = slice ? fid.slice_width_m : surf.params().bottom_width_m;
  res.scale_to_full = slice ? surf.params().bottom_width_m / fid.slice_width_m : 1.0;
  res.feed_rate_kg_s = op.feed_kg_s / res.scale_to_full;

  // --- materials ------------------------------------------------------------
  dem::MaterialTable mats;
  dem::Material ore{"iron_ore", op.ore_density, op.ore_shear_pa * fid.stiffness_scale, op.ore_poisson, 0, 0, 0};
  dem::Material steel{"mild_steel", op.steel_density, op.steel_shear_pa * fid.stiffness_scale, op.steel_poisson,
                      op.alpha_m2_n, op.eps_c_j_kg, op.eps_d_j_kg};
  const int m_ore = mats.add(ore);
  const int m_steel = mats.add(steel);
  mats.set_pair(m_ore, m_ore, {op.e_pp, op.mu_pp, op.mur_pp});
  mats.set_pair(m_ore, m_steel, {op.e_pw, op.mu_pw, op.mur_pw});
  mats.set_pair(m_steel, m_steel, {0.5, 0.5, 0.0});
  mats.finalize();

  dem::SimParams sp;
  sp.gravity = {0, 0, -9.81};
  const double rmin = *std::min_element(op.radii_m.begin(), op.radii_m.end());
  const double t_r = dem::rayleigh_step(rmin, op.ore_density, ore.shear_modulus_pa, op.ore_poisson);
  sp.dt = case_time_step(op.scenario, fid);
  dem::check_time_step(sp.dt, t_r, false, "fidelity.dt_s");
  // Verlet skin for a fast stream.  The lists decide only which pairs and
  // triangles are tested (results do not depend on them, docs/dem.md), so
  // the skin is a speed setting: 0.3 r_max (1.2 mm) measured 1-6 % (S3)
  // and 2 % (S4) faster than 0.4 r_max, 0.6 / 0.8 r_max 7 / 25 % slower
  // (fast cases: the rebuilds saved do not pay for the longer lists;
  // docs/benchmarks.md).
  const double rmax = *std::max_element(op.radii_m.begin(), op.radii_m.end());
  sp.skin = fid.skin_m > 0 ? fid.skin_m : 0.3 * rmax;
  // The wall candidates' skin: 0.5-1x the pair skin measured alike, 2 / 3 /
  // 4x 9 / 23 / 46 % slower (more candidates to test each step).
  sp.wall_skin = fid.wall_skin_m > 0 ? fid.wall_skin_m : sp.skin;
  if (slice) {
    sp.periodic_axis = 1;
    sp.periodic_lo = -0.5 * width;
    sp.periodic_hi = 0.5 * width;
  }
  dem::System sys(mats, sp);
  sys.rng().seed(seed);
  sys.add_wall(dem::Wall("bottom", res.mesh, m_steel));
  if (res.warm_start)
    for (const auto& p : *warm->particles) {
      dem::ParticleInit pi;
      pi.position = {p.x[0], p.x[1], p.x[2]};
      pi.velocity = {p.v[0], p.v[1], p.v[2]};
      pi.omega = {p.w[0], p.w[1], p.w[2]};
      pi.radius = p.r;
      pi.material = m_ore;
      sys.add_particle(pi);
    }

  // --- factory, outlet sensor, sink -------------------------------------------
  const double th = op.first_contact_deg;
  const double s_hit = surf.s_at_angle(th);
  const design::Frame fh = surf.centreline(s_hit);
  const Vec3 p_hit = v3(fh.point), n_hit = v3(fh.n);
  const Vec3 v_in = Vec3{op.inlet_vx_m_s, 0, op.inlet_vz_m_s};
  Vec3 box_centre, box_along, across, u0;
  if (op.inlet == Inlet::ballistic) {
    const Vec3 along = dem::normalized(v_in);
    // Box centre: upstream of the contact point along the stream, far enough
    // that the box clears the wall (distance along the stream to the wall
    // from any point of the box >= 2 rmax).
    const double vn = std::abs(dem::dot(along, n_hit));
    const double half_depth = 0.5 * op.factory_depth_m;
    const double tan_term = std::sqrt(std::max(0.0, 1 - vn * vn)) / std::max(vn, 1e-3);
    const double clear = 2 * rmax + half_depth * tan_term + 0.5 * op.factory_height_m;
    // The thesis's inlet velocity is the stream's velocity where it reaches
    // the chute (S3: the 1.45 m drop from the belt), so the box sits on the
    // ballistic path that arrives at the contact point with it: a time tau =
    // clear / |v_in| upstream, the particles start with v_in - g tau.
    const double tau = clear / dem::norm(v_in);
    u0 = v_in - sp.gravity * tau;
    box_centre = p_hit + n_hit * rmax - v_in * tau + sp.gravity * (0.5 * tau * tau);
    box_along = dem::normalized(u0);
    across = dem::normalized(dem::cross(box_along, Vec3{0, 1, 0}));
  } else {
    // On the bottom: the box's length along the bottom ends at first
    // contact, its depth stands off the bottom; it is straight, so it is
    // lifted by the most the wall mesh (texture included) rises above its
    // centre's tangent plane under it (on a smooth arc the sagitta, L^2/8R)
    // plus a tenth of the smallest radius.
    const double s_c = s_hit - 0.5 * op.factory_height_m;
    if (s_c - 0.5 * op.factory_height_m < surf.s_min())
      throw bad_value("operating.factory_height_mm", op.factory_height_m * 1e3,
                      fmt::format("with inlet = on_bottom the box must lie on the bottom above first contact: "
                                  "{:.0f} mm of bottom there",
                                  (s_hit - surf.s_min()) * 1e3));
    const design::Frame fc = surf.centreline(s_c);
    box_along = v3(fc.t);
    across = v3(fc.n);
    double lift = 0;
    for (const auto& v : res.mesh.vertices) {
      const Vec3 d = Vec3{v[0], v[1], v[2]} - v3(fc.point);
      if (std::abs(dem::dot(d, box_along)) <= 0.5 * op.factory_height_m + rmax && std::abs(d[1]) <= 0.5 * width &&
          std::abs(dem::dot(d, across)) < 0.05)
        lift = std::max(lift, dem::dot(d, across));
    }
    const double rmin = *std::min_element(op.radii_m.begin(), op.radii_m.end());
    box_centre = v3(fc.point) + across * (lift + 0.1 * rmin + 0.5 * op.factory_depth_m);
    u0 = box_along * dem::norm(v_in);
  }
  Feeder feeder(op, box_centre, box_along, across, u0, width, res.feed_rate_kg_s, seed ^ 0x9e3779b97f4a7c15ULL);

  // Stream-speed probes at the start and end of the curved-sliding zone
  // (S3 zone 2): mass-weighted mean velocity along the bottom tangent of
  // the particles within 5 mm (along s) of the section, up to 0.15 m above.
  struct Probe {
    Vec3 p, t, n;
    double mv = 0, m = 0;
  };
  std::vector<Probe> probes;
  for (const auto& zs : surf.zones())
    if (zs.zone == design::Zone::curved)
      for (double sp_s : {zs.s_begin, zs.s_end}) {
        const design::Frame f = surf.centreline(sp_s);
        probes.push_back({v3(f.point), v3(f.t), v3(f.n)});
      }
  auto sample_probes = [&] {
    for (auto& pr : probes)
      for (size_t i = 0; i < sys.size(); ++i) {
        const Vec3 d = sys.position(i) - pr.p;
        const double h = dem::dot(d, pr.n);
        if (std::abs(dem::dot(d, pr.t)) < 0.005 && h > -0.01 && h < 0.15) {
          pr.mv += sys.mass(i) * dem::dot(sys.velocity(i), pr.t);
          pr.m += sys.mass(i);
        }
      }
  };
  const design::Frame fe = surf.centreline(surf.s_max());
  const Vec3 p_end = v3(fe.point), t_end = v3(fe.t);
  const int sensor = sys.add_plane_sensor(p_end, t_end);
  double zmin = 1e300;
  for (const auto& v : res.mesh.vertices) zmin = std::min(zmin, v[2]);

  // --- zone map for reporting: texture triangles take the zone of their s --------
  const auto& zn = design::zone_names();
  const size_t nt = res.mesh.num_triangles();
  std::vector<int> tri_zone(nt, 0);
  for (size_t t = 0; t < nt; ++t) {
    int z = res.mesh.zone.empty() ? 0 : res.mesh.zone[t];
    if (zn[static_cast<size_t>(z)] == "texture" && !res.mesh.surface_coords.empty())
      z = static_cast<int>(surf.zone_at(triangle_sw(res.mesh, t)[0], 0.0));
    tri_zone[t] = z;
  }

  // --- run ------------------------------------------------------------------
  const double chunk = 1e-3;  // feed / sink cadence
  const auto steps_per_chunk = std::max<std::int64_t>(1, std::llround(chunk / sp.dt));
  const double chunk_s = static_cast<double>(steps_per_chunk) * sp.dt;
  const int series_every = std::max(1, static_cast<int>(std::lround(fid.series_every_s / chunk_s)));
  std::vector<double> a0, c0, d0, in0, it0;  // per-triangle snapshot at window start
  double outlet0 = 0, fn_sum = 0, ft_sum = 0;
  ChuteCaseResult::Work work;  // sums over the window's chunk ends
  std::int64_t f_samples = 0;
  bool in_window = false;
  const dem::Wall& wall = sys.walls()[0];
  auto sum_all = [&](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s;
  };
  // Window: fixed, or from the steady-state test (see FidelitySettings).
  constexpr double kNever = 1e300;
  double win_b = fid.steady_auto ? kNever : fid.window_begin_s;
  double win_e = fid.steady_auto ? kNever : fid.window_end_s;
  const double t_cap = fid.steady_auto ? fid.sim_time_s : fid.window_end_s;
  auto t_stop = [&] { return (win_e < kNever ? win_e : t_cap) - 0.5 * chunk_s; };
  const auto check_every = std::max<std::int64_t>(1, std::llround(0.05 / chunk_s));
  SteadyDetector steady(fid.steady_span_s, fid.steady_tol);
  auto holdup = [&] {
    double m = 0;
    for (size_t i = 0; i < sys.size(); ++i) m += sys.mass(i);
    return m;
  };
  double holdup_sum = 0;
  std::int64_t holdup_n = 0;
  for (std::int64_t c = 0;; ++c) {
    if (sys.time() >= t_stop()) break;
    if (!feeder.feed(sys, sys.time() + chunk_s, m_ore)) ++res.feed_shortfalls;
    const double ps_before = static_cast<double>(sys.size());
    sys.run_steps(steps_per_chunk);
    res.particle_steps += ps_before * static_cast<double>(steps_per_chunk);
    res.steps += steps_per_chunk;
    res.max_particles = std::max(res.max_particles, sys.size());
    const double t = sys.time();
    // sink: past the outlet plane, or fallen below the chute
    std::vector<char> remove(sys.size(), 0);
    bool any = false;
    for (size_t i = 0; i < sys.size(); ++i) {
      const Vec3& x = sys.position(i);
      if (dem::dot(x - p_end, t_end) > 2 * rmax || x.z < zmin - 0.2) {
        remove[i] = 1;
        any = true;
      }
    }
    if (any) sys.remove_particles(remove);
    if (fid.steady_auto && !in_window && (c + 1) % check_every == 0) {
      const bool passed = steady.add(t, feeder.inserted(), sys.sensor_mass(sensor), holdup());
      if (passed || t >= fid.sim_time_s - fid.window_length_s - 0.5 * chunk_s) {
        res.steady = passed;  // not passed by the last chance: measured anyway, flagged
        win_b = t;
        win_e = t + fid.window_length_s;
      }
    }
    if (!in_window && t >= win_b - 1e-12) {
      in_window = true;
      res.window_begin_s = t;
      a0 = wall.wear.archard_m3;
      in0 = wall.wear.impulse_n_ns;
      it0 = wall.wear.impulse_t_ns;
      c0 = wall.wear.cutting_j;
      d0 = wall.wear.deformation_j;
      outlet0 = sys.sensor_mass(sensor);
    }
    if (in_window && t <= win_e + 1e-12) {
      fn_sum += sys.last_totals().fn;
      ft_sum += sys.last_totals().ft;
      work.particles += static_cast<double>(sys.size());
      work.pair_entries += static_cast<double>(sys.neighbor_count());
      work.pair_contacts += static_cast<double>(sys.last_totals().pair_contacts);
      work.wall_candidates += static_cast<double>(sys.wall_candidate_count());
      work.wall_contacts += static_cast<double>(sys.last_totals().wall_contacts);
      ++f_samples;
      if ((c + 1) % check_every == 0) {
        holdup_sum += holdup();
        ++holdup_n;
        sample_probes();
      }
    }
    if (in_window && t >= win_e - 0.5 * chunk_s && res.window_s == 0) {
      res.window_s = t - res.window_begin_s;
      res.outlet_rate_kg_s = (sys.sensor_mass(sensor) - outlet0) / res.window_s;
      res.tri_wear_m3.assign(nt, 0);
      res.tri_archard_m3.assign(nt, 0);
      res.tri_cutting_j.assign(nt, 0);
      res.tri_deformation_j.assign(nt, 0);
      std::map<int, ZoneTotals> zt;
      for (size_t k = 0; k < nt; ++k) {
        auto& z = zt[tri_zone[k]];
        z.name = zn[static_cast<size_t>(tri_zone[k])];
        const double da = wall.wear.archard_m3[k] - a0[k];
        const double dc = wall.wear.cutting_j[k] - c0[k];
        const double dd = wall.wear.deformation_j[k] - d0[k];
        const double mass = dc / op.eps_c_j_kg + dd / op.eps_d_j_kg;
        z.archard_m3 += da;
        z.cutting_j += dc;
        z.deformation_j += dd;
        z.impact_mass_kg += mass;
        z.area_m2 += wall.area(k);
        z.normal_force_n += wall.wear.impulse_n_ns[k] - in0[k];  // impulse; divided by the window below
        z.tangential_force_n += wall.wear.impulse_t_ns[k] - it0[k];
        res.archard_m3 += da;
        res.cutting_j += dc;
        res.deformation_j += dd;
        res.impact_mass_kg += mass;
        res.tri_wear_m3[k] = s3 ? da : mass / op.steel_density;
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
    if ((c + 1) % series_every == 0 || t >= t_stop()) {
      SeriesPoint sp_;
      sp_.t = t;
      sp_.archard_m3 = sum_all(wall.wear.archard_m3);
      sp_.cutting_j = sum_all(wall.wear.cutting_j);
      sp_.deformation_j = sum_all(wall.wear.deformation_j);
      sp_.outlet_kg = sys.sensor_mass(sensor);
      sp_.fn_n = sys.last_totals().fn;
      sp_.ft_n = sys.last_totals().ft;
      sp_.particles = sys.size();
      res.series.push_back(sp_);
    }
    if (progress) progress(t, win_e < kNever ? win_e : t_cap, sys.size());
  }
  if (holdup_n > 0) res.holdup_kg = holdup_sum / static_cast<double>(holdup_n);
  if (probes.size() == 2) {
    res.curved_speed_in_m_s = probes[0].m > 0 ? probes[0].mv / probes[0].m : 0.0;
    res.curved_speed_out_m_s = probes[1].m > 0 ? probes[1].mv / probes[1].m : 0.0;
  }
  if (f_samples > 0) {
    res.mean_fn_n = fn_sum / static_cast<double>(f_samples);
    res.mean_ft_n = ft_sum / static_cast<double>(f_samples);
    const double samples = static_cast<double>(f_samples);
    res.work = {work.particles / samples, work.pair_entries / samples, work.pair_contacts / samples,
                work.wall_candidates / samples, work.wall_contacts / samples};
  }
  // Liner's critical spot: wear depth rate binned along s (25 mm bins over
  // the bottom), so single small triangles do not dominate.
  if (!res.mesh.surface_coords.empty() && res.window_s > 0) {
    const double bin = 0.025;
    std::map<long, std::pair<double, double>> bins;  // volume, area
    for (size_t k = 0; k < nt; ++k) {
      auto& b = bins[static_cast<long>(std::floor(triangle_sw(res.mesh, k)[0] / bin))];
      b.first += res.tri_wear_m3[k];
      b.second += wall.area(k);
    }
    for (const auto& [key, b] : bins)
      if (b.second > 0) res.max_depth_rate_m_s = std::max(res.max_depth_rate_m_s, b.first / b.second / res.window_s);
  }
  res.feed_rate_kg_s = feeder.inserted() / sys.time();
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
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return res;
}

}  // namespace

}  // namespace bionicwear::studies
