#include "studies/study.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>
#include <numeric>
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/gnuplot.hpp"
#include "util/metadata.hpp"
#include "util/progress.hpp"
#include "mesher/mesh_metrics.hpp"
#include "mesher/mesher.hpp"
#include "mesher/stl_io.hpp"
#include "mesher/vtk_io.hpp"
#include "analytic/chute_flow.hpp"
#include "analytic/contact_models.hpp"
#include "analytic/impact_chute.hpp"
#include "optimize/evaluator.hpp"
#include "studies/operating.hpp"

namespace bionicwear::studies {
namespace fs = std::filesystem;
using opt::KeyChecker;

std::optional<double> thesis_reduction_percent(const std::string& n) {
  static const std::map<std::string, double> table = {
      {"abrasive_g2", 30.7},    {"abrasive_a0_g1", 43.0}, {"abrasive_b0_g4", 63.0}, {"abrasive_c0_g1", 37.0},
      {"abrasive_d0_g1", 38.0}, {"erosive_g2", 22.0},     {"erosive_h0_g3", 24.0},  {"erosive_h0_g4", 24.0},
      {"erosive_i0_g1", 24.0},  {"erosive_j0_g4", 26.0},
  };
  auto it = table.find(n);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

namespace {

double texture_period(const design::DesignParams& d) {
  using design::TextureModel;
  if (d.texture.model == TextureModel::abrasive) return d.texture.abrasive.d0_m;
  if (d.texture.model == TextureModel::erosive) return d.texture.erosive.f0_m;
  return 0;
}

/// Reads a study's design file and checks it before any case starts: its
/// chute is the scenario's kind and it satisfies its design rules (the
/// texture lays out), so a study never runs the smooth case for minutes
/// and then fails on the bionic one.
StudyDesign read_design(const fs::path& base, const std::string& rel, const std::string& key, Scenario scenario) {
  StudyDesign d;
  d.path = fs::path(rel).is_absolute() ? fs::path(rel) : base / rel;
  if (!fs::exists(d.path)) throw bad_value(key, "'" + rel + "'", "design file not found (" + d.path.string() + ")");
  if (!fs::is_regular_file(d.path)) throw bad_value(key, "'" + rel + "'", "is not a file (" + d.path.string() + ")");
  d.params = design::load_design_params(d.path);
  d.name = d.params.name.empty() ? d.path.stem().string() : d.params.name;
  const design::ChuteKind want =
      scenario == Scenario::s3_loading ? design::ChuteKind::loading : design::ChuteKind::impact;
  if (d.params.chute.kind != want)
    throw bad_value(key, "'" + rel + "'",
                    fmt::format("its chute.kind is {}; scenario {} needs a {} chute", design::to_string(d.params.chute.kind),
                                to_string(scenario), design::to_string(want)));
  try {
    (void)design::build_design(d.params);
  } catch (const InputError& e) {
    throw InputError(fmt::format("{} = '{}': {}", key, rel, e.what()));
  }
  return d;
}


struct Stats {
  double mean = 0, se = std::nan("");  ///< mean and its standard error (NaN for one sample)
  int n = 0;
};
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
std::string pm(double mean, double se, const char* f = "{:.3g}") {
  if (!std::isfinite(mean)) return "–";
  std::string s = fmt::format(fmt::runtime(f), mean);
  if (std::isfinite(se)) s += " ± " + fmt::format(fmt::runtime(f), se);
  return s;
}

/// The study's objective value for one case: S3 Archard volume, S4 impact
/// wear volume (mass / rho_steel), both over the window, scaled to the full
/// chute width.
double wear_volume(const StudySpec& s, const ChuteCaseResult& r, double lambda = 0) {
  if (s.scenario == Scenario::s3_loading) return r.archard_m3 * r.scale_to_full;
  double mass = r.impact_mass_kg;
  if (lambda > 0) mass = (r.cutting_j / (lambda * s.op.eps_d_j_kg) + r.deformation_j / s.op.eps_d_j_kg);
  return mass / s.op.steel_density * r.scale_to_full;
}

struct CaseRun {
  std::string design;
  Fidelity level;
  std::uint64_t seed;
  ChuteCaseResult result;
  fs::path dir;
};

std::string series_csv(const ChuteCaseResult& r) {
  std::string s = "t_s,archard_m3,cutting_J,deformation_J,outlet_kg,normal_force_N,tangential_force_N,particles\n";
  for (const auto& p : r.series)
    s += fmt::format("{:.6g},{:.10g},{:.10g},{:.10g},{:.10g},{:.6g},{:.6g},{}\n", p.t, p.archard_m3, p.cutting_j,
                     p.deformation_j, p.outlet_kg, p.fn_n, p.ft_n, p.particles);
  return s;
}

std::string wear_map_csv(const ChuteCaseResult& r) {
  std::string s = "s_m,w_m,wear_depth_m,triangle_area_m2\n";
  const auto& m = r.mesh;
  if (m.surface_coords.empty()) return s;
  for (size_t t = 0; t < m.num_triangles(); ++t) {
    const auto sw = triangle_sw(m, t);
    const double area = mesher::triangle_area(m, t);
    s += fmt::format("{:.6g},{:.6g},{:.6g},{:.6g}\n", sw[0], sw[1], area > 0 ? r.tri_wear_m3[t] / area : 0.0, area);
  }
  return s;
}

nlohmann::json case_config(const StudySpec& s, const design::DesignParams& d, const FidelitySettings& f,
                           std::uint64_t seed) {
  return {{"design", design::design_to_toml(d)},
          {"scenario", to_string(s.scenario)},
          {"fidelity", fidelity_to_json(f)},
          {"operating", s.resolved.value("operating", nlohmann::json::object())},
          {"seed", seed},
          {"version", model_version()}};
}

}  // namespace

FidelitySettings resolve_fidelity(const StudySpec& s, Fidelity level, const design::DesignParams& d) {
  double period = texture_period(d);
  if (period <= 0 && !s.designs.empty()) period = texture_period(s.designs.front().params);
  auto it = s.fidelity_overrides.find(level);
  if (it != s.fidelity_overrides.end()) return it->second.for_design(period);
  return default_fidelity(s.scenario, level, period);
}

StudySpec study_from_toml_text(const std::string& text, const fs::path& base, const std::string& source,
                               const std::optional<Fidelity>& fidelity_override,
                               const std::vector<std::string>& extra_sections) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}: TOML parse error at line {}: {}", source, e.source().begin.line,
                                 e.description()));
  }
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    const bool extra = std::find(extra_sections.begin(), extra_sections.end(), key) != extra_sections.end();
    if (key != "study" && key != "operating" && key != "fidelity" && !extra) {
      std::string known = "study, operating, fidelity";
      for (const auto& e : extra_sections) known += ", " + e;
      throw bad_value(std::string(key), opt::toml_text(&v), "unknown section (known: " + known + ")");
    }
  }
  StudySpec s;
  KeyChecker st(root["study"].as_table(), "study");
  s.name = st.string("name", fs::path(source).stem().string());
  s.scenario = scenario_from_string("study.scenario", st.string("scenario", "s3"));
  const std::string kind = st.string("kind", "compare");
  if (kind == "compare") s.kind = StudyKind::compare;
  else if (kind == "sensitivity") s.kind = StudyKind::sensitivity;
  else if (kind == "validation") s.kind = StudyKind::validation;
  else throw bad_value("study.kind", "'" + kind + "'", "one of compare, sensitivity, validation");
  s.op = s.scenario == Scenario::s3_loading ? s3_operating_point() : s4_operating_point();
  const std::string smooth = st.string("smooth", "");
  if (smooth.empty()) throw InputError("study.smooth: missing (the smooth reference design file)");
  s.smooth = read_design(base, smooth, "study.smooth", s.scenario);
  if (const toml::node* n = st.get("designs")) {
    const toml::array* a = n->as_array();
    if (!a) throw bad_value("study.designs", opt::toml_text(n), "must be an array of design file paths");
    for (size_t i = 0; i < a->size(); ++i) {
      auto p = (*a)[i].value<std::string>();
      if (!p) throw bad_value(fmt::format("study.designs[{}]", i), opt::toml_text(&(*a)[i]), "must be a path string");
      s.designs.push_back(read_design(base, *p, fmt::format("study.designs[{}]", i), s.scenario));
    }
  }
  if (s.designs.empty()) throw InputError("study.designs: missing or empty (at least one bionic design file)");
  std::vector<double> seeds = st.numbers("seeds", {1});
  s.seeds.clear();
  for (double v : seeds) {
    require(v >= 0 && v == std::floor(v), "study.seeds", v, "seeds are non-negative integers");
    s.seeds.push_back(static_cast<std::uint64_t>(v));
  }
  if (s.seeds.empty()) throw InputError("study.seeds: empty (at least one seed)");
  // The file's level is read (and checked) even when the command line overrides it.
  const Fidelity file_level = fidelity_from_string("study.fidelity", st.string("fidelity", "fast"));
  s.fidelity = fidelity_override ? *fidelity_override : file_level;
  if (const toml::node* n = st.get("fidelities")) {
    const toml::array* a = n->as_array();
    if (!a) throw bad_value("study.fidelities", opt::toml_text(n), "must be an array such as [\"fast\", \"slice\"]");
    for (auto& e : *a) s.fidelities.push_back(fidelity_from_string("study.fidelities", e.value_or(std::string())));
  }
  if (s.kind == StudyKind::validation && s.fidelities.size() < 2)
    throw bad_value("study.fidelities", s.fidelities.size(), "validation needs at least two levels");
  s.parameter = st.string("parameter", "");
  if (!s.parameter.empty()) design::get_parameter(s.smooth.params, s.parameter);  // validates the name
  s.liner_thickness_m = st.number("liner_thickness_mm", 20.0) * 1e-3;
  require(s.liner_thickness_m > 0, "study.liner_thickness_mm", s.liner_thickness_m * 1e3, "must be > 0");
  s.lambdas = st.numbers("lambda", {});
  for (double l : s.lambdas) require(l > 0, "study.lambda", l, "eps_c/eps_d must be > 0");
  s.write_stl = st.boolean("write_stl", true);
  s.write_vtk = st.boolean("write_vtk", true);
  st.finish();

  OperatingPoint& op = s.op;
  KeyChecker ok(root["operating"].as_table(), "operating");
  read_operating_point(ok, s.scenario, op);
  ok.finish();

  if (const toml::table* ft = root["fidelity"].as_table()) {
    for (auto&& [k, node] : *ft) {
      const std::string level(k.str());
      const Fidelity f = fidelity_from_string("fidelity." + level, level);
      KeyChecker fk(node.as_table(), "fidelity." + level);
      FidelitySpec spec = read_fidelity(fk, s.scenario, f);
      fk.finish();
      s.fidelity_overrides[f] = spec;
    }
  }

  // Resolved configuration for provenance.
  nlohmann::json designs = nlohmann::json::array();
  for (const auto& d : s.designs) designs.push_back({{"name", d.name}, {"path", d.path.string()}});
  s.resolved = {{"name", s.name},
                {"kind", kind},
                {"scenario", to_string(s.scenario)},
                {"smooth", {{"name", s.smooth.name}, {"path", s.smooth.path.string()}}},
                {"designs", designs},
                {"seeds", s.seeds},
                {"fidelity", to_string(s.fidelity)},
                {"parameter", s.parameter},
                {"liner_thickness_m", s.liner_thickness_m},
                {"lambda", s.lambdas},
                {"operating", operating_point_to_json(op)}};
  return s;
}

StudySpec load_study(const fs::path& path, const std::optional<Fidelity>& fidelity_override) {
  if (fs::is_directory(path)) throw bad_value("study", "'" + path.string() + "'", "is a folder, not a study file");
  std::ifstream in(path);
  if (!in) throw bad_value("study", "'" + path.string() + "'", "file not found or unreadable");
  std::stringstream ss;
  ss << in.rdbuf();
  return study_from_toml_text(ss.str(), path.parent_path(), path.string(), fidelity_override);
}

int study_jobs(int requested, int cases) {
  require(requested >= 0, "--jobs", requested, "must be >= 0 (0: one case per core)");
  int j = requested;
  if (j == 0) j = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, std::min(j, cases));
}

namespace {

/// Cases side by side share the OpenMP threads: `busy` counts the workers
/// still running a case, and a case takes total / busy threads once the
/// others are done (the DEM is bitwise independent of the thread count, so
/// this changes the wall time only).
struct ThreadShare {
  const std::atomic<int>* busy = nullptr;
  int total = 1;
};

/// Runs (or reads back) one case.
CaseRun run_case(const StudySpec& s, const StudyDesign& d, Fidelity level, std::uint64_t seed, const fs::path& out,
                 const StudyOptions& opts, int index, int total, bool show_bar, ThreadShare share = {}) {
  CaseRun cr;
  cr.design = d.name;
  cr.level = level;
  cr.seed = seed;
  cr.dir = out / "cases" / fmt::format("{}_{}_seed{}", d.name, to_string(level), seed);
  const FidelitySettings f = resolve_fidelity(s, level, d.params);
  const nlohmann::json cfg = case_config(s, d.params, f, seed);
  const fs::path rj = cr.dir / "result.json";
  // The per-triangle data and series are needed for plots: rerun unless
  // everything is on disk.  (Read-back keeps the scalar results only.)
  if (fs::exists(rj)) {
    std::ifstream in(rj);
    nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_discarded() && j.value("config", nlohmann::json()) == cfg) {
      cr.result = ChuteCaseResult::from_json(j["result"]);
      if (!opts.quiet) fmt::print(stderr, "[{}/{}] {} {} seed {}: read back from {}\n", index, total, d.name,
                                  to_string(level), seed, rj.string());
      return cr;
    }
  }
  // Cases running side by side log a line when they start and when they
  // end; one case at a time gets the progress line (on a TTY).
  std::optional<Progress> bar;
  if (show_bar)
    bar.emplace(fmt::format("[{}/{}] {} {} seed {}", index, total, d.name, to_string(level), seed), f.sim_time_s,
                opts.progress);
  const bool in_log = !opts.quiet && !(bar && bar->enabled());  // a log file, or cases side by side
  if (in_log) fmt::print(stderr, "[{}/{}] {} {} seed {}: started\n", index, total, d.name, to_string(level), seed);
  // In a log, a line every log_every_s wall seconds says how far the case is.
  const bool log_lines = in_log && opts.log_every_s > 0;
  const auto started = std::chrono::steady_clock::now();
  auto last_line = started;
  int threads = omp_get_max_threads();
  cr.result = run_chute_case(
      d.params, s.op, f, seed,
      [&](double t, double end, size_t n) {
        if (share.busy) {
          const int want = std::max(1, share.total / std::max(1, share.busy->load()));
          if (want > threads) {
            omp_set_num_threads(want);
            threads = want;
            if (in_log)
              fmt::print(stderr, "[{}/{}] {} {} seed {}: the other cases are done, now on {} threads (at t = {:.3f} s)\n",
                         index, total, d.name, to_string(level), seed, threads, t);
          }
        }
        if (bar) bar->update(t, fmt::format("t={:.3f}s {} particles", t, n));
        if (!log_lines) return;
        const auto now = std::chrono::steady_clock::now();
        if (std::chrono::duration<double>(now - last_line).count() < opts.log_every_s) return;
        last_line = now;
        const std::string target = f.steady_auto && end >= f.sim_time_s
                                       ? fmt::format("no steady state yet, at most {:.2f} s", f.sim_time_s)
                                       : fmt::format("window ends at {:.3f} s", end);
        fmt::print(stderr, "[{}/{}] {} {} seed {}: t = {:.3f} s ({}), {} particles, {:.1f} min wall\n", index,
                   total, d.name, to_string(level), seed, t, target, n,
                   std::chrono::duration<double>(now - started).count() / 60.0);
      },
      [&](const StepRetry& r, double dt_next) {
        if (!opts.quiet)
          fmt::print(stderr, "[{}/{}] {} {} seed {}: blew up at dt = {:.3g} us ({}); rerunning at dt = {:.3g} us\n",
                     index, total, d.name, to_string(level), seed, r.dt_s * 1e6, r.error, dt_next * 1e6);
      });
  if (bar) bar->finish(fmt::format("{:.0f} s wall", cr.result.wall_s));
  if (in_log)
    fmt::print(stderr, "[{}/{}] {} {} seed {}: {:.1f} s wall, {:.3g} particle-steps/s, window {:.2f}-{:.2f} s{}\n",
               index, total, d.name, to_string(level), seed, cr.result.wall_s,
               cr.result.particle_steps / cr.result.wall_s, cr.result.window_begin_s,
               cr.result.window_begin_s + cr.result.window_s, cr.result.steady ? "" : " (NOT steady)");
  fs::create_directories(cr.dir);
  write_file_atomic(cr.dir / "series.csv", series_csv(cr.result));
  write_file_atomic(cr.dir / "wear_map.csv", wear_map_csv(cr.result));
  if (s.write_vtk) {
    std::vector<double> depth(cr.result.mesh.num_triangles());
    for (size_t t = 0; t < depth.size(); ++t) depth[t] = cr.result.tri_wear_m3[t];
    mesher::write_vtp(cr.dir / "wall.vtp", cr.result.mesh, {{"wear_volume_m3", depth}});
  }
  // `config` is the case as requested (the read-back key); the result's
  // dt_s is the step of the run kept, step_retries the runs that blew up
  // before it.
  nlohmann::json j = {{"config", cfg},
                      {"result", cr.result.to_json()},
                      {"metadata", run_metadata()}};
  write_file_atomic(rj, j.dump(2));
  return cr;
}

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
    if (forces_recorded && s.scenario == Scenario::s4_impact)
      for (const auto& z : x.zones)
        if (z.name == "curved") bfn.push_back(z.normal_force_n * x.scale_to_full);
    for (const auto& z : x.zones) {
      const double v = s.scenario == Scenario::s3_loading ? z.archard_m3 : z.impact_mass_kg / s.op.steel_density;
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

/// One-factor sensitivity inside a compare study (thesis Figs. 6.12-6.15,
/// 7.12-7.22): the bionic designs after the first that differ from it in
/// exactly one texture parameter a0-j0 are grouped by that parameter; each
/// group with the first design gives a wear-vs-parameter table and plot.
/// `sums[0]` is the smooth design, `sums[k]` belongs to `designs[k]`.
std::string one_factor_section(const fs::path& out, const std::string& study, Fidelity level,
                               const std::vector<const StudyDesign*>& designs, const std::vector<DesignSummary>& sums,
                               nlohmann::json& lj, std::vector<std::string>& warnings) {
  if (designs.size() < 3) return "";
  static const std::vector<std::string> names = {"a0", "b0", "c0", "d0", "e0", "f0", "g0", "h0", "i0", "j0"};
  const design::DesignParams& base = designs[1]->params;
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t k = 2; k < designs.size(); ++k) {
    std::vector<std::string> diff;
    for (const auto& n : names)
      if (design::get_parameter(designs[k]->params, n) != design::get_parameter(base, n)) diff.push_back(n);
    if (diff.size() == 1) groups[diff[0]].push_back(k);
  }
  if (groups.empty()) return "";
  std::string md = fmt::format(
      "\nOne factor at a time around `{}` (thesis Figs. 6.12-6.15 / 7.12-7.22), reduction against the smooth "
      "design, paired by seed:\n\n| parameter | value (mm) | design | wear (m³) | reduction % | thesis % |\n"
      "|---|---|---|---|---|---|\n",
      sums[1].name);
  nlohmann::json jf = nlohmann::json::object();
  std::string gp;
  const std::string tag = to_string(level);
  for (auto& [par, members] : groups) {
    std::vector<size_t> ks = members;
    ks.push_back(1);
    std::sort(ks.begin(), ks.end(), [&](size_t a, size_t b) {
      return design::get_parameter(designs[a]->params, par) < design::get_parameter(designs[b]->params, par);
    });
    std::string dat = fmt::format("# {} wear_m3 se smooth_m3 reduction_percent\n", par);
    nlohmann::json pts = nlohmann::json::array();
    for (size_t k : ks) {
      const double x = design::get_parameter(designs[k]->params, par);
      const Stats red = paired_reduction(sums[0], sums[k]);
      const auto th = thesis_reduction_percent(sums[k].name);
      md += fmt::format("| {} | {:g} | {} | {} | {} | {} |\n", par, x, sums[k].name,
                        pm(sums[k].wear.mean, sums[k].wear.se), pm(red.mean, red.se, "{:.1f}"),
                        th ? fmt::format("{:.0f}", *th) : "–");
      dat += fmt::format("{} {} {} {} {}\n", x, sums[k].wear.mean, std::isfinite(sums[k].wear.se) ? sums[k].wear.se : 0.0,
                         sums[0].wear.mean, red.mean);
      pts.push_back({{"value_mm", x}, {"design", sums[k].name}, {"wear_volume_m3", jnum(sums[k].wear.mean)},
                     {"reduction_percent", jnum(red.mean)}, {"reduction_se_percent", jnum(red.se)}});
    }
    jf[par] = pts;
    const std::string dname = fmt::format("wear_vs_{}_{}.dat", par, tag);
    write_file_atomic(out / dname, dat);
    for (const char* ext : {"png", "svg"})
      gp += fmt::format(
          "set terminal {} size 900,600 noenhanced\nset datafile separator whitespace\nset output 'wear_vs_{}_{}.{}'\n"
          "set grid\nset xlabel '{} (mm)'\nset ylabel 'wear volume over the window (m^3, full width)'\n"
          "set title '{}: wear vs {} (others as {})'\nset yrange [0:*]\n"
          "plot '{}' using 1:2:3 with yerrorlines lw 2 pt 7 title 'bionic', '{}' using 1:4 with lines dt 2 lw 2 "
          "title 'smooth'\nset yrange [*:*]\n",
          std::string(ext) == "png" ? "pngcairo" : "svg", par, tag, ext, par, study, par, sums[1].name, dname, dname);
  }
  lj["one_factor"] = jf;
  std::string warn;
  if (!run_gnuplot_script(out, fmt::format("one_factor_{}.gp", tag), gp, &warn)) warnings.push_back(warn);
  md += fmt::format("\nPlots: `wear_vs_<parameter>_{}.png` / `.svg`.\n", tag);
  return md;
}

void write_plots(const StudySpec& s, const fs::path& out, const std::vector<CaseRun>& runs,
                 const std::vector<DesignSummary>& sums, std::vector<std::string>& warnings) {
  const bool s3 = s.scenario == Scenario::s3_loading;
  // wear vs time and mass flow: the first seed of each design at the study level
  std::string wear_plot, flow_plot;
  int k = 0;
  for (const auto& r : runs) {
    // (a read-back case has its series on disk only)
    if (r.seed != s.seeds.front() || r.level != s.fidelity || !fs::exists(r.dir / "series.csv")) continue;
    const std::string f = fs::relative(r.dir / "series.csv", out).string();
    const std::string col = s3 ? "($2*" + fmt::format("{}", r.result.scale_to_full) + ")"
                               : fmt::format("(($3/{}+$4/{})/{}*{})", s.op.eps_c_j_kg, s.op.eps_d_j_kg,
                                             s.op.steel_density, r.result.scale_to_full);
    wear_plot += fmt::format("{}'{}' using 1:{} with lines lw 2 title '{}'", k ? ", " : "", f, col, r.design);
    flow_plot += fmt::format("{}'{}' using 1:($5*{}) with lines lw 2 title '{}'", k ? ", " : "", f,
                             r.result.scale_to_full, r.design);
    ++k;
  }
  if (k == 0) return;
  std::string gp;
  for (const char* term : {"pngcairo size 900,600", "svg size 900,600"}) {
    const std::string ext = std::string(term).substr(0, 3) == "png" ? "png" : "svg";
    gp += fmt::format("set terminal {} noenhanced\nset datafile separator ','\nset key left top\nset grid\n", term);
    gp += fmt::format("set output 'wear_vs_time.{}'\nset xlabel 'time (s)'\nset ylabel '{} (m^3, full width)'\n"
                      "set title '{}: cumulative wear (slope in the steady window = wear rate)'\nplot {}\n",
                      ext, s3 ? "Archard wear volume" : "impact wear volume", s.name, wear_plot);
    gp += fmt::format("set output 'outlet_mass.{}'\nset ylabel 'cumulative outlet mass (kg, full width)'\n"
                      "set title '{}: mass through the outlet (slope = throughput)'\nplot {}\n",
                      ext, s.name, flow_plot);
  }
  // wear vs parameter (sensitivity)
  if (s.kind == StudyKind::sensitivity && !s.parameter.empty()) {
    std::string dat = "# x wear_m3 se smooth_m3\n";
    for (size_t i = 1; i < sums.size(); ++i)
      dat += fmt::format("{} {} {} {}\n", sums[i].x, sums[i].wear.mean,
                         std::isfinite(sums[i].wear.se) ? sums[i].wear.se : 0.0, sums[0].wear.mean);
    write_file_atomic(out / "sensitivity.dat", dat);
    for (const char* ext : {"png", "svg"}) {
      gp += fmt::format("set terminal {} size 900,600 noenhanced\nset datafile separator whitespace\nset output 'sensitivity.{}'\n"
                        "set xlabel '{} (mm)'\nset ylabel 'wear volume over the window (m^3)'\n"
                        "set title '{}: wear vs {}'\nset yrange [0:*]\n"
                        "plot 'sensitivity.dat' using 1:2:3 with yerrorlines lw 2 title 'bionic', "
                        "'sensitivity.dat' using 1:4 with lines dt 2 lw 2 title 'smooth'\nset yrange [*:*]\n",
                        std::string(ext) == "png" ? "pngcairo" : "svg", ext, s.parameter, s.name, s.parameter);
    }
  }
  // wear maps: smooth and the first bionic design
  for (const auto& r : runs) {
    if (r.seed != s.seeds.front() || r.level != s.fidelity) continue;
    if (r.design != s.smooth.name && r.design != s.designs.front().name) continue;
    if (!fs::exists(r.dir / "wear_map.csv")) continue;
    const std::string f = fs::relative(r.dir / "wear_map.csv", out).string();
    gp += fmt::format(
        "set terminal pngcairo size 1100,500 noenhanced\nset datafile separator ','\nset output 'wear_map_{}.png'\n"
        "set xlabel 's along the flow (m)'\nset ylabel 'w across (m)'\nset cblabel 'wear depth (m)'\n"
        "set title '{}: wear depth over the window'\nset palette rgb 33,13,10\n"
        "plot '{}' every ::1 using 1:2:3 with points pt 5 ps 0.3 palette notitle\n",
        r.design, r.design, f);
  }
  std::string warn;
  if (!run_gnuplot_script(out, "plots.gp", gp, &warn)) warnings.push_back(warn);
}

}  // namespace

nlohmann::json run_study(const StudySpec& s, const fs::path& out, const StudyOptions& opts) {
  require(opts.log_every_s >= 0, "--log-every", opts.log_every_s,
          "must be >= 0 (wall seconds between a case's log lines; 0: none)");
  fs::create_directories(out);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Fidelity> levels = s.kind == StudyKind::validation ? s.fidelities : std::vector<Fidelity>{s.fidelity};
  std::vector<const StudyDesign*> designs{&s.smooth};
  for (const auto& d : s.designs) designs.push_back(&d);
  struct Task {
    Fidelity level;
    const StudyDesign* design;
    std::uint64_t seed;
  };
  std::vector<Task> tasks;
  for (Fidelity level : levels)
    for (const StudyDesign* d : designs)
      for (std::uint64_t seed : s.seeds) tasks.push_back({level, d, seed});
  const int total = static_cast<int>(tasks.size());
  std::vector<CaseRun> runs(tasks.size());
  // Cases are independent: `jobs` of them run side by side, each with its
  // share of the OpenMP threads (the DEM is bitwise independent of the
  // thread count, so the results do not depend on the split).
  const int jobs = study_jobs(opts.jobs, total);
  const int threads_total = omp_get_max_threads();
  const int threads_per_job = std::max(1, threads_total / jobs);
  std::atomic<size_t> next{0};
  std::atomic<int> busy{jobs};
  // A case that fails (a DEM blow-up, a design the mesher rejects) does not
  // stop the others: they finish and are kept, the failures are listed in
  // failed_cases.json, and the first failure is rethrown at the end.  A
  // rerun continues from the finished cases.
  std::exception_ptr error;
  std::mutex error_mu;
  nlohmann::json failures = nlohmann::json::array();
  auto worker = [&] {
    for (size_t i = next++; i < tasks.size(); i = next++) {
      if (jobs > 1) omp_set_num_threads(threads_per_job);
      try {
        runs[i] = run_case(s, *tasks[i].design, tasks[i].level, tasks[i].seed, out, opts, static_cast<int>(i) + 1,
                           total, jobs == 1, jobs > 1 ? ThreadShare{&busy, threads_total} : ThreadShare{});
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mu);
        if (!error) error = std::current_exception();
        failures.push_back({{"design", tasks[i].design->name},
                            {"fidelity", to_string(tasks[i].level)},
                            {"seed", tasks[i].seed},
                            {"error", e.what()}});
        if (!opts.quiet)
          fmt::print(stderr, "[{}/{}] {} {} seed {}: FAILED: {}\n", i + 1, total, tasks[i].design->name,
                     to_string(tasks[i].level), tasks[i].seed, e.what());
      }
    }
    busy.fetch_sub(1);  // no case left for this worker: its threads go to the others
  };
  if (jobs == 1) {
    worker();
  } else {
    if (!opts.quiet)
      fmt::print(stderr, "{}: {} cases, {} side by side with {} thread(s) each\n", s.name, total, jobs,
                 threads_per_job);
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (error) {
    fs::create_directories(out);
    write_file_atomic(out / "failed_cases.json", failures.dump(2) + "\n");
    if (!opts.quiet)
      fmt::print(stderr, "{}: {} of {} cases failed (listed in {}); the others finished and are kept in {}\n",
                 s.name, failures.size(), total, (out / "failed_cases.json").string(), (out / "cases").string());
    std::rethrow_exception(error);
  }
  fs::remove(out / "failed_cases.json");

  std::vector<std::string> warnings;
  nlohmann::json reduced = nlohmann::json::array();
  for (const CaseRun& r : runs) {
    const auto& retries = r.result.step_retries;
    if (retries.empty()) continue;
    reduced.push_back({{"case", r.dir.filename().string()},
                       {"dt_s", r.result.dt_s},
                       {"blew_up_at_dt_s", retries.front().dt_s},
                       {"error", retries.front().error}});
    warnings.push_back(fmt::format("{} {} seed {} blew up at dt = {:.3g} us and ran at dt = {:.3g} us: its wear "
                                   "carries the step's effect next to cases at the default step (docs/studies.md, "
                                   "\"Reduced-step reruns\")",
                                   r.design, to_string(r.level), r.seed, retries.front().dt_s * 1e6, r.result.dt_s * 1e6));
  }
  // A factory box too crowded to insert the feed: the case ran at a lower
  // feed than asked, which moves its wear and flow.
  nlohmann::json short_fed = nlohmann::json::array();
  for (const CaseRun& r : runs) {
    if (r.result.feed_shortfalls == 0) continue;
    const double fed = r.result.feed_rate_kg_s * r.result.scale_to_full;
    short_fed.push_back({{"case", r.dir.filename().string()},
                         {"feed_shortfalls", r.result.feed_shortfalls},
                         {"fed_kg_s", fed},
                         {"feed_kg_s", s.op.feed_kg_s}});
    warnings.push_back(fmt::format("{} {} seed {}: the factory box was too crowded to insert the feed in {} feed "
                                   "intervals; it fed {:.2f} kg/s over the run against {:.2f} kg/s asked ({:+.1f} %): "
                                   "a larger factory box (factory_height_mm, factory_depth_mm) feeds it",
                                   r.design, to_string(r.level), r.seed, r.result.feed_shortfalls, fed, s.op.feed_kg_s,
                                   100.0 * (fed / s.op.feed_kg_s - 1.0)));
  }
  // STL of every design (closed liner solid, CGAL-checked).
  if (s.write_stl) {
    for (const StudyDesign* d : designs) {
      try {
        design::Design dd = design::build_design(d->params);
        mesher::WallMesh solid = mesher::build_solid(dd);
        mesher::SolidCheck chk = mesher::check_solid(solid);
        if (!chk.ok()) {
          warnings.push_back(fmt::format("{}: liner solid failed the checks ({}); STL not written", d->name,
                                         chk.problem));
          continue;
        }
        mesher::write_stl(solid, out / "stl" / (d->name + ".stl"), true, mesher::LengthUnit::mm);
      } catch (const std::exception& e) {
        warnings.push_back(fmt::format("{}: STL export failed: {}", d->name, e.what()));
      }
    }
  }

  nlohmann::json summary;
  summary["study"] = s.name;
  summary["scenario"] = to_string(s.scenario);
  summary["kind"] = s.resolved["kind"];
  summary["fidelity"] = to_string(s.fidelity);
  summary["seeds"] = s.seeds;
  summary["metric"] = s.scenario == Scenario::s3_loading
                          ? "Archard sliding wear volume over the steady window, scaled to the full chute width (m^3)"
                          : "impact wear volume (E_c/eps_c + E_d/eps_d) / rho_steel over the steady window, "
                            "scaled to the full chute width (m^3); the thesis's 'm^3' is this mass in kg";
  nlohmann::json levels_json = nlohmann::json::array();
  std::string report;
  report += fmt::format("# bionicwear study `{}`\n\n", s.name);
  report += fmt::format("Scenario **{}**, kind **{}**, seeds {}, bionicwear {}.\n\n",
                        s.scenario == Scenario::s3_loading ? "S3 loading chute (abrasive)" : "S4 impact chute (erosive)",
                        s.resolved["kind"].get<std::string>(), fmt::join(s.seeds, ", "), version_string());
  report += "Metric: " + summary["metric"].get<std::string>() + ".\n\n";
  {
    const std::string contact =
        fmt::format("first contact, where the {}'s tangent is {:.2f}° {}",
                    s.scenario == Scenario::s3_loading ? "bottom" : "hood", s.op.first_contact_deg,
                    s.scenario == Scenario::s3_loading ? "from vertical" : "below horizontal");
    if (s.op.inlet == Inlet::ballistic)
      report += fmt::format("Feed: {:g} kg/s (full width) from a factory box {:g} × {:g} mm upstream of {}, the stream "
                            "reaching it at ({:.3g}, {:.3g}) m/s.\n\n",
                            s.op.feed_kg_s, s.op.factory_height_m * 1e3, s.op.factory_depth_m * 1e3, contact,
                            s.op.inlet_vx_m_s, s.op.inlet_vz_m_s);
    else
      report += fmt::format("Feed: {:g} kg/s (full width) from a factory box on the bottom, {:g} mm along it ending at "
                            "{}, and {:g} mm off it; the particles start along the bottom at {:.3g} m/s "
                            "(`inlet = \"on_bottom\"`: Roberts' entry, no impact).\n\n",
                            s.op.feed_kg_s, s.op.factory_height_m * 1e3, contact, s.op.factory_depth_m * 1e3,
                            std::hypot(s.op.inlet_vx_m_s, s.op.inlet_vz_m_s));
  }

  for (Fidelity level : levels) {
    std::vector<DesignSummary> sums;
    for (const StudyDesign* d : designs) {
      std::vector<const CaseRun*> rs;
      for (const auto& r : runs)
        if (r.design == d->name && r.level == level) rs.push_back(&r);
      DesignSummary ds = summarise(s, d->name, rs);
      if (!s.parameter.empty()) ds.x = design::get_parameter(d->params, s.parameter);
      sums.push_back(std::move(ds));
    }
    const FidelitySettings fset = resolve_fidelity(s, level, s.smooth.params);
    nlohmann::json lj;
    lj["fidelity"] = to_string(level);
    lj["settings"] = {{"slice_width_m", fset.slice_width_m},
                      {"sim_time_s", fset.sim_time_s},
                      {"window", fset.steady_auto ? nlohmann::json{{"steady", "auto"},
                                                                   {"length_s", fset.window_length_s},
                                                                   {"span_s", fset.steady_span_s},
                                                                   {"tol", fset.steady_tol}}
                                                  : nlohmann::json{{"steady", "fixed"},
                                                                   {"window_s", {fset.window_begin_s, fset.window_end_s}}}},
                      {"stiffness_scale", fset.stiffness_scale}};
    lj["smooth"] = sums[0].to_json(s);
    nlohmann::json cases = nlohmann::json::array();
    report += fmt::format("## Fidelity `{}`\n\n", to_string(level));
    const std::string window =
        fset.steady_auto
            ? fmt::format("window of {} s from steady state (outlet flow within {:.0f} % of the feed and hold-up "
                          "change below {:.0f} % over {} s; at most {} s simulated)",
                          fset.window_length_s, fset.steady_tol * 100, fset.steady_tol * 100, fset.steady_span_s,
                          fset.sim_time_s)
            : fmt::format("fixed window {:.2f}–{:.2f} s", fset.window_begin_s, fset.window_end_s);
    report += fmt::format("Slice width {} mm, {}, stiffness × {}.\n\n",
                          fset.slice_width_m > 0 ? fmt::format("{:.0f}", fset.slice_width_m * 1e3) : "full", window,
                          fset.stiffness_scale);
    report += "| design | wear (m³) | reduction % | thesis % | throughput ratio | max depth rate (µm/h) | "
              "liner life (h) |\n|---|---|---|---|---|---|---|\n";
    auto life = [&](const DesignSummary& d) {
      return d.depth_rate.mean > 0 ? fmt::format("{:.3g}", s.liner_thickness_m / d.depth_rate.mean / 3600) : "–";
    };
    report += fmt::format("| {} (smooth) | {} | – | – | 1 | {:.3g} | {} |\n", sums[0].name,
                          pm(sums[0].wear.mean, sums[0].wear.se), sums[0].depth_rate.mean * 1e6 * 3600, life(sums[0]));
    for (size_t i = 1; i < sums.size(); ++i) {
      const Stats red = paired_reduction(sums[0], sums[i]);
      const Stats thr = paired_ratio(sums[0].per_seed_outlet, sums[i].per_seed_outlet);
      const auto th = thesis_reduction_percent(sums[i].name);
      nlohmann::json c = sums[i].to_json(s);
      c["reduction_percent"] = jnum(red.mean);
      c["reduction_se_percent"] = jnum(red.se);
      c["throughput_ratio"] = jnum(thr.mean);
      c["throughput_ratio_se"] = jnum(thr.se);
      c["thesis_reduction_percent"] = th ? nlohmann::json(*th) : nlohmann::json(nullptr);
      if (!s.parameter.empty()) c["parameter_value_mm"] = sums[i].x;
      if (s.scenario == Scenario::s4_impact && !s.lambdas.empty()) {
        nlohmann::json lam = nlohmann::json::array();
        for (double L : s.lambdas) {
          std::vector<double> rs;
          for (const auto& r0 : runs) {
            if (r0.design != s.smooth.name || r0.level != level) continue;
            for (const auto& r1 : runs)
              if (r1.design == sums[i].name && r1.level == level && r1.seed == r0.seed)
                rs.push_back(100 * (1 - wear_volume(s, r1.result, L) / wear_volume(s, r0.result, L)));
          }
          const Stats st = stats(rs);
          lam.push_back({{"lambda", L}, {"reduction_percent", st.mean}, {"se", jnum(st.se)}});
        }
        c["lambda_sweep"] = lam;
      }
      cases.push_back(c);
      report += fmt::format("| {} | {} | {} | {} | {} | {:.3g} | {} |\n", sums[i].name,
                            pm(sums[i].wear.mean, sums[i].wear.se), pm(red.mean, red.se, "{:.1f}"),
                            th ? fmt::format("{:.1f}", *th) : "–", pm(thr.mean, thr.se, "{:.3f}"),
                            sums[i].depth_rate.mean * 1e6 * 3600, life(sums[i]));
    }
    lj["cases"] = cases;
    if (s.scenario == Scenario::s4_impact && !s.lambdas.empty() && !cases.empty()) {
      // Lambda = eps_c/eps_d with eps_d fixed (thesis group 2: 25 % ... 14 % for 1/4 ... 1).
      report += "\nReduction for Λ = ε_c/ε_d (ε_d fixed; thesis, group 2: 25 % at 1/4, 22 % at 0.46, 14 % at 1):\n\n"
                "| design |";
      for (double L : s.lambdas) report += fmt::format(" Λ = {:g} |", L);
      report += "\n|---|";
      for (size_t k = 0; k < s.lambdas.size(); ++k) report += "---|";
      report += "\n";
      for (const auto& c : cases) {
        report += fmt::format("| {} |", c["name"].get<std::string>());
        for (const auto& l : c["lambda_sweep"])
          report += fmt::format(" {} |", pm(jget(l["reduction_percent"]), jget(l["se"]), "{:.1f}"));
        report += "\n";
      }
    }
    report += one_factor_section(out, s.name, level, designs, sums, lj, warnings);
    if (!cases.empty()) {
      lj["bionic"] = cases[0];
      lj["reduction_percent"] = cases[0]["reduction_percent"];
      lj["throughput_ratio"] = cases[0]["throughput_ratio"];
    }
    // Flow state in the window
    report += "\nFlow in the window (full width; hold-up = ore mass in the chute and its feed stream):\n\n"
              "| design | window starts (s) | steady | outlet (kg/s) | hold-up (kg) |\n|---|---|---|---|---|\n";
    for (const auto& d : sums)
      report += fmt::format("| {} | {:.2f} | {} | {} | {:.2f} |\n", d.name, d.window_begin.mean,
                            d.not_steady == 0 ? "yes" : fmt::format("NO in {} case(s)", d.not_steady),
                            pm(d.outlet.mean, d.outlet.se), d.holdup.mean);
    // Zone rates table
    report += "\nWear rate per zone (m³/s, full width):\n\n| design |";
    std::vector<std::string> znames;
    for (const auto& [z, st] : sums[0].zone_rates) znames.push_back(z);
    for (const auto& z : znames) report += " " + z + " |";
    report += "\n|---|";
    for (size_t k = 0; k < znames.size(); ++k) report += "---|";
    report += "\n";
    for (const auto& d : sums) {
      report += "| " + d.name + " |";
      for (const auto& z : znames) {
        std::string cell = "–";
        for (const auto& [zz, st] : d.zone_rates)
          if (zz == z) cell = pm(st.mean, st.se);
        report += " " + cell + " |";
      }
      report += "\n";
    }
    if (s.scenario == Scenario::s3_loading) {
      report += "\nThesis (smooth, EDEM, full width): zone 1 (impact) 0.97e-10, zone 2 (curved) 1.72e-10, zone 3 "
                "(outlet) 0.48e-10 m³/s; Roberts' analytic zone 2: 1.68e-10 m³/s.\n";
      // Zone 2 against Roberts (Eq. 6.1-6.3): with the thesis's inputs
      // (v0 = 5.34 m/s at first contact), and with the stream speed this
      // run measured where zone 2 starts (the impact's losses excluded).
      const design::ChuteParams& cp = s.smooth.params.chute;
      double z2 = std::nan(""), z2se = std::nan("");
      for (const auto& [z, st] : sums[0].zone_rates)
        if (z == "curved") {
          z2 = st.mean;
          z2se = st.se;
        }
      // The library's defaults are the thesis's inputs (mu_e 0.47, 5.34 m/s);
      // geometry, feed and alpha come from the study.
      analytic::ChuteFlowInputs thesis;
      thesis.radius_m = cp.radius_m;
      thesis.entry_angle_rad = s.op.first_contact_deg * M_PI / 180;
      thesis.start_angle_rad = cp.impact_end_deg * M_PI / 180;
      thesis.end_angle_rad = cp.arc_end_deg * M_PI / 180;
      thesis.mass_flow_kg_s = s.op.feed_kg_s;
      thesis.wear_coefficient_m2_n = s.op.alpha_m2_n;
      const auto rt = analytic::roberts_chute_wear(thesis);
      nlohmann::json rj = {{"dem_zone2_m3_s", jnum(z2)},
                           {"dem_zone2_se_m3_s", jnum(z2se)},
                           {"roberts_thesis_inputs_m3_s", rt.wear_rate_m3_s},
                           {"deviation_thesis_inputs_percent", jnum(100 * (z2 / rt.wear_rate_m3_s - 1))},
                           {"dem_speed_in_m_s", jnum(sums[0].speed_in.mean)},
                           {"dem_speed_out_m_s", jnum(sums[0].speed_out.mean)}};
      report += fmt::format("\n**Zone 2 against Roberts** (smooth): DEM {} m³/s; Roberts with the thesis's inputs "
                            "(μe {}, {} m/s at {:.2f}°) {:.3g} m³/s: {:+.1f} %.",
                            pm(z2, z2se), thesis.friction, thesis.entry_speed_m_s, s.op.first_contact_deg,
                            rt.wear_rate_m3_s,
                            100 * (z2 / rt.wear_rate_m3_s - 1));
      if (std::isfinite(sums[0].speed_in.mean)) {
        analytic::ChuteFlowInputs own = thesis;
        own.friction = s.op.mu_pw;  // the slice has no side walls: mu_e = wall friction
        own.entry_speed_m_s = sums[0].speed_in.mean;
        own.entry_angle_rad = thesis.start_angle_rad;
        const auto ro = analytic::roberts_chute_wear(own);
        rj["roberts_dem_entry_m3_s"] = ro.wear_rate_m3_s;
        rj["deviation_dem_entry_percent"] = jnum(100 * (z2 / ro.wear_rate_m3_s - 1));
        rj["roberts_speed_out_m_s"] = ro.speed_end_m_s;
        report += fmt::format(" The DEM stream enters zone 2 at {:.2f} m/s (Roberts' inputs give {:.2f} m/s{}); "
                              "Roberts from that entry speed with μ = {}: "
                              "{:.3g} m³/s ({:+.1f} %), exit speed {:.2f} m/s (DEM {:.2f} m/s).",
                              sums[0].speed_in.mean, rt.speed_start_m_s,
                              s.op.inlet == Inlet::ballistic ? ", the impact takes the difference"
                                                             : "; the stream starts on the bottom, inlet = on_bottom",
                              s.op.mu_pw, ro.wear_rate_m3_s,
                              100 * (z2 / ro.wear_rate_m3_s - 1), ro.speed_end_m_s, sums[0].speed_out.mean);
      }
      report += "\n";
      lj["zone2_vs_roberts"] = rj;
    } else {
      // The study's own stream (speed, angle at first contact, feed) in the
      // impulse-momentum Eq. 7.2-7.3 with the ore-steel e and mu: the
      // thesis's 37 N / 17 N for the default S4 stream.
      const double v_in = std::hypot(s.op.inlet_vx_m_s, s.op.inlet_vz_m_s);
      const double theta = s.op.first_contact_deg * M_PI / 180;
      const double beta = theta - std::atan2(-s.op.inlet_vz_m_s, s.op.inlet_vx_m_s);
      const double r2 = s.smooth.params.chute.radius_m;
      const auto eq72 = analytic::stream_impact_forces(s.op.feed_kg_s, v_in, beta, s.op.e_pw, s.op.mu_pw);
      lj["impulse_momentum_forces"] = {{"normal_N", eq72.normal_force_n}, {"tangential_N", eq72.tangential_force_n}};
      report += fmt::format("\nMean wall forces (full width), smooth, whole hood: normal {:.1f} N, tangential "
                            "{:.1f} N.",
                            sums[0].fn.mean, sums[0].ft.mean);
      if (std::isfinite(sums[0].impact_fn.mean))
        report += fmt::format(" On the impact zone: normal {} N ({:+.0f} % against the impulse-momentum {:.1f} N "
                              "of Eq. 7.2 for this stream), tangential {} N ({:+.0f} % against {:.1f} N, Eq. 7.3); "
                              "thesis: EDEM 30 N / 14 N, Eq. 7.2-7.3 37 N / 17 N.",
                              pm(sums[0].impact_fn.mean, sums[0].impact_fn.se, "{:.1f}"),
                              100 * (sums[0].impact_fn.mean / eq72.normal_force_n - 1), eq72.normal_force_n,
                              pm(sums[0].impact_ft.mean, sums[0].impact_ft.se, "{:.1f}"),
                              100 * (sums[0].impact_ft.mean / eq72.tangential_force_n - 1),
                              eq72.tangential_force_n);
      else
        report += fmt::format(" (Impulse-momentum Eq. 7.2-7.3 for this stream: {:.1f} N / {:.1f} N; thesis: EDEM "
                              "30 N / 14 N on the impact area, Eq. 7.2-7.3 37 N / 17 N.)",
                              eq72.normal_force_n, eq72.tangential_force_n);
      report += "\n";
      // Does the stream stay on the hood's underside (docs/studies.md, S4)?
      const auto att = analytic::hood_attachment(v_in, beta, r2, theta);
      const double v_t = att.speed_along_m_s, v_crit = att.speed_to_stay_m_s, margin = att.margin_v2;
      lj["stream_attachment"] = {{"speed_at_impact_m_s", v_in},      {"beta_deg", beta * 180 / M_PI},
                                 {"speed_along_hood_max_m_s", v_t},  {"speed_to_stay_on_m_s", v_crit},
                                 {"margin_v2", margin},              {"hood_radius_m", r2}};
      report += fmt::format(
          "\nStream on the hood: it arrives at {:.2f} m/s at β = {:.1f}° and keeps at most {:.2f} m/s along the "
          "hood; the hood holds it (centripetal v²/R2 against g cos θ) while v ≥ {:.2f} m/s at the impact point "
          "(θ = {:.1f}°, R2 = {:.2f} m): a margin of {:+.0f} % in v². A texture that takes more speed than that "
          "makes the stream leave the hood, and the hood below the impact zone goes unworn.",
          v_in, beta * 180 / M_PI, v_t, v_crit, s.op.first_contact_deg, r2, 100 * margin);
      std::string below;
      for (const auto& d : sums)
        if (std::isfinite(d.below_fn.mean))
          below += fmt::format("{}{} {:.3g} N", below.empty() ? "" : ", ", d.name, d.below_fn.mean);
      if (!below.empty())
        report += " Normal force on the hood below the impact zone (full width): " + below +
                  " (near 0 means the stream left the hood).";
      report += "\n";
    }
    report += "\n";
    if (s.kind == StudyKind::sensitivity || s.kind == StudyKind::compare) write_plots(s, out, runs, sums, warnings);
    levels_json.push_back(lj);
  }
  if (s.kind == StudyKind::validation) {
    // Ratio bionic/smooth and throughput ratio per level, deviation vs the finest level.
    report += "## Fidelity ladder\n\n| level | wear ratio bionic/smooth | throughput ratio | deviation of the wear "
              "ratio vs the finest level |\n|---|---|---|---|\n";
    const auto& finest = levels_json.back();
    const double ref = finest.contains("bionic") ? 1 - jget(finest["bionic"]["reduction_percent"]) / 100 : 0;
    nlohmann::json ladder = nlohmann::json::array();
    for (const auto& lj : levels_json) {
      if (!lj.contains("bionic")) continue;
      const double ratio = 1 - jget(lj["bionic"]["reduction_percent"]) / 100;
      const double dev = ref > 0 ? 100 * (ratio - ref) / ref : std::nan("");
      ladder.push_back({{"fidelity", lj["fidelity"]},
                        {"wear_ratio", ratio},
                        {"throughput_ratio", lj["bionic"]["throughput_ratio"]},
                        {"deviation_percent", jnum(dev)}});
      report += fmt::format("| {} | {:.3f} | {:.3f} | {:+.1f} % |\n", lj["fidelity"].get<std::string>(), ratio,
                            jget(lj["bionic"]["throughput_ratio"]), dev);
    }
    summary["ladder"] = ladder;
    report += "\n";
  }
  summary["levels"] = levels_json;
  // The study's main level at the top for convenience.
  for (const auto& lj : levels_json)
    if (lj["fidelity"] == to_string(levels.front())) {
      summary["smooth"] = lj["smooth"];
      if (lj.contains("bionic")) {
        summary["bionic"] = lj["bionic"];
        summary["reduction_percent"] = lj["reduction_percent"];
        summary["throughput_ratio"] = lj["throughput_ratio"];
      }
    }
  summary["warnings"] = warnings;
  summary["reduced_step_cases"] = reduced;
  summary["short_fed_cases"] = short_fed;
  summary["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  summary["config"] = s.resolved;
  summary["metadata"] = run_metadata();
  for (const auto& w : warnings) report += "> warning: " + w + "\n";
  report += "\nFiles: `summary.json`, `cases/*/series.csv` (time series), `cases/*/wear_map.csv`, "
            "`cases/*/wall.vtp` (ParaView, per-triangle wear), `stl/*.stl` (closed liner solids, millimetres), plots "
            "`wear_vs_time.*`, `outlet_mass.*`, `wear_map_*.png`" +
            std::string(s.kind == StudyKind::sensitivity ? ", `sensitivity.*`" : "") + ".\n";
  report += "\nHow this model differs from the thesis's EDEM runs is written down in docs/studies.md.\n";
  write_file_atomic(out / "report.md", report);
  write_file_atomic(out / "summary.json", summary.dump(2));
  return summary;
}

}  // namespace bionicwear::studies
