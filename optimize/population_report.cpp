// Output files of a multi-objective (pagmo) run: the non-dominated set as
// pareto.csv, one TOML (+ STL) per front point, pareto.png and the
// hypervolume convergence plot.
#include <algorithm>
#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/atomic_file.hpp"
#include "util/gnuplot.hpp"
#include "optimize/population.hpp"

namespace bionicwear::opt {
namespace {

namespace fs = std::filesystem;

std::string num(double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string(); }
nlohmann::json jnum(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

double value_of(const CandidateResult& c, const std::string& name) {
  const auto it = c.objectives.find(name);
  return it == c.objectives.end() ? NAN : it->second;
}

/// Front sorted by the first objective (minimised form).
std::vector<int> sorted_front(const Study& s, const RunResult& r) {
  auto front = pareto_front(s, r);
  std::stable_sort(front.begin(), front.end(), [&](int a, int b) {
    return minimised_objectives(s, r.candidates[static_cast<std::size_t>(a)])[0] <
           minimised_objectives(s, r.candidates[static_cast<std::size_t>(b)])[0];
  });
  return front;
}

/// The evaluated candidate at point x (within half a grid step), or nullptr.
const CandidateResult* candidate_at(const Study& s, const RunResult& r, const std::map<std::string, double>& x) {
  for (const auto& c : r.candidates) {
    bool same = c.n_ok > 0;
    for (const auto& v : s.variables) {
      const double want = x.at(v.name);
      same = same && std::abs(c.x.at(v.name) - want) <= std::max(0.5 * v.grid(), 1e-9 * std::max(1.0, std::abs(want)));
    }
    if (same) return &c;
  }
  return nullptr;
}

/// The candidate at the study's start design (every variable has start), or nullptr.
const CandidateResult* start_of(const Study& s, const RunResult& r) {
  if (!has_start_design(s)) return nullptr;
  std::map<std::string, double> x;
  for (const auto& v : s.variables) x[v.name] = *v.start;
  return candidate_at(s, r, x);
}

/// Each optimizer.initial design with its evaluated candidate (nullptr: not
/// evaluated, e.g. a run stopped before its initial generation finished).
std::vector<std::pair<const InitialPoint*, const CandidateResult*>> initial_designs(const Study& s, const RunResult& r) {
  std::vector<std::pair<const InitialPoint*, const CandidateResult*>> out;
  for (const auto& p : s.optimizer.initial) out.emplace_back(&p, candidate_at(s, r, p.x));
  return out;
}

/// "on the front", or the front point (pareto.csv row, from 0) that dominates c.
std::string front_status(const Study& s, const RunResult& r, const std::vector<int>& front, const CandidateResult& c) {
  if (!c.feasible) return "infeasible";
  const auto f = minimised_objectives(s, c);
  for (std::size_t k = 0; k < front.size(); ++k) {
    const auto& q = r.candidates[static_cast<std::size_t>(front[k])];
    if (q.order == c.order) return "on the front";
    if (dominates(minimised_objectives(s, q), f)) return fmt::format("dominated by front point {}", k);
  }
  return "on the front";
}

void plots(const Study& s, RunResult& r, const fs::path& dir, const std::vector<int>& front) {
  const auto& objs = s.optimizer.objectives;
  // y: the first objective (as wear reduction % when it is the wear and a
  // baseline exists), x: the second.
  const bool reduction = objs[0].name == "wear" && std::isfinite(r.baseline_objective) && r.baseline_objective != 0;
  auto y_of = [&](const CandidateResult& c) {
    const double v = value_of(c, objs[0].name);
    return reduction ? 100.0 * (r.baseline_objective - v) / r.baseline_objective : v;
  };
  std::ostringstream d;
  d << "# " << objs[1].name << " " << (reduction ? "wear_reduction_pct" : objs[0].name) << " (front)\n";
  for (int i : front) {
    const auto& c = r.candidates[static_cast<std::size_t>(i)];
    d << value_of(c, objs[1].name) << ' ' << y_of(c) << '\n';
  }
  d << "\n\n# all feasible points\n";
  for (const auto& c : r.candidates)
    if (c.feasible) d << value_of(c, objs[1].name) << ' ' << y_of(c) << '\n';
  d << "\n\n# start design\n";
  if (const CandidateResult* st = start_of(s, r)) d << value_of(*st, objs[1].name) << ' ' << y_of(*st) << '\n';
  else d << "NaN NaN\n";
  d << "\n\n# initial designs (optimizer.initial): x y name\n";
  std::size_t marked = 0;
  for (const auto& [p, c] : initial_designs(s, r)) {
    if (!c || !std::isfinite(value_of(*c, objs[1].name)) || !std::isfinite(y_of(*c))) continue;
    std::string label = p->name;
    std::replace(label.begin(), label.end(), '"', '\'');
    d << value_of(*c, objs[1].name) << ' ' << y_of(*c) << " \"" << label << "\"\n";
    ++marked;
  }
  if (marked == 0) d << "NaN NaN \"\"\n";
  write_file_atomic(dir / "pareto.dat", d.str());
  const std::string initial_plot =
      marked == 0 ? std::string()
                  : ", \\\n     '' index 3 using 1:2 with points pt 5 ps 1.1 lc rgb '#1b7837' title 'initial designs', \\\n"
                    "     '' index 3 using 1:2:3 with labels left offset 0.7,0.5 font ',9' tc rgb '#1b7837' notitle";
  const std::string gp = fmt::format(
      "set terminal pngcairo size 900,650 noenhanced\nset output 'pareto.png.tmp'\n"
      "set title '{}: non-dominated set ({} points)'\nset xlabel '{}{}'\nset ylabel '{}'\nset grid\nset key top right box opaque\n"
      "plot 'pareto.dat' index 1 using 1:2 with points pt 7 ps 0.4 lc rgb '#aaaaaa' title 'feasible points', \\\n"
      "     '' index 0 using 1:2 with linespoints pt 7 ps 0.9 lc rgb 'red' title 'non-dominated', \\\n"
      "     '' index 2 using 1:2 with points pt 3 ps 3 lw 2 lc rgb 'blue' title 'start design'{}\n",
      s.name, front.size(), objs[1].name, objs[1].maximise ? " (maximised)" : "",
      reduction ? std::string("wear reduction vs smooth (%)") : objs[0].name + (objs[0].maximise ? " (maximised)" : ""),
      initial_plot);
  write_file_atomic(dir / "pareto.gp", gp);
  std::ostringstream h;
  h << "# generation hypervolume points_evaluated\n";
  for (std::size_t g = 0; g < r.population.hv_history.size(); ++g)
    h << g << ' ' << num(r.population.hv_history[g]) << ' '
      << (g < r.population.evaluations_history.size() ? r.population.evaluations_history[g] : 0) << '\n';
  write_file_atomic(dir / "hypervolume.dat", h.str());
  write_file_atomic(dir / "hypervolume.gp",
                    fmt::format("set terminal pngcairo size 900,600 noenhanced\nset output 'hypervolume.png.tmp'\n"
                                "set title '{}: hypervolume per generation'\nset xlabel 'generation'\n"
                                "set ylabel 'hypervolume'\nset grid\n"
                                "plot 'hypervolume.dat' using 1:2 with linespoints pt 7 title 'non-dominated set so far'\n",
                                s.name));
  for (const char* sc : {"pareto", "hypervolume"}) {
    std::string warning;
    const bool ok = run_gnuplot_file(dir, std::string(sc) + ".gp", &warning);
    if (!ok) r.warnings.push_back(warning);
    // the PNG replaces the last one only when gnuplot finished it
    std::error_code ec;
    const fs::path png = dir / (std::string(sc) + ".png"), tmp = png.string() + ".tmp";
    if (ok && fs::exists(tmp) && fs::file_size(tmp, ec) > 0) fs::rename(tmp, png, ec);
    else fs::remove(tmp, ec);
  }
}

}  // namespace

void add_population_summary(const Study& s, const RunResult& r, nlohmann::json& j) {
  if (!r.population.used) return;
  const auto& p = r.population;
  nlohmann::json names = nlohmann::json::array();
  for (const auto& o : s.optimizer.objectives) names.push_back(o.text());
  j["objectives"] = names;
  j["population"] = s.optimizer.population;
  j["generations"] = p.generations;
  j["evaluations_history"] = p.evaluations_history;
  if (!p.multi_objective) {
    nlohmann::json b = nlohmann::json::array();
    for (double v : p.best_history) b.push_back(jnum(v));
    j["best_history"] = b;
    return;
  }
  nlohmann::json hv = nlohmann::json::array();
  for (double v : p.hv_history) hv.push_back(jnum(v));
  j["hypervolume_history"] = hv;
  j["hypervolume"] = p.hv_history.empty() ? nlohmann::json(nullptr) : jnum(p.hv_history.back());
  j["hv_reference"] = p.hv_reference;
  j["hv_reference_source"] = s.optimizer.hv_reference.empty() ? "initial generation: max + 0.1 (max - min)"
                                                               : "optimizer.hv_reference";
  const auto fr = sorted_front(s, r);
  nlohmann::json front = nlohmann::json::array();
  for (int i : fr) {
    const auto& c = r.candidates[static_cast<std::size_t>(i)];
    front.push_back({{"order", c.order}, {"x", c.x}, {"objectives", c.objectives}});
  }
  j["pareto_front"] = front;
  if (s.optimizer.initial.empty()) return;
  nlohmann::json init = nlohmann::json::array();
  for (const auto& [p, c] : initial_designs(s, r)) {
    nlohmann::json e{{"name", p->name}, {"x", p->x}};
    if (c) {
      e["objectives"] = c->objectives;
      e["status"] = front_status(s, r, fr, *c);
    } else {
      e["objectives"] = nullptr;
      e["status"] = "not evaluated";
    }
    init.push_back(e);
  }
  j["initial_designs"] = init;
}

std::string write_population_outputs(const Study& s, RunResult& r, Evaluator& ev, const fs::path& dir, bool with_plots) {
  if (!r.population.used || !r.population.multi_objective) return {};
  const auto front = sorted_front(s, r);
  std::ostringstream csv;
  for (const auto& v : s.variables) csv << v.name << ',';
  for (std::size_t o = 0; o < s.optimizer.objectives.size(); ++o)
    csv << s.optimizer.objectives[o].name << (o + 1 < s.optimizer.objectives.size() ? "," : "\n");
  const auto exporter = ev.design_export();
  fs::create_directories(dir / "front");
  int k = 0;
  for (int i : front) {
    const auto& c = r.candidates[static_cast<std::size_t>(i)];
    for (const auto& v : s.variables) csv << num(c.x.at(v.name)) << ',';
    for (std::size_t o = 0; o < s.optimizer.objectives.size(); ++o)
      csv << num(value_of(c, s.optimizer.objectives[o].name)) << (o + 1 < s.optimizer.objectives.size() ? "," : "\n");
    toml::table t = resolved_toml(s), b, x, ob;
    for (const auto& [n, v] : c.x) x.insert(n, v);
    for (const auto& [n, v] : c.objectives) ob.insert(n, v);
    b.insert("x", x);
    b.insert("objectives", ob);
    b.insert("objective", c.mean);
    t.insert("best", b);
    const std::string stem = fmt::format("front/point_{:03d}", k++);
    std::ostringstream o;
    o << "# bionicwear: one point of the non-dominated set ([best]); the other tables the resolved study.\n" << t << "\n";
    write_file_atomic(dir / (stem + ".toml"), o.str());
    if (exporter) {
      try {
        exporter(DesignPoint{c.x}, dir / (stem + ".stl"));
      } catch (const std::exception& e) {
        r.warnings.push_back(fmt::format("{}.stl not written: {}", stem, e.what()));
      }
    }
  }
  write_file_atomic(dir / "pareto.csv", csv.str());
  if (with_plots) plots(s, r, dir, front);
  std::ostringstream md;
  md << "## Non-dominated set\n\n" << front.size() << " points (pareto.csv, front/point_NNN.toml"
     << (exporter ? " and .stl" : "") << "). Hypervolume "
     << (r.population.hv_history.empty() ? std::string("n/a") : fmt::format("{:.6g}", r.population.hv_history.back()))
     << " after " << r.population.generations << " generation(s), reference point ["
     << fmt::format("{}", fmt::join(r.population.hv_reference, ", ")) << "] (minimised form).\n\n|";
  for (const auto& v : s.variables) md << ' ' << v.name << " |";
  for (const auto& o : s.optimizer.objectives) md << ' ' << o.text() << " |";
  md << "\n|";
  for (std::size_t i = 0; i < s.variables.size() + s.optimizer.objectives.size(); ++i) md << "---|";
  md << "\n";
  for (int i : front) {
    const auto& c = r.candidates[static_cast<std::size_t>(i)];
    md << '|';
    for (const auto& v : s.variables) md << fmt::format(" {:.6g} |", c.x.at(v.name));
    for (const auto& o : s.optimizer.objectives) md << fmt::format(" {:.6g} |", value_of(c, o.name));
    md << "\n";
  }
  md << "\n";
  if (!s.optimizer.initial.empty()) {
    md << "Initial designs (optimizer.initial, marked in pareto.png):\n\n| design |";
    for (const auto& o : s.optimizer.objectives) md << ' ' << o.text() << " |";
    md << " against the front |\n|---|";
    for (std::size_t i = 0; i < s.optimizer.objectives.size(); ++i) md << "---|";
    md << "---|\n";
    for (const auto& [p, c] : initial_designs(s, r)) {
      md << "| " << p->name << " |";
      for (const auto& o : s.optimizer.objectives)
        md << (c ? fmt::format(" {:.6g} |", value_of(*c, o.name)) : std::string(" – |"));
      md << ' ' << (c ? front_status(s, r, front, *c) : std::string("not evaluated")) << " |\n";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace bionicwear::opt
