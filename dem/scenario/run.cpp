// The scenario runner: events at fixed step numbers (so that a restarted
// run repeats an uninterrupted one exactly), outputs, checkpoints.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "dem/wear/wear.hpp"
#include "dem/core/binary_io.hpp"
#include "dem/io/particle_vtk.hpp"
#include "dem/engine/checkpoint.hpp"
#include "dem/engine/runner.hpp"
#include "dem/scenario/scenario.hpp"
#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/metadata.hpp"
#include "util/output_dir.hpp"
#include "util/progress.hpp"
#include "mesher/vtk_io.hpp"

namespace bionicwear::dem {
namespace {

constexpr uint64_t kRunMagic = 0x42575255'4e434b31ULL;  // "BWRUNCK1"

struct RunState {
  std::vector<std::vector<double>> rows;
  std::vector<std::pair<double, std::string>> particle_frames;
  std::map<std::string, std::vector<std::pair<double, std::string>>> wall_frames;
  std::vector<double> due;       // per factory: mass or count owed
  std::vector<double> pending;   // per factory: drawn radius not yet placed (0 = none)
  std::vector<int64_t> inserted; // per factory
  int64_t deleted = 0;
  double run_seconds = 0;        // wall time spent before a restart
  int64_t frame = 0;
};

using bin::check_count;
using bin::get;
using bin::get_str;
using bin::put;
using bin::put_str;

void put_frames(std::ostream& o, const std::vector<std::pair<double, std::string>>& f) {
  put<uint64_t>(o, f.size());
  for (const auto& [t, s] : f) { put(o, t); put_str(o, s); }
}
std::vector<std::pair<double, std::string>> get_frames(std::istream& in) {
  uint64_t n = 0;
  get(in, n);
  check_count(in, n, sizeof(double) + sizeof(uint64_t), "frame");
  std::vector<std::pair<double, std::string>> f(n);
  for (auto& [t, s] : f) { get(in, t); s = get_str(in); }
  return f;
}
template <typename T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put<uint64_t>(o, v.size());
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <typename T>
std::vector<T> get_vec(std::istream& in) {
  uint64_t n = 0;
  get(in, n);
  check_count(in, n, sizeof(T), "array");
  std::vector<T> v(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw InputError("checkpoint: truncated file");
  return v;
}

void save_state(std::ostream& o, const RunState& s) {
  put(o, kRunMagic);
  put<uint64_t>(o, s.rows.size());
  for (const auto& r : s.rows) put_vec(o, r);
  put_frames(o, s.particle_frames);
  put<uint64_t>(o, s.wall_frames.size());
  for (const auto& [k, f] : s.wall_frames) { put_str(o, k); put_frames(o, f); }
  put_vec(o, s.due);
  put_vec(o, s.pending);
  put_vec(o, s.inserted);
  put(o, s.deleted);
  put(o, s.run_seconds);
  put(o, s.frame);
}
void load_state(std::istream& in, RunState& s) {
  uint64_t magic = 0;
  get(in, magic);
  if (magic != kRunMagic) throw InputError("checkpoint: not a bionicwear simulate checkpoint");
  uint64_t n = 0;
  get(in, n);
  check_count(in, n, sizeof(uint64_t), "row");
  s.rows.resize(n);
  for (auto& r : s.rows) r = get_vec<double>(in);
  s.particle_frames = get_frames(in);
  get(in, n);
  check_count(in, n, 2 * sizeof(uint64_t), "wall-frame list");
  for (uint64_t k = 0; k < n; ++k) {
    const std::string key = get_str(in);
    s.wall_frames[key] = get_frames(in);
  }
  s.due = get_vec<double>(in);
  s.pending = get_vec<double>(in);
  s.inserted = get_vec<int64_t>(in);
  get(in, s.deleted);
  get(in, s.run_seconds);
  get(in, s.frame);
}

/// The (wall, zone) pairs of a system in order, named "wall/zone".
struct ZoneTable {
  struct Key {
    size_t wall;
    int zone;
  };
  std::vector<Key> keys;
  std::vector<std::string> names;
  explicit ZoneTable(const System& sys) {
    for (size_t w = 0; w < sys.walls().size(); ++w) {
      const auto zn = sys.walls()[w].zone_names();
      for (size_t z = 0; z < zn.size(); ++z) {
        keys.push_back({w, static_cast<int>(z)});
        names.push_back(sys.walls()[w].name() + "/" + zn[z]);
      }
    }
  }
};

struct ZoneSums {
  double archard = 0, ec = 0, ed = 0, imass = 0, ivol = 0, in = 0, it = 0, count = 0, area = 0;
};

std::vector<ZoneSums> zone_totals(const System& sys, const ZoneTable& zones) {
  std::vector<ZoneSums> zt(zones.keys.size());
  size_t base = 0;
  for (size_t w = 0; w < sys.walls().size(); ++w) {
    const Wall& W = sys.walls()[w];
    const Material& M = sys.materials()[W.material()];
    const size_t nz = W.zone_names().size();
    for (size_t t = 0; t < W.num_triangles(); ++t) {
      ZoneSums& z = zt[base + static_cast<size_t>(std::min<int>(W.zone(t), static_cast<int>(nz) - 1))];
      z.archard += W.wear.archard_m3[t];
      z.ec += W.wear.cutting_j[t];
      z.ed += W.wear.deformation_j[t];
      z.in += W.wear.impulse_n_ns[t];
      z.it += W.wear.impulse_t_ns[t];
      z.count += W.wear.contacts[t];
      z.area += W.area(t);
    }
    for (size_t z = 0; z < nz; ++z) {
      ZoneSums& q = zt[base + z];
      q.imass = ImpactEnergyWear::mass(q.ec, q.ed, M.eps_cutting_j_kg, M.eps_deformation_j_kg);
      q.ivol = q.imass / M.density_kg_m3;
    }
    base += nz;
  }
  return zt;
}

std::vector<std::string> series_header(const Scenario& sc, const ZoneTable& zones) {
  std::vector<std::string> header = {"time_s", "particles", "particle_mass_kg", "wall_normal_force_N",
                                     "wall_tangential_force_N", "wall_contacts", "pair_contacts"};
  for (const auto& s : sc.sensors) {
    header.push_back(s.name + "_mass_kg");
    header.push_back(s.name + "_count");
  }
  for (const auto& z : zones.names) {
    header.push_back(z + ":archard_m3");
    header.push_back(z + ":cutting_J");
    header.push_back(z + ":deformation_J");
    header.push_back(z + ":impact_mass_kg");
  }
  return header;
}

std::vector<double> series_row(const System& sys, size_t sensors, const ZoneTable& zones) {
  std::vector<double> r = {sys.time(), static_cast<double>(sys.size())};
  double mass = 0;
  for (size_t i = 0; i < sys.size(); ++i) mass += sys.mass(i);
  r.push_back(mass);
  r.push_back(sys.last_totals().fn);
  r.push_back(sys.last_totals().ft);
  r.push_back(static_cast<double>(sys.last_totals().wall_contacts));
  r.push_back(static_cast<double>(sys.last_totals().pair_contacts));
  for (size_t k = 0; k < sensors; ++k) {
    r.push_back(sys.sensor_mass(static_cast<int>(k)));
    r.push_back(static_cast<double>(sys.sensor_count(static_cast<int>(k))));
  }
  for (const auto& z : zone_totals(sys, zones)) {
    r.push_back(z.archard);
    r.push_back(z.ec);
    r.push_back(z.ed);
    r.push_back(z.imass);
  }
  return r;
}

std::vector<mesher::CellField> wall_fields(const System& sys, const Wall& W) {
  const Material& M = sys.materials()[W.material()];
  std::vector<double> depth(W.num_triangles()), im(W.num_triangles()), iv(W.num_triangles());
  for (size_t t = 0; t < W.num_triangles(); ++t) {
    depth[t] = W.area(t) > 0 ? W.wear.archard_m3[t] / W.area(t) : 0;
    im[t] = ImpactEnergyWear::mass(W.wear.cutting_j[t], W.wear.deformation_j[t], M.eps_cutting_j_kg, M.eps_deformation_j_kg);
    iv[t] = im[t] / M.density_kg_m3;
  }
  return std::vector<mesher::CellField>{{"archard_m3", W.wear.archard_m3},   {"archard_depth_m", depth},
                                        {"cutting_J", W.wear.cutting_j},      {"deformation_J", W.wear.deformation_j},
                                        {"impact_mass_kg", im},              {"impact_volume_m3", iv},
                                        {"impulse_normal_Ns", W.wear.impulse_n_ns},
                                        {"impulse_tangential_Ns", W.wear.impulse_t_ns},
                                        {"contacts", W.wear.contacts}};
}

mesher::WallMesh lab_mesh(const Wall& W) {
  mesher::WallMesh m = W.mesh();
  for (auto& v : m.vertices) {
    const Vec3 p = W.to_lab({v[0], v[1], v[2]});
    v = {p.x, p.y, p.z};
  }
  return m;
}

/// A scenario's System, factories, sinks and sensors, built by the runner.
SystemSetup system_setup(const Scenario& sc) {
  SystemSetup s{sc.materials, sc.params, sc.seed, sc.walls, 0, sc.particles, {}};
  for (const auto& k : sc.sensors) s.sensors.push_back({k.name, k.point, k.normal});
  return s;
}

void add_scenario_factories(Runner& run, const Scenario& sc) {
  for (const FactorySpec& F : sc.factories) {
    FactorySetup f;
    f.rules = InsertionRules::scenario_box();
    f.box.lo = F.box_min;
    f.box.hi = F.box_max;
    f.material = F.material;
    f.velocity = F.velocity;
    f.body_force = F.body_force;
    f.mass_rate = F.mass_rate;
    f.count_rate = F.count_rate;
    f.radii = F.radii;
    f.mass_fractions = F.mass_fractions;
    run.add_factory(std::move(f), {FeedSchedule::When::cadence, F.every_steps, F.start, F.stop});
  }
  std::vector<SinkRule> sinks;
  for (const SinkSpec& K : sc.sinks) {
    SinkRule r;
    r.kind = K.delete_outside ? SinkRule::Kind::outside_box : SinkRule::Kind::inside_box;
    r.lo = K.box_min;
    r.hi = K.box_max;
    sinks.push_back(r);
  }
  run.set_sinks(std::move(sinks), sc.sink_every);
}

/// Step counts of a run: its total, where it stops (--stop-at), the
/// checkpoint cadence.  The options are checked before anything is read,
/// built or written.
struct StepPlan {
  int64_t total = 0, stop = 0, checkpoint_every = 0;
};

StepPlan step_plan(const Scenario& sc, const RunOptions& opt) {
  const double dt = sc.params.dt;
  StepPlan p;
  // duration / dt lies in [0.5, kMaxSteps] (load_scenario checked it)
  p.total = static_cast<int64_t>(std::llround(sc.duration / dt));
  if (p.total < 1) throw bad_value("simulation.duration", sc.duration, fmt::format("gives 0 steps of dt = {} s", dt));
  if (opt.stop_at)
    require(std::isfinite(*opt.stop_at) && *opt.stop_at >= dt, "--stop-at", *opt.stop_at,
            fmt::format("must be a finite simulated time of at least one step dt = {:.4g} s", dt));
  require(std::isfinite(opt.checkpoint_every) && opt.checkpoint_every >= 0, "--checkpoint-every",
          opt.checkpoint_every, "must be a finite number >= 0 (simulated seconds; 0 = no checkpoints)");
  if (opt.checkpoint_every > 0)
    require(opt.checkpoint_every >= dt, "--checkpoint-every", opt.checkpoint_every,
            fmt::format("must be 0 (none) or at least one step dt = {:.4g} s", dt));
  p.stop = opt.stop_at && *opt.stop_at < sc.duration
               ? std::min(p.total, static_cast<int64_t>(std::llround(*opt.stop_at / dt)))
               : p.total;
  p.checkpoint_every = opt.checkpoint_every <= 0             ? 0
                       : opt.checkpoint_every >= sc.duration ? p.total + 1  // never before the end
                                                             : std::max<int64_t>(1, std::llround(opt.checkpoint_every / dt));
  return p;
}

uint64_t hash64(const Scenario& sc) { return std::stoull(scenario_hash(sc), nullptr, 16); }

/// One `simulate` run: the runner, what the run records, its outputs.
class ScenarioRun {
 public:
  ScenarioRun(const Scenario& sc, const RunOptions& opt)
      : sc_(sc), opt_(opt), out_(opt.out_dir), plan_(step_plan(sc, opt)), run_(system_setup(sc)),
        zones_(run_.system()) {
    add_scenario_factories(run_, sc);
    if (!opt.restart_dir.empty()) restore();
    header_ = series_header(sc, zones_);
    for (const auto& r : st_.rows)
      if (r.size() != header_.size())
        throw bad_value("--restart", (opt.restart_dir / "checkpoint.bin").string(),
                        fmt::format("checkpoint: a time-series row has {} columns, the scenario {}", r.size(),
                                    header_.size()));
  }

  nlohmann::json run();

 private:
  void restore();
  void record_row() { st_.rows.push_back(series_row(run_.system(), sc_.sensors.size(), zones_)); }
  void write_frame();
  void write_checkpoint(double elapsed);
  int64_t next_chunk(const System& sys) const;
  void after_chunk();
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  void check_something_ran() const;
  void write_timeseries() const;
  nlohmann::json write_zones() const;
  nlohmann::json throughput() const;
  nlohmann::json summary(const nlohmann::json& zones, const nlohmann::json& thr, double elapsed) const;

  const Scenario& sc_;
  const RunOptions& opt_;
  const std::filesystem::path out_;
  const StepPlan plan_;
  Runner run_;
  ZoneTable zones_;
  RunState st_;
  int64_t deleted_before_ = 0;  // by a run before the restart
  std::vector<std::string> header_;
  std::chrono::steady_clock::time_point t0_;
};

void ScenarioRun::restore() {
  // header, CRCs and scenario hash first; then every count is bounded
  const std::filesystem::path ck = opt_.restart_dir / "checkpoint.bin";
  const std::string payload = read_checkpoint_file(ck, hash64(sc_), sc_.file.string());
  std::istringstream in(payload, std::ios::binary);
  try {
    load_state(in, st_);
    if (st_.due.size() != sc_.factories.size() || st_.pending.size() != sc_.factories.size() ||
        st_.inserted.size() != sc_.factories.size())
      throw InputError(fmt::format("checkpoint: has {} factories, scenario {}", st_.due.size(), sc_.factories.size()));
    run_.system().load(in);
    if (in.peek() != std::char_traits<char>::eof()) throw InputError("checkpoint: bytes after the end of the state");
  } catch (const InputError& e) {
    throw bad_value("--restart", ck.string(), e.what());
  }
  for (size_t k = 0; k < run_.factory_count(); ++k) {
    FactoryState& f = run_.factory(k).state();
    f.due = st_.due[k];
    f.pending = st_.pending[k];
    f.inserted = st_.inserted[k];
  }
  deleted_before_ = st_.deleted;
}

void ScenarioRun::write_frame() {
  const System& sys = run_.system();
  const std::string pf = fmt::format("particles_{:06d}.vtp", st_.frame);
  write_particles_vtp(out_ / "vtk" / pf, sys);
  st_.particle_frames.emplace_back(sys.time(), "vtk/" + pf);
  for (const Wall& W : sys.walls()) {
    const std::string wf = fmt::format("wall_{}_{:06d}.vtp", W.name(), st_.frame);
    mesher::write_vtp(out_ / "vtk" / wf, lab_mesh(W), wall_fields(sys, W));
    st_.wall_frames[W.name()].emplace_back(sys.time(), "vtk/" + wf);
  }
  ++st_.frame;
}

void ScenarioRun::write_checkpoint(double elapsed) {
  RunState s2 = st_;
  s2.run_seconds += elapsed;
  s2.due.clear();
  s2.pending.clear();
  s2.inserted.clear();
  for (size_t k = 0; k < run_.factory_count(); ++k) {
    const FactoryState& f = run_.factory(k).state();
    s2.due.push_back(f.due);
    s2.pending.push_back(f.pending);
    s2.inserted.push_back(f.inserted);
  }
  s2.deleted = deleted_before_ + run_.counters().removed;
  std::ostringstream body(std::ios::binary);
  save_state(body, s2);
  run_.system().save(body);
  write_checkpoint_file(out_ / "checkpoint.bin", body.str(), hash64(sc_));
}

int64_t ScenarioRun::next_chunk(const System& sys) const {
  const int64_t s = sys.step_count();
  if (s >= plan_.stop) return 0;
  if (s == 0) return 1;  // the factories feed before the first step, then one step
  auto next_multiple = [s](int64_t every) { return every > 0 ? (s / every + 1) * every : INT64_MAX; };
  int64_t next = plan_.stop;
  next = std::min(next, next_multiple(sc_.output_every));
  next = std::min(next, next_multiple(sc_.vtk_every));
  next = std::min(next, next_multiple(sc_.sink_every));
  next = std::min(next, next_multiple(plan_.checkpoint_every));
  for (const auto& F : sc_.factories) next = std::min(next, next_multiple(F.every_steps));
  return std::max<int64_t>(1, next - s);
}

void ScenarioRun::after_chunk() {
  const int64_t k = run_.system().step_count();
  if (k % sc_.output_every == 0 || k == plan_.total) record_row();
  if (sc_.vtk_every > 0 && (k % sc_.vtk_every == 0)) write_frame();
  if (plan_.checkpoint_every > 0 && k % plan_.checkpoint_every == 0 && k < plan_.total) write_checkpoint(elapsed());
}

void ScenarioRun::check_something_ran() const {
  // No empty success: a run that simulated nothing, or whose factories
  // placed no particle at all (and no [[particles]] were given), failed.
  const System& sys = run_.system();
  if (!(sys.time() > 0) || sys.step_count() == 0)
    throw SimulationError(fmt::format("simulated {} s in {} steps: nothing was simulated", sys.time(), sys.step_count()));
  bool none = true;
  for (size_t k = 0; k < run_.factory_count(); ++k) none &= run_.factory(k).state().inserted == 0;
  if (!sc_.factories.empty() && sc_.particles.empty() && none)
    throw SimulationError(fmt::format("no factory placed a particle in {} s: the rates deliver less than one "
                                      "particle in their windows, or every insertion overlapped; nothing to report",
                                      sys.time()));
}

void ScenarioRun::write_timeseries() const {
  std::string csv;
  for (size_t c = 0; c < header_.size(); ++c) csv += (c ? "," : "") + header_[c];
  csv += "\n";
  for (const auto& r : st_.rows) {
    for (size_t c = 0; c < r.size(); ++c) csv += fmt::format("{}{:.10g}", c ? "," : "", r[c]);
    csv += "\n";
  }
  write_file_atomic(out_ / "timeseries.csv", csv);
}

nlohmann::json ScenarioRun::write_zones() const {
  const System& sys = run_.system();
  const auto zt = zone_totals(sys, zones_);
  nlohmann::json zj = nlohmann::json::object();
  std::string csv = "zone,area_m2,archard_m3,cutting_J,deformation_J,impact_mass_kg,impact_volume_m3,impulse_normal_Ns,impulse_tangential_Ns,contacts\n";
  for (size_t z = 0; z < zt.size(); ++z) {
    const auto& q = zt[z];
    const std::string& name = zones_.names[z];
    csv += fmt::format("{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", name, q.area,
                       q.archard, q.ec, q.ed, q.imass, q.ivol, q.in, q.it, q.count);
    zj[name] = {{"area_m2", q.area},
                {"archard_m3", q.archard},
                {"archard_rate_m3_s", q.archard / sys.time()},
                {"cutting_energy_J", q.ec},
                {"deformation_energy_J", q.ed},
                {"impact_mass_kg", q.imass},
                {"impact_volume_m3", q.ivol},
                {"impulse_normal_Ns", q.in},
                {"impulse_tangential_Ns", q.it},
                {"contacts", q.count}};
  }
  write_file_atomic(out_ / "zones.csv", csv);
  return zj;
}

nlohmann::json ScenarioRun::throughput() const {
  const System& sys = run_.system();
  nlohmann::json thr = nlohmann::json::object();
  for (size_t k = 0; k < sc_.sensors.size(); ++k) {
    const double m = sys.sensor_mass(static_cast<int>(k));
    // steady rate over the second half of the run from the time series
    double rate_half = 0;
    const size_t col = 7 + 2 * k;
    if (st_.rows.size() >= 3) {
      const auto& a = st_.rows[st_.rows.size() / 2];
      const auto& b = st_.rows.back();
      if (b[0] > a[0]) rate_half = (b[col] - a[col]) / (b[0] - a[0]);
    }
    thr[sc_.sensors[k].name] = {{"mass_kg", m},
                                {"count", sys.sensor_count(static_cast<int>(k))},
                                {"mean_rate_kg_s", m / sys.time()},
                                {"rate_second_half_kg_s", rate_half}};
  }
  return thr;
}

nlohmann::json ScenarioRun::summary(const nlohmann::json& zj, const nlohmann::json& thr, double elapsed) const {
  const System& sys = run_.system();
  double inserted = 0;
  for (size_t k = 0; k < run_.factory_count(); ++k) inserted += static_cast<double>(run_.factory(k).state().inserted);
  for (size_t k = 0; k < sc_.factories.size(); ++k) {
    const FactorySpec& F = sc_.factories[k];
    const FactoryState& s = run_.factory(k).state();
    const double asked = s.due + static_cast<double>(s.inserted);
    if (F.count_rate > 0 && s.due >= 1 && s.due > 0.01 * asked)
      fmt::print(stderr, "warning: factories[{}] ({}): {:.0f} of the particles asked (count_rate) were not placed (the box was full: every insertion attempt overlapped)\n",
                 k, F.name, s.due);
  }
  const double psteps = run_.counters().particle_steps;
  return {{"scenario", sc_.file.string()},
          {"simulated_time_s", sys.time()},
          {"steps", sys.step_count()},
          {"dt_s", sc_.params.dt},
          {"particles_final", sys.size()},
          {"particles_inserted", inserted},
          {"particles_deleted", deleted_before_ + run_.counters().removed},
          {"zones", zj},
          {"throughput", thr},
          {"run_time_s", st_.run_seconds + elapsed},
          {"particle_steps_per_s", elapsed > 0 ? psteps / elapsed : 0.0},
          {"threads", omp_get_max_threads()},
          {"seed", sc_.seed},
          {"version", version_string()},
          {"restarted", !opt_.restart_dir.empty()},
          {"config", sc_.resolved},
          {"metadata", run_metadata()},
          {"notes", "impact_mass_kg = E_c/eps_c + E_d/eps_d (the thesis calls it m^3; it is a mass); "
                    "impact_volume_m3 = mass / wall density"}};
}

nlohmann::json ScenarioRun::run() {
  // Only now, with every input checked, is the output folder claimed.
  std::optional<OutputDir> claimed;
  if (opt_.claim) claimed.emplace(out_, *opt_.claim);
  std::filesystem::create_directories(out_);
  std::filesystem::create_directories(out_ / "vtk");
  const System& sys = run_.system();
  if (sys.step_count() == 0) {
    record_row();
    if (sc_.vtk_every > 0) write_frame();
  }
  std::optional<Progress> prog;
  if (opt_.progress) prog.emplace("simulate", sc_.duration, false);
  t0_ = std::chrono::steady_clock::now();
  LoopHooks hooks;
  hooks.next_chunk = [this](const System& s) { return next_chunk(s); };
  hooks.after_chunk = [this](Runner&) { after_chunk(); };
  if (prog)
    hooks.progress = [&](const Runner& r) {
      const double e = elapsed();
      prog->update(r.system().time(), fmt::format("{} particles, {:.3g} p-steps/s", r.system().size(),
                                                  e > 0 ? r.counters().particle_steps / e : 0.0));
    };
  run_.run(hooks);
  const double e = elapsed();
  if (sys.step_count() < plan_.total) {
    // stopped early on request (--stop-at): leave a checkpoint to restart from
    write_checkpoint(e);
    if (prog) prog->finish("stopped");
    return {{"stopped_at_s", sys.time()}, {"checkpoint", (out_ / "checkpoint.bin").string()}};
  }
  if (prog) prog->finish();
  check_something_ran();
  if (sc_.vtk_every > 0 && (st_.particle_frames.empty() || st_.particle_frames.back().first < sys.time())) write_frame();
  write_timeseries();
  const nlohmann::json zj = write_zones();
  if (sc_.vtk_every > 0) {
    write_pvd(out_ / "particles.pvd", st_.particle_frames);
    for (const auto& [name, frames] : st_.wall_frames) write_pvd(out_ / fmt::format("wall_{}.pvd", name), frames);
  }
  for (const Wall& W : sys.walls())
    mesher::write_vtp(out_ / fmt::format("wall_{}_final.vtp", W.name()), lab_mesh(W), wall_fields(sys, W));
  const nlohmann::json summary_json = summary(zj, throughput(), e);
  write_file_atomic(out_ / "summary.json", summary_json.dump(2));
  std::error_code ec;
  std::filesystem::remove(out_ / "checkpoint.bin", ec);
  return summary_json;
}

}  // namespace

std::string scenario_hash(const Scenario& sc) { return short_hash(sc.resolved.dump()); }

nlohmann::json run_scenario(const Scenario& sc, const RunOptions& opt) {
  if (sc.threads > 0) omp_set_num_threads(sc.threads);
  ScenarioRun run(sc, opt);
  return run.run();
}

}  // namespace bionicwear::dem
