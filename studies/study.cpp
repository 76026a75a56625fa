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
#include "studies/case_pool.hpp"
#include "studies/operating.hpp"
#include "studies/study_summary.hpp"

namespace bionicwear::studies {
namespace fs = std::filesystem;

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
StudyDesign read_design(const fs::path& base, const std::string& rel, const std::string& key, ChuteScenario scenario) {
  StudyDesign d;
  d.path = fs::path(rel).is_absolute() ? fs::path(rel) : base / rel;
  if (!fs::exists(d.path)) throw bad_value(key, "'" + rel + "'", "design file not found (" + d.path.string() + ")");
  if (!fs::is_regular_file(d.path)) throw bad_value(key, "'" + rel + "'", "is not a file (" + d.path.string() + ")");
  d.params = design::load_design_params(d.path);
  d.name = d.params.name.empty() ? d.path.stem().string() : d.params.name;
  const design::ChuteKind want =
      scenario == ChuteScenario::s3_loading ? design::ChuteKind::loading : design::ChuteKind::impact;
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
  toml::table root = parse_toml_text(text, source);
  for (auto&& [k, v] : root) {
    const std::string key(k.str());
    const bool extra = std::find(extra_sections.begin(), extra_sections.end(), key) != extra_sections.end();
    if (key != "study" && key != "operating" && key != "fidelity" && !extra) {
      std::string known = "study, operating, fidelity";
      for (const auto& e : extra_sections) known += ", " + e;
      throw bad_value(std::string(key), toml_text(&v), "unknown section (known: " + known + ")");
    }
  }
  StudySpec s;
  TomlReader st(root["study"].as_table(), source, "study");
  s.name = st.string("name", fs::path(source).stem().string());
  s.scenario = chute_scenario_from_string("study.scenario", st.string("scenario", "s3"));
  const std::string kind = st.string("kind", "compare");
  if (kind == "compare") s.kind = StudyKind::compare;
  else if (kind == "sensitivity") s.kind = StudyKind::sensitivity;
  else if (kind == "validation") s.kind = StudyKind::validation;
  else throw bad_value("study.kind", "'" + kind + "'", "one of compare, sensitivity, validation");
  s.op = s.scenario == ChuteScenario::s3_loading ? s3_operating_point() : s4_operating_point();
  const std::string smooth = st.string("smooth", "");
  if (smooth.empty()) throw InputError("study.smooth: missing (the smooth reference design file)");
  s.smooth = read_design(base, smooth, "study.smooth", s.scenario);
  if (const toml::node* n = st.get("designs")) {
    const toml::array* a = n->as_array();
    if (!a) throw bad_value("study.designs", toml_text(n), "must be an array of design file paths");
    for (size_t i = 0; i < a->size(); ++i) {
      auto p = (*a)[i].value<std::string>();
      if (!p) throw bad_value(fmt::format("study.designs[{}]", i), toml_text(&(*a)[i]), "must be a path string");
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
    if (!a) throw bad_value("study.fidelities", toml_text(n), "must be an array such as [\"fast\", \"slice\"]");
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
  TomlReader ok(root["operating"].as_table(), source, "operating");
  read_operating_point(ok, s.scenario, op);
  ok.finish();

  if (const toml::table* ft = root["fidelity"].as_table()) {
    for (auto&& [k, node] : *ft) {
      const std::string level(k.str());
      const Fidelity f = fidelity_from_string("fidelity." + level, level);
      TomlReader fk(node.as_table(), source, "fidelity." + level);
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

StudySpec load_chute_study(const fs::path& path, const std::optional<Fidelity>& fidelity_override) {
  if (fs::is_directory(path)) throw bad_value("study", "'" + path.string() + "'", "is a folder, not a study file");
  std::ifstream in(path);
  if (!in) throw bad_value("study", "'" + path.string() + "'", "file not found or unreadable");
  std::stringstream ss;
  ss << in.rdbuf();
  return in_file(path.string(), [&] { return study_from_toml_text(ss.str(), path.parent_path(), path.string(), fidelity_override); });
}

int study_jobs(int requested, int cases) {
  require(requested >= 0, "--jobs", requested, "must be >= 0 (0: one case per core)");
  int j = requested;
  if (j == 0) j = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, std::min(j, cases));
}

namespace {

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

}  // namespace

namespace {

/// Runs (or reads back) every case, `jobs` side by side.  A case that fails
/// (a DEM blow-up, a design the mesher rejects) does not stop the others:
/// they finish and are kept, the failures are listed in failed_cases.json,
/// and the first failure is rethrown at the end.  A rerun continues from
/// the finished cases.
std::vector<CaseRun> run_cases(const StudySpec& s, const std::vector<Fidelity>& levels,
                               const std::vector<const StudyDesign*>& designs, const fs::path& out,
                               const StudyOptions& opts) {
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
  const int jobs = study_jobs(opts.jobs, total);
  if (jobs > 1 && !opts.quiet)
    fmt::print(stderr, "{}: {} cases, {} side by side with {} thread(s) each\n", s.name, total, jobs,
               std::max(1, omp_get_max_threads() / jobs));
  nlohmann::json failures = nlohmann::json::array();
  const std::exception_ptr error = run_case_pool(
      tasks.size(), jobs,
      [&](std::size_t i, const ThreadShare& share) {
        runs[i] = run_case(s, *tasks[i].design, tasks[i].level, tasks[i].seed, out, opts, static_cast<int>(i) + 1,
                           total, jobs == 1, share);
      },
      [&](std::size_t i, const std::exception& e) {
        failures.push_back({{"design", tasks[i].design->name},
                            {"fidelity", to_string(tasks[i].level)},
                            {"seed", tasks[i].seed},
                            {"error", e.what()}});
        if (!opts.quiet)
          fmt::print(stderr, "[{}/{}] {} {} seed {}: FAILED: {}\n", i + 1, total, tasks[i].design->name,
                     to_string(tasks[i].level), tasks[i].seed, e.what());
      });
  if (error) {
    fs::create_directories(out);
    write_file_atomic(out / "failed_cases.json", failures.dump(2) + "\n");
    if (!opts.quiet)
      fmt::print(stderr, "{}: {} of {} cases failed (listed in {}); the others finished and are kept in {}\n",
                 s.name, failures.size(), total, (out / "failed_cases.json").string(), (out / "cases").string());
    std::rethrow_exception(error);
  }
  fs::remove(out / "failed_cases.json");
  return runs;
}

}  // namespace

nlohmann::json run_chute_study(const StudySpec& s, const fs::path& out, const StudyOptions& opts) {
  require(opts.log_every_s >= 0, "--log-every", opts.log_every_s,
          "must be >= 0 (wall seconds between a case's log lines; 0: none)");
  fs::create_directories(out);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<Fidelity> levels =
      s.kind == StudyKind::validation ? s.fidelities : std::vector<Fidelity>{s.fidelity};
  std::vector<const StudyDesign*> designs{&s.smooth};
  for (const auto& d : s.designs) designs.push_back(&d);
  const std::vector<CaseRun> runs = run_cases(s, levels, designs, out, opts);
  CaseNotes notes = case_notes(s, runs);
  std::vector<std::string>& warnings = notes.warnings;
  if (s.write_stl) write_design_stls(designs, out, warnings);

  nlohmann::json summary;
  summary["study"] = s.name;
  summary["scenario"] = to_string(s.scenario);
  summary["kind"] = s.resolved["kind"];
  summary["fidelity"] = to_string(s.fidelity);
  summary["seeds"] = s.seeds;
  summary["metric"] = metric_description(s);
  std::string report = report_head(s, summary["metric"].get<std::string>());
  nlohmann::json levels_json = nlohmann::json::array();
  for (Fidelity level : levels) levels_json.push_back(level_results(s, level, designs, runs, out, report, warnings));
  if (s.kind == StudyKind::validation) report += ladder_section(levels_json, summary);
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
  summary["reduced_step_cases"] = notes.reduced_step;
  summary["short_fed_cases"] = notes.short_fed;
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
