// Output files of an optimisation / sweep run (rank 0), all atomic.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/atomic_file.hpp"
#include "util/gnuplot.hpp"
#include "util/metadata.hpp"
#include "optimize/population.hpp"
#include "optimize/run.hpp"

namespace bionicwear::opt {
namespace {

namespace fs = std::filesystem;

std::string csv_num(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string(); }

std::string csv_text(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += (c == '"') ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return o + "\"";
}

/// A candidate's spread for the report: the sample std over its
/// replicates, or, with one replicate and no model std, "(σ)" -- the run's
/// noise estimate, which is what the comparisons use -- never a bare 0.
std::string std_text(const CandidateResult& c, const RunResult& res) {
  if (c.n_ok >= 2 || c.std > 0) return fmt::format("{:.3g}", c.std);
  return res.sigma > 0 ? fmt::format("({:.3g})", res.sigma) : std::string("–");
}

nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double reduction_pct(const RunResult& r, double v) {
  return (std::isfinite(r.baseline_objective) && r.baseline_objective != 0)
             ? 100.0 * (r.baseline_objective - v) / r.baseline_objective
             : NAN;
}

std::string history_csv(const Study& s, const History& h) {
  std::ostringstream o;
  o << "index,kind";
  for (const auto& v : s.variables) o << ',' << v.name;
  o << ",seed,replicate,objective,objective_std,throughput,throughput_std,ok,error,rank,attempts,wall_s,key\n";
  for (const auto& r : h.records()) {
    o << r.index << ',' << (r.task.baseline ? "baseline" : "candidate");
    for (const auto& v : s.variables) {
      auto it = r.task.c.x.find(v.name);
      o << ',' << (it == r.task.c.x.end() ? std::string() : csv_num(it->second));
    }
    o << ',' << r.task.seed << ',' << r.task.replicate << ',' << csv_num(r.eval.objective) << ','
      << csv_num(r.eval.objective_std) << ',' << csv_num(r.eval.throughput) << ',' << csv_num(r.eval.throughput_std)
      << ',' << (r.eval.ok ? 1 : 0) << ',' << csv_text(r.eval.error) << ',' << r.rank << ',' << r.attempts << ','
      << csv_num(r.eval.wall_s) << ',' << csv_text(r.task.key) << '\n';
  }
  return o.str();
}

std::string candidates_csv(const Study& s, const RunResult& r) {
  std::ostringstream o;
  o << "order,label";
  for (const auto& v : s.variables) o << ',' << v.name;
  o << ",replicates,ok,objective,objective_std,reduction_pct,throughput,throughput_ratio,rule_violation,feasible,best,error\n";
  for (const auto& c : r.candidates) {
    o << c.order << ',' << csv_text(c.label);
    for (const auto& v : s.variables) o << ',' << csv_num(c.x.at(v.name));
    o << ',' << c.n << ',' << c.n_ok << ',' << csv_num(c.mean) << ',' << csv_num(c.std) << ','
      << csv_num(reduction_pct(r, c.mean)) << ',' << csv_num(c.throughput) << ',' << csv_num(c.throughput_ratio) << ','
      << csv_num(c.rule_violation) << ',' << (c.feasible ? 1 : 0) << ',' << (c.order == r.best ? 1 : 0) << ','
      << csv_text(c.error) << '\n';
  }
  return o.str();
}

void run_gnuplot(const fs::path& dir, const std::string& script, RunResult& res) {
  std::string warning;
  if (!run_gnuplot_file(dir, script, &warning)) res.warnings.push_back(warning);
}

void write_plots(const Study& s, RunResult& res, const fs::path& dir) {
  // Convergence: objective of each candidate in request order + best feasible so far.
  {
    std::ostringstream d;
    d << "# order objective objective_std feasible best_so_far\n";
    double best = INFINITY;
    for (const auto& c : res.candidates) {
      if (!std::isfinite(c.mean)) continue;
      if (c.feasible) best = std::min(best, c.mean);
      d << c.order << ' ' << c.mean << ' ' << c.std << ' ' << (c.feasible ? 1 : 0) << ' '
        << (std::isfinite(best) ? fmt::format("{}", best) : std::string("NaN")) << '\n';
    }
    write_file_atomic(dir / "convergence.dat", d.str());
    const std::string gp = fmt::format(
        "set terminal pngcairo size 900,600 noenhanced\nset output 'convergence.png.tmp'\n"
        "set title '{}: {} ({})'\nset xlabel 'candidate (request order)'\nset ylabel 'objective (wear)'\n"
        "set key top right\nset grid\n"
        "plot 'convergence.dat' using 1:2:3 with yerrorbars pt 7 ps 0.6 title 'candidate (+-1 std)', \\\n"
        "     '' using 1:($4==0?$2:1/0) with points pt 6 ps 1.2 lc rgb 'red' title 'infeasible', \\\n"
        "     '' using 1:5 with steps lw 2 title 'best feasible so far', \\\n"
        "     {} with lines dt 2 title 'smooth baseline'\n",
        s.name, res.command, res.algorithm_used.empty() ? std::string("grid") : res.algorithm_used,
        std::isfinite(res.baseline_objective) ? fmt::format("{}", res.baseline_objective) : std::string("NaN"));
    write_file_atomic(dir / "convergence.gp", gp);
  }
  std::vector<std::string> scripts{"convergence.gp"};
  if (s.command == "sweep") {
    std::ostringstream d;
    std::string plot;
    if (s.sweep.mode == "oat") {
      // One block per factor: level, reduction %, std in %.
      int block = 0;
      std::vector<std::string> names;
      for (const auto& [n, vals] : s.sweep.levels) {
        if (vals.size() < 2) continue;
        d << "# factor " << n << ": level reduction_pct std_pct feasible\n";
        std::vector<std::pair<double, std::string>> rows;
        for (const auto& c : res.candidates) {
          bool on_axis = true;
          for (const auto& [m, b] : s.sweep.base)
            if (m != n && c.x.at(m) != b) on_axis = false;
          if (!on_axis || !std::isfinite(c.mean)) continue;
          rows.emplace_back(c.x.at(n), fmt::format("{} {} {} {}\n", c.x.at(n), reduction_pct(res, c.mean),
                                                   100.0 * c.std / std::abs(res.baseline_objective), c.feasible ? 1 : 0));
        }
        std::sort(rows.begin(), rows.end());
        for (const auto& row : rows) d << row.second;
        d << "\n\n";
        names.push_back(n);
        ++block;
      }
      std::string gp = "set terminal pngcairo size 1200,800 noenhanced\nset output 'sweep.png.tmp'\n";
      const int cols = names.size() > 3 ? 3 : static_cast<int>(std::max<std::size_t>(names.size(), 1));
      const int rows = static_cast<int>((names.size() + static_cast<std::size_t>(cols) - 1) / static_cast<std::size_t>(cols));
      gp += fmt::format("set multiplot layout {},{} title '{}: one factor at a time'\nset grid\n", std::max(rows, 1), cols, s.name);
      for (std::size_t b = 0; b < names.size(); ++b)
        gp += fmt::format(
            "set xlabel '{}'\nset ylabel 'wear reduction vs smooth (%)'\n"
            "plot 'sweep.dat' index {} using 1:2:3 with yerrorlines pt 7 title '{}'\n",
            names[b], b, names[b]);
      gp += "unset multiplot\n";
      plot = gp;
    } else {
      d << "# case reduction_pct std_pct feasible\n";
      for (const auto& c : res.candidates)
        if (std::isfinite(c.mean))
          d << c.order << ' ' << reduction_pct(res, c.mean) << ' ' << 100.0 * c.std / std::abs(res.baseline_objective) << ' '
            << (c.feasible ? 1 : 0) << '\n';
      plot = fmt::format(
          "set terminal pngcairo size 1000,600 noenhanced\nset output 'sweep.png.tmp'\nset title '{}: full factorial'\n"
          "set xlabel 'case'\nset ylabel 'wear reduction vs smooth (%)'\nset grid\n"
          "plot 'sweep.dat' using 1:2:3 with yerrorbars pt 7 title 'case', '' using 1:($4==0?$2:1/0) with points pt 6 ps 1.5 "
          "lc rgb 'red' title 'infeasible'\n",
          s.name);
    }
    write_file_atomic(dir / "sweep.dat", d.str());
    write_file_atomic(dir / "sweep.gp", plot);
    scripts.push_back("sweep.gp");
  }
  // Each script writes NAME.png.tmp, renamed here, so a PNG is complete or absent.
  for (const auto& sc : scripts) {
    const std::string png = sc.substr(0, sc.size() - 3) + ".png";
    run_gnuplot(dir, sc, res);
    std::error_code ec;
    if (fs::exists(dir / (png + ".tmp"))) fs::rename(dir / (png + ".tmp"), dir / png, ec);
  }
}

/// "yes", or "no" with the error or the reasons of the model's violated
/// constraints ("no (blockage: peak: outlet ... )").
std::string feasible_text(const CandidateResult& c) {
  if (c.feasible) return "yes";
  std::vector<std::string> why;
  if (!c.error.empty()) why.push_back(c.error);
  for (const auto& [g, text] : c.constraint_reasons) why.push_back(g + ": " + text);
  return why.empty() ? "no" : fmt::format("no ({})", fmt::join(why, "; "));
}

nlohmann::json candidate_json(const RunResult& r, const CandidateResult& c) {
  return {{"x", c.x},
          {"label", c.label},
          {"order", c.order},
          {"objective", jnum(c.mean)},
          {"objective_std", jnum(c.std)},
          {"replicates", c.n_ok},
          {"reduction_pct", jnum(reduction_pct(r, c.mean))},
          {"throughput", jnum(c.throughput)},
          {"throughput_ratio", jnum(c.throughput_ratio)},
          {"feasible", c.feasible}};
}

/// The candidate at the study's start point (every variable has `start`,
/// matched within half a grid step), or nullptr.
const CandidateResult* start_candidate(const Study& s, const RunResult& r) {
  if (s.command != "optimize" || s.variables.empty()) return nullptr;
  for (const auto& v : s.variables)
    if (!v.start) return nullptr;
  for (const auto& c : r.candidates) {
    if (c.n_ok == 0) continue;
    bool same = true;
    for (const auto& v : s.variables) {
      const auto it = c.x.find(v.name);
      const double tol = std::max(0.5 * v.grid(), 1e-9 * std::max(1.0, std::abs(*v.start)));
      if (it == c.x.end() || std::abs(it->second - *v.start) > tol) same = false;
    }
    if (same) return &c;
  }
  return nullptr;
}

}  // namespace

namespace {

/// The best design against the study's start design (for the chute
/// studies: the thesis's group 2).
struct StartComparison {
  const CandidateResult* start = nullptr;
  double pct = NAN, se = NAN;  ///< best below start (%), and the difference's standard error
};
StartComparison compare_with_start(const Study& s, const RunResult& res, const CandidateResult* best) {
  StartComparison c;
  c.start = start_candidate(s, res);
  if (c.start && best) {
    c.pct = 100.0 * (c.start->mean - best->mean) / c.start->mean;
    c.se = std::hypot(mean_standard_error(res, *c.start), mean_standard_error(res, *best));
  }
  return c;
}

/// best.toml: the best point and the resolved study.
void write_best_toml(const Study& s, const RunResult& res, const CandidateResult* best, const fs::path& dir) {
  toml::table t = resolved_toml(s);
  if (best) {
    toml::table b;
    toml::table x;
    for (const auto& [n, v] : best->x) x.insert(n, v);
    b.insert("x", x);
    b.insert("objective", best->mean);
    b.insert("objective_std", best->std);
    b.insert("replicates", best->n_ok);
    if (std::isfinite(best->throughput_ratio)) b.insert("throughput_ratio", best->throughput_ratio);
    const double red = reduction_pct(res, best->mean);
    if (std::isfinite(red)) b.insert("reduction_pct", red);
    t.insert("best", b);
  }
  std::ostringstream o;
  o << "# bionicwear " << s.command << " result: [best] is the chosen design, the other tables the resolved study.\n"
    << t << "\n";
  write_file_atomic(dir / "best.toml", o.str());
}

nlohmann::json summary_json(const Study& s, const RunResult& res, const History& h, const CandidateResult* best,
                            const StartComparison& cmp, const std::vector<ActiveConstraint>& active) {
  nlohmann::json j;
  j["study"] = s.name;
  j["command"] = s.command;
  j["objective"] = s.objective;
  j["algorithm"] = res.algorithm_used.empty() ? (s.command == "sweep" ? "grid:" + s.sweep.mode : "") : res.algorithm_used;
  j["stop_reason"] = res.stop_reason;
  if (best) j["best"] = candidate_json(res, *best);
  else j["best"] = nullptr;
  j["baseline"] = {{"objective", jnum(res.baseline_objective)},
                   {"objective_std", jnum(res.baseline_std)},
                   {"throughput", jnum(res.baseline_throughput)},
                   {"replicates", res.baseline_replicates}};
  j["reduction_pct"] = best ? jnum(reduction_pct(res, best->mean)) : nlohmann::json(nullptr);
  j["reduction_pct_std"] = best && res.baseline_objective != 0 ? jnum(100.0 * best->std / std::abs(res.baseline_objective))
                                                              : nlohmann::json(nullptr);
  j["throughput_ratio"] = best ? jnum(best->throughput_ratio) : nlohmann::json(nullptr);
  j["throughput_tol"] = s.throughput_tol;
  if (cmp.start && best) {
    j["start"] = candidate_json(res, *cmp.start);
    j["best_vs_start_pct"] = jnum(cmp.pct);
    j["best_vs_start_difference_se"] = jnum(cmp.se);
  }
  j["noise"] = {{"sigma", res.sigma}, {"ftol_abs", res.ftol_abs}, {"k_sigma", s.noise.k_sigma},
                {"replicates", s.noise.replicates}};
  nlohmann::json ind = nlohmann::json::array();
  for (int i : res.indistinguishable) ind.push_back(candidate_json(res, res.candidates[static_cast<std::size_t>(i)]));
  j["indistinguishable_from_best"] = ind;
  int feasible = 0;
  for (const auto& c : res.candidates) feasible += c.feasible ? 1 : 0;
  j["candidates"] = res.candidates.size();
  j["feasible_candidates"] = feasible;
  // Candidates a model constraint ruled out (blockage, ...), with the reason.
  nlohmann::json ruled_out = nlohmann::json::array();
  for (const auto& c : res.candidates)
    if (!c.constraint_reasons.empty())
      ruled_out.push_back({{"order", c.order}, {"x", c.x}, {"constraints", c.constraint_reasons}});
  j["constraint_violations"] = ruled_out;
  j["evaluations"] = {{"new", res.stats.evaluated},
                      {"cached", res.stats.cache_hits},
                      {"failed", res.stats.failures},
                      {"history_loaded", res.history_loaded},
                      {"history_total", h.records().size()},
                      {"nlopt_calls", res.nlopt_calls},
                      {"points", res.points_evaluated}};
  // Honest reports: every bound or design rule active at the best point.
  j["active_bounds"] = nlohmann::json::array();
  j["active_bounds_detail"] = nlohmann::json::array();
  for (const auto& a : active) {
    j["active_bounds"].push_back(a.name);
    j["active_bounds_detail"].push_back(a.message);
  }
  add_population_summary(s, res, j);
  j["wall_s"] = res.wall_s;
  j["eval_wall_s"] = res.stats.eval_wall_s;
  j["coordinator_s"] = res.stats.coordinator_s;
  j["batches"] = nlohmann::json::array();
  for (const auto& b : res.stats.batches)
    j["batches"].push_back(
        {{"tasks", b.tasks}, {"evaluated", b.evaluated}, {"wall_s", b.wall_s}, {"eval_wall_s", b.eval_wall_s}});
  j["ranks"] = res.ranks;
  j["seed"] = s.seed;
  j["warnings"] = res.warnings;
  j["metadata"] = run_metadata();
  return j;
}

std::string report_md(const Study& s, const RunResult& res, const OptimizeOptions& opt, const CandidateResult* best,
                      const StartComparison& cmp, const std::vector<ActiveConstraint>& active,
                      const std::string& population_md) {
  std::ostringstream md;
  md << "# " << s.name << " — " << s.command << "\n\n";
  md << "Objective `" << s.objective << "`, " << (s.command == "sweep" ? "grid " + s.sweep.mode : res.algorithm_used)
     << ", seed " << s.seed << ", " << res.ranks << " rank(s), " << fmt::format("{:.2f}", res.wall_s) << " s wall.\n\n";
  md << "Stop: " << res.stop_reason << ". Evaluations: " << res.stats.evaluated << " new, " << res.stats.cache_hits
     << " from cache/history, " << res.stats.failures << " failed.\n\n";
  md << fmt::format("Smooth baseline: objective {:.6g} ± {:.3g}, throughput {:.6g} ({} replicates). Noise sigma {:.3g}.\n\n",
                    res.baseline_objective, res.baseline_std, res.baseline_throughput, res.baseline_replicates, res.sigma);
  if (best) {
    md << "## Best design\n\n| variable | value |\n|---|---|\n";
    for (const auto& [n, v] : best->x) md << "| " << n << " | " << fmt::format("{:.6g}", v) << " |\n";
    md << fmt::format("\nObjective {:.6g} ± {} ({} replicates), reduction {:.2f} % vs smooth, throughput ratio {:.4f} "
                      "({}).\n\n",
                      best->mean, std_text(*best, res), best->n_ok, reduction_pct(res, best->mean), best->throughput_ratio,
                      s.throughput_constraint ? fmt::format("constraint ≥ {:.4f}", 1.0 - s.throughput_tol)
                                              : std::string("no throughput constraint"));
    if (cmp.start && cmp.start != best)
      md << fmt::format("Against the start design (order {}, objective {:.6g}): the best is {:.2f} % lower; the "
                        "difference {:.3g} is {:.1f} standard errors ({:.3g}).\n\n",
                        cmp.start->order, cmp.start->mean, cmp.pct, cmp.start->mean - best->mean,
                        (cmp.start->mean - best->mean) / cmp.se, cmp.se);
    else if (cmp.start)
      md << "The start design is the best design found.\n\n";
    if (res.indistinguishable.size() > 1)
      md << res.indistinguishable.size() - 1 << " other candidate(s) are within " << s.noise.k_sigma
         << " standard errors of the best (see summary.json).\n\n";
    if (!active.empty()) {
      md << "### Active at the best point\n\n";
      for (const auto& a : active) md << "- " << a.message << "\n";
      md << "\n";
    }
  } else {
    md << "No feasible candidate was found.\n\n";
  }
  md << population_md;
  md << "## Candidates\n\n| # | label |";
  for (const auto& v : s.variables) md << ' ' << v.name << " |";
  md << " objective | std | reduction % | throughput ratio | feasible |\n|---|---|";
  for (std::size_t i = 0; i < s.variables.size(); ++i) md << "---|";
  md << "---|---|---|---|---|\n";
  for (const auto& c : res.candidates) {
    md << "| " << c.order << (c.order == res.best ? " **best**" : "") << " | " << c.label << " |";
    for (const auto& v : s.variables) md << fmt::format(" {:.6g} |", c.x.at(v.name));
    md << fmt::format(" {:.6g} | {} | {:.2f} | {:.4f} | {} |\n", c.mean, std_text(c, res), reduction_pct(res, c.mean),
                      c.throughput_ratio, feasible_text(c));
  }
  // The footnote says what std_text() printed for single replicates.
  md << "\n*std*: over the candidate's replicates; "
     << (res.sigma > 0 ? fmt::format("with one replicate the noise estimate σ = {:.3g} (in parentheses) stands "
                                     "for it.\n",
                                     res.sigma)
                       : std::string("– with one replicate (no noise estimate).\n"));
  md << "\nFiles: history.jsonl (every evaluation), history.csv, candidates.csv, best.toml, summary.json";
  if (opt.plots) md << ", convergence.png" << (s.command == "sweep" ? ", sweep.png" : "");
  md << ".\n";
  if (!res.warnings.empty()) {
    md << "\n## Warnings\n\n";
    for (const auto& w : res.warnings) md << "- " << w << "\n";
  }
  return md.str();
}

}  // namespace

void write_outputs(const Study& s, RunResult& res, const History& h, Evaluator& ev, const OptimizeOptions& opt) {
  const fs::path dir = opt.out_dir;
  write_file_atomic(dir / "history.csv", history_csv(s, h));
  write_file_atomic(dir / "candidates.csv", candidates_csv(s, res));
  if (opt.plots) write_plots(s, res, dir);
  const std::string population_md = write_population_outputs(s, res, ev, dir, opt.plots);
  const CandidateResult* best = res.best >= 0 ? &res.candidates[static_cast<std::size_t>(res.best)] : nullptr;
  write_best_toml(s, res, best, dir);
  if (best) {
    if (auto exporter = ev.design_export()) {
      try {
        exporter(DesignPoint{best->x}, dir / "best.stl");
      } catch (const std::exception& e) {
        res.warnings.push_back(std::string("best.stl not written: ") + e.what());
      }
    }
  }
  const StartComparison cmp = compare_with_start(s, res, best);
  // Honest reports: every bound or design rule active at the best point.
  const auto active = (best && s.command == "optimize") ? active_constraints(s, best->x) : std::vector<ActiveConstraint>{};
  write_file_atomic(dir / "summary.json", summary_json(s, res, h, best, cmp, active).dump(2) + "\n");
  write_file_atomic(dir / "report.md", report_md(s, res, opt, best, cmp, active, population_md));
}

}  // namespace bionicwear::opt
