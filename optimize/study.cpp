#include "optimize/study.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <random>
#include <set>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/error.hpp"

namespace bionicwear::opt {

// --------------------------------------------------------- linear rules ----
double LinearRule::value(const std::map<std::string, double>& x) const {
  double v = constant;
  for (const auto& [n, c] : coef) v += c * x.at(n);
  return v;
}

namespace {

struct Lin {
  std::map<std::string, double> coef;
  double constant = 0;
};

class RuleParser {
 public:
  RuleParser(const std::string& s, const std::vector<std::string>& names, const std::string& key)
      : s_(s), names_(names), key_(key) {}

  LinearRule parse() {
    Lin lhs = expr();
    skip();
    std::string op;
    if (s_.compare(p_, 2, ">=") == 0 || s_.compare(p_, 2, "<=") == 0) {
      op = s_.substr(p_, 2);
      p_ += 2;
    } else if (p_ < s_.size() && (s_[p_] == '>' || s_[p_] == '<')) {
      op = s_.substr(p_, 1);
      p_ += 1;
    } else {
      fail("expected one of >=, <=, >, < between two linear expressions");
    }
    Lin rhs = expr();
    skip();
    if (p_ != s_.size()) fail("unexpected text after the right-hand side");
    // lhs <= rhs  ->  lhs - rhs <= 0 ; lhs >= rhs -> rhs - lhs <= 0
    const double sign = (op[0] == '<') ? 1.0 : -1.0;
    LinearRule r;
    r.text = s_;
    r.name = s_;
    for (auto& [n, c] : lhs.coef) r.coef[n] += sign * c;
    for (auto& [n, c] : rhs.coef) r.coef[n] -= sign * c;
    r.constant = sign * (lhs.constant - rhs.constant);
    for (auto it = r.coef.begin(); it != r.coef.end();) it = (it->second == 0.0) ? r.coef.erase(it) : std::next(it);
    if (r.coef.empty()) fail("names no variable");
    return r;
  }

 private:
  [[noreturn]] void fail(const std::string& why) { throw bad_value(key_, "\"" + s_ + "\"", "design rule " + why); }
  void skip() {
    while (p_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[p_]))) ++p_;
  }
  // factor: number or identifier; returns true when identifier (name set)
  bool factor(double& num, std::string& name) {
    skip();
    if (p_ >= s_.size()) fail("ends early");
    const char c = s_[p_];
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t q = p_;
      while (q < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[q])) || s_[q] == '_')) ++q;
      name = s_.substr(p_, q - p_);
      p_ = q;
      if (std::find(names_.begin(), names_.end(), name) == names_.end())
        fail(fmt::format("uses {}, which is not a study variable (variables: {})", name, fmt::join(names_, ", ")));
      return true;
    }
    size_t used = 0;
    try {
      num = std::stod(s_.substr(p_), &used);
    } catch (...) {
      fail(fmt::format("cannot read a number or variable at position {}", p_ + 1));
    }
    p_ += used;
    return false;
  }
  void term(Lin& out, double sign) {
    double coef = sign;
    std::string var;
    for (;;) {
      double num = 1;
      std::string name;
      if (factor(num, name)) {
        if (!var.empty()) fail("is not linear (product of two variables)");
        var = name;
      } else {
        coef *= num;
      }
      skip();
      if (p_ < s_.size() && s_[p_] == '*') {
        ++p_;
        continue;
      }
      // implicit product "1.5 a0"
      if (var.empty() && p_ < s_.size() && (std::isalpha(static_cast<unsigned char>(s_[p_])) || s_[p_] == '_')) continue;
      break;
    }
    if (var.empty())
      out.constant += coef;
    else
      out.coef[var] += coef;
  }
  Lin expr() {
    Lin out;
    skip();
    double sign = 1;
    if (p_ < s_.size() && (s_[p_] == '-' || s_[p_] == '+')) {
      sign = s_[p_] == '-' ? -1 : 1;
      ++p_;
    }
    term(out, sign);
    for (;;) {
      skip();
      if (p_ < s_.size() && (s_[p_] == '+' || s_[p_] == '-')) {
        sign = s_[p_] == '-' ? -1 : 1;
        ++p_;
        term(out, sign);
      } else {
        break;
      }
    }
    return out;
  }

  const std::string& s_;
  const std::vector<std::string>& names_;
  const std::string& key_;
  size_t p_ = 0;
};

}  // namespace

LinearRule parse_linear_rule(const std::string& text, const std::vector<std::string>& names, const std::string& key) {
  return RuleParser(text, names, key).parse();
}

std::vector<LinearRule> merge_design_rules(const std::vector<NamedRule>& design, const std::vector<LinearRule>& study,
                                           const std::vector<std::string>& names) {
  std::vector<LinearRule> out;
  for (const auto& d : design) {
    LinearRule r = parse_linear_rule(d.expression, names, "design rule " + d.name);
    r.name = d.name;
    out.push_back(std::move(r));
  }
  const std::size_t n_design = out.size();
  for (std::size_t i = 0; i < study.size(); ++i) {
    const LinearRule& r = study[i];
    std::size_t k = 0;
    while (k < n_design && out[k].coef != r.coef) ++k;
    if (k == n_design) {
      out.push_back(r);
      continue;
    }
    const double tol = 1e-12 * std::max(1.0, std::abs(out[k].constant));
    if (r.constant < out[k].constant - tol)
      throw bad_value(fmt::format("constraints.design_rules[{}]", i), "\"" + r.text + "\"",
                      fmt::format("looser than the design rule \"{}\" ({}), which the design enforces anyway: "
                                  "remove it (a study may only add or tighten rules)",
                                  out[k].text, out[k].name));
    if (r.constant > out[k].constant + tol) out[k] = r;  // tightened: the study's bound applies
  }
  return out;
}

// --------------------------------------------------------------- study ----
std::vector<std::string> Study::variable_names() const {
  std::vector<std::string> v;
  for (const auto& x : variables) v.push_back(x.name);
  return v;
}

const Variable* Study::variable(const std::string& n) const {
  for (const auto& v : variables)
    if (v.name == n) return &v;
  return nullptr;
}

const std::vector<std::string>& known_algorithms() {
  static const std::vector<std::string> a{"LN_COBYLA",   "LN_BOBYQA",  "LN_SBPLX", "LN_NELDERMEAD",
                                          "GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "G_MLSL_LDS",
                                          "pagmo:nsga2", "pagmo:pso_gen", "pagmo:gaco"};
  return a;
}

bool is_pagmo_algorithm(const std::string& name) { return name.rfind("pagmo:", 0) == 0; }
bool is_multi_objective_algorithm(const std::string& name) { return name == "pagmo:nsga2"; }

namespace {

/// [[optimizer.initial]]: named designs of the initial generation (pagmo
/// only), each variable given or at its start, inside the bounds; with the
/// start design they must fit in the population.
void read_initial_points(Study& s, TomlReader& ok) {
  auto& o = s.optimizer;
  o.initial.clear();
  std::vector<TomlReader> tabs = ok.tables("initial");
  if (tabs.empty()) return;
  require(is_pagmo_algorithm(o.algorithm), "optimizer.initial", fmt::format("{} design(s)", tabs.size()),
          fmt::format("only population algorithms (pagmo:*) take initial designs, not {}", o.algorithm));
  const bool all_start = has_start_design(s);
  const std::size_t room = static_cast<std::size_t>(o.population) - (all_start ? 1 : 0);
  require(tabs.size() <= room, "optimizer.initial", fmt::format("{} design(s)", tabs.size()),
          fmt::format("at most {} fit in the initial generation (population {}{})", room, o.population,
                      all_start ? ", the start design first" : ""));
  for (auto& t : tabs) {
    InitialPoint p;
    p.name = t.required_string("name");
    t.require(!p.name.empty(), "name", "\"\"", "must name the design");
    for (const auto& q : o.initial) t.require(q.name != p.name, "name", p.name, "names two initial designs");
    if (const toml::table* tt = t.table())
      for (auto&& [k, node] : *tt) {
        const std::string key(k.str());
        t.require(key == "name" || s.variable(key), key, toml_text(&node),
                  fmt::format("not a study variable (variables: {})", fmt::join(s.variable_names(), ", ")));
      }
    for (const auto& v : s.variables) {
      if (auto x = t.number(v.name)) {
        t.require(*x >= v.lower && *x <= v.upper, v.name, *x,
                  fmt::format("outside the bounds [{}, {}] of variables.{}", v.lower, v.upper, v.name));
        p.x[v.name] = *x;
      } else {
        t.require(v.start.has_value(), v.name, "(missing)",
                  fmt::format("give a value: variables.{} has no start to take", v.name));
        p.x[v.name] = *v.start;
      }
    }
    // Evaluated as given: a value that the grid would snap is another design.
    const auto snapped = snap_point(s, p.x);
    for (const auto& v : s.variables)
      if (auto x = t.number(v.name))
        t.require(std::abs(snapped.at(v.name) - *x) <= 1e-9 * std::max(1.0, std::abs(*x)), v.name, *x,
                  fmt::format("not on the manufacturing grid of variables.{} (multiples of {})", v.name, v.grid()));
    for (const auto& r : s.rules)
      t.require(r.value(p.x) <= kFeasTol, "name", p.name, fmt::format("breaks the design rule \"{}\"", r.text));
    t.finish();
    o.initial.push_back(std::move(p));
  }
}

/// optimizer.population / generations / objectives / hv_reference: the
/// pagmo rules, and the objectives checked against what the model reports.
void resolve_population_settings(Study& s, TomlReader& ok, const Evaluator& ev) {
  auto& o = s.optimizer;
  const bool pagmo = is_pagmo_algorithm(o.algorithm);
  if (pagmo) {
    const std::string alg = o.algorithm;
    if (o.population == 0) o.population = alg == "pagmo:nsga2" ? 40 : 20;
    if (alg == "pagmo:nsga2")
      require(o.population >= 5 && o.population % 4 == 0, "optimizer.population", o.population,
              "pagmo:nsga2 needs a population >= 5 and a multiple of 4");
    else
      require(o.population >= 2, "optimizer.population", o.population, alg + " needs a population >= 2");
  }
  o.generations = static_cast<int>(ok.integer("generations", 0));
  require(o.generations >= 0, "optimizer.generations", o.generations, "must be >= 0 (0: from max_evals)");
  if (pagmo && o.generations == 0) o.generations = std::max(1, o.max_evals / o.population - 1);
  std::vector<std::string> known{"wear"};
  if (ev.has_throughput()) known.push_back("throughput_ratio");
  for (const auto& n : ev.objective_names()) known.push_back(n);
  std::vector<std::string> names;
  if (const toml::node* n = ok.get("objectives")) {
    const toml::array* a = n->as_array();
    if (!a || a->empty()) throw bad_value("optimizer.objectives", toml_text(n), "must be a non-empty array of names");
    for (const auto& e : *a) {
      auto v = e.value<std::string>();
      if (!v || !e.is_string()) throw bad_value("optimizer.objectives", toml_text(n), "must be an array of strings");
      names.push_back(*v);
    }
  } else if (!ev.objective_names().empty() && s.objective == "expression") {
    names = ev.objective_names();
  } else {
    names = {"wear"};
  }
  o.objectives.clear();
  for (const auto& text : names) {
    ObjectiveSpec spec;
    spec.name = text;
    if (text.rfind("max:", 0) == 0 || text.rfind("min:", 0) == 0) {
      spec.name = text.substr(4);
      spec.maximise = text[1] == 'a';
    } else {
      spec.maximise = text == "throughput_ratio";
    }
    require(std::find(known.begin(), known.end(), spec.name) != known.end(), "optimizer.objectives", text,
            fmt::format("unknown objective for {} (known: {}; prefix max: or min: to choose the sense)", s.objective,
                        fmt::join(known, ", ")));
    for (const auto& other : o.objectives)
      require(other.name != spec.name, "optimizer.objectives", text, "names an objective twice");
    o.objectives.push_back(spec);
  }
  const std::size_t m = o.objectives.size();
  if (is_multi_objective_algorithm(o.algorithm))
    require(m >= 2, "optimizer.algorithm", o.algorithm,
            fmt::format("is multi-objective but the study has {} objective ({}): give optimizer.objectives two or more",
                        m, o.objectives.front().text()));
  else
    require(m == 1, "optimizer.algorithm", o.algorithm,
            fmt::format("optimises one objective but the study has {} (optimizer.objectives): use pagmo:nsga2", m));
  o.hv_reference = ok.numbers("hv_reference", {});
  if (!o.hv_reference.empty())
    require(o.hv_reference.size() == m, "optimizer.hv_reference", fmt::format("{}", o.hv_reference),
            fmt::format("needs one entry per objective ({})", m));
  read_initial_points(s, ok);
}

}  // namespace

Study load_study(const std::filesystem::path& file, const std::string& command) {
  return parse_study(parse_toml_file(file), file, command);
}

namespace {
/// The most points a sweep may declare: each is a DEM case or more.
constexpr double kMaxSweepPoints = 1e5;

/// Levels (and base values) inside the declared bounds; the grid's size
/// bounded before any point is built.
void check_sweep_levels(const SweepSettings& sw, const std::vector<Variable>& declared) {
  auto check = [&](const std::string& key, const std::string& name, double v) {
    for (const auto& var : declared)
      if (var.name == name)
        require(v >= var.lower && v <= var.upper, key, v,
                fmt::format("outside the declared bounds [{}, {}] of variables.{}", var.lower, var.upper, name));
  };
  double points = 1.0;
  for (const auto& [n, vals] : sw.levels) {
    for (std::size_t i = 0; i < vals.size(); ++i) check(fmt::format("sweep.levels.{}[{}]", n, i), n, vals[i]);
    points = sw.mode == "factorial" ? points * static_cast<double>(vals.size()) : points + static_cast<double>(vals.size());
  }
  for (const auto& [n, v] : sw.base) check("sweep.base." + n, n, v);
  require(points <= kMaxSweepPoints, "sweep.levels", fmt::format("{:.0f} points ({})", points, sw.mode),
          fmt::format("a sweep holds at most {:.0f} points", kMaxSweepPoints));
}
}  // namespace

namespace {

/// [study]: name, objective, seed.
void read_study_section(Study& s, TomlReader st) {
  s.name = st.string("name", s.file.stem().string());
  s.objective = st.string("objective", "");
  st.require(!s.objective.empty(), "objective", "(missing)", "every study names its objective");
  const std::int64_t seed = st.integer("seed", 1);
  st.require(seed >= 0, "seed", seed, "must be >= 0");
  s.seed = static_cast<std::uint64_t>(seed);
  st.string("description", "");
  st.string("file", "");  // written into best.toml's resolved study
  st.finish();
}

/// One [variables.NAME] table.
Variable read_variable(const std::string& name, TomlReader kc) {
  Variable var;
  var.name = name;
  const auto lo = kc.number("lower"), hi = kc.number("upper");
  kc.require(lo.has_value(), "lower", "(missing)", "every variable needs bounds");
  kc.require(hi.has_value(), "upper", "(missing)", "every variable needs bounds");
  var.lower = *lo;
  var.upper = *hi;
  kc.require(var.lower <= var.upper, "lower", var.lower, fmt::format("rule lower <= upper (upper = {})", var.upper));
  var.start = kc.number("start");
  var.step = kc.number("step", 0.0);
  kc.require(var.step >= 0, "step", var.step, "must be >= 0 (0 = continuous)");
  var.integer = kc.boolean("integer", false);
  kc.finish();
  const double g = var.grid();
  if (g > 0) {
    const double first = std::ceil(var.lower / g - 1e-9) * g;
    kc.require(first <= var.upper + 1e-9 * std::max(1.0, std::abs(var.upper)), "step", g,
               fmt::format("no grid point in [{}, {}]", var.lower, var.upper));
  }
  if (var.start)
    kc.require(*var.start >= var.lower && *var.start <= var.upper, "start", *var.start,
               fmt::format("infeasible start: outside [{}, {}]", var.lower, var.upper));
  return var;
}

/// [variables]: a sweep reads it when the file declares it (a file may
/// serve both commands): its levels must then lie inside the declared bounds.
void read_variables(Study& s, TomlReader vars) {
  if (s.command == "optimize")
    vars.require(vars.present() && !vars.table()->empty(), "", "(none)",
                 "an optimisation study declares at least one [variables.NAME]");
  if (!vars.present()) return;
  for (auto&& [k, v] : *vars.table()) {
    const std::string name(k.str());
    if (!v.is_table()) throw vars.error(name, toml_text(&v), "must be a table {lower, upper, ...}");
    s.variables.push_back(read_variable(name, vars.table(name)));
  }
}

/// [sweep]: mode, base values and levels.
void read_sweep(Study& s, TomlReader kc) {
  if (!kc.present()) return;
  s.sweep.mode = kc.string("mode", "oat");
  kc.require(s.sweep.mode == "oat" || s.sweep.mode == "factorial", "mode", s.sweep.mode,
             "must be \"oat\" or \"factorial\"");
  TomlReader bk = kc.table("base");
  if (bk.present())
    for (auto&& [k, v] : *bk.table()) s.sweep.base[std::string(k.str())] = bk.required_number(std::string(k.str()));
  TomlReader lk = kc.table("levels");
  if (lk.present())
    for (auto&& [k, v] : *lk.table()) {
      const std::string n(k.str());
      auto vals = lk.numbers(n, {});
      lk.require(!vals.empty(), n, "[]", "needs at least one level");
      s.sweep.levels.emplace_back(n, vals);
    }
  kc.finish();
}

/// A sweep's variables: one per factor, spanning its levels and base value.
void sweep_variables(Study& s) {
  const std::vector<Variable> declared = std::move(s.variables);
  s.variables.clear();
  require(!s.sweep.levels.empty(), "sweep.levels", "(none)", "a sweep study declares [sweep.levels]");
  check_sweep_levels(s.sweep, declared);
  if (s.sweep.mode == "oat")
    for (const auto& [n, vals] : s.sweep.levels)
      require(s.sweep.base.count(n) == 1, "sweep.base." + n, "(missing)",
              "one-factor-at-a-time needs a base value for every factor");
  for (const auto& [n, v] : s.sweep.base) {
    bool found = false;
    for (const auto& [m, vals] : s.sweep.levels) found |= (m == n);
    if (!found) {
      // A base value for a variable held constant: a variable with one level.
      s.sweep.levels.emplace_back(n, std::vector<double>{v});
    }
  }
  for (const auto& [n, vals] : s.sweep.levels) {
    Variable var;
    var.name = n;
    var.lower = *std::min_element(vals.begin(), vals.end());
    var.upper = *std::max_element(vals.begin(), vals.end());
    if (s.sweep.base.count(n)) {
      var.lower = std::min(var.lower, s.sweep.base[n]);
      var.upper = std::max(var.upper, s.sweep.base[n]);
    }
    s.variables.push_back(var);
  }
}

/// [constraints]: the study's design rules and the model constraints.
void read_constraints(Study& s, TomlReader ck) {
  const auto rules = ck.strings("design_rules", {});
  for (std::size_t i = 0; i < rules.size(); ++i)
    s.rules.push_back(parse_linear_rule(rules[i], s.variable_names(), ck.path(fmt::format("design_rules[{}]", i))));
  s.throughput_constraint = ck.boolean("throughput", true);
  s.throughput_tol = ck.number("throughput_tol", 0.02, NumberRange::half_open(0, 1));
  s.blockage_constraint = ck.boolean("blockage", false);
  s.blockage_tol = ck.number("blockage_tol", s.throughput_tol, NumberRange::half_open(0, 1));
  ck.finish();
}

/// [noise]: replicates and the noise model of the ranking.
void read_noise(NoiseSettings& n, TomlReader nk) {
  n.replicates = static_cast<int>(nk.integer("replicates", 1));
  nk.require(n.replicates >= 1 && n.replicates <= 1000, "replicates", n.replicates, "must lie in [1, 1000]");
  n.sigma = nk.number("sigma");
  if (n.sigma) nk.require(*n.sigma >= 0, "sigma", *n.sigma, "must be >= 0");
  n.k_sigma = nk.number("k_sigma", 2.0, NumberRange::non_negative());
  n.ftol_sigma = nk.number("ftol_sigma", 1.0, NumberRange::non_negative());
  n.reevaluate_top = static_cast<int>(nk.integer("reevaluate_top", 3));
  nk.require(n.reevaluate_top >= 0, "reevaluate_top", n.reevaluate_top, "must be >= 0");
  n.reevaluate_replicates = static_cast<int>(nk.integer("reevaluate_replicates", 0));
  nk.require(n.reevaluate_replicates >= 0, "reevaluate_replicates", n.reevaluate_replicates, "must be >= 0");
  nk.finish();
}

/// [optimizer]: the algorithm and its stopping rules (the population
/// settings are read once the model is known: resolve_population_settings).
void read_optimizer(OptimizerSettings& o, TomlReader& ok) {
  const auto& algs = known_algorithms();
  o.algorithm = ok.string("algorithm", o.algorithm);
  ok.require(std::find(algs.begin(), algs.end(), o.algorithm) != algs.end(), "algorithm", o.algorithm,
             fmt::format("unknown algorithm (known: {})", fmt::join(algs, ", ")));
  o.local_algorithm = ok.string("local_algorithm", o.local_algorithm);
  ok.require(o.local_algorithm.rfind("LN_", 0) == 0 && std::find(algs.begin(), algs.end(), o.local_algorithm) != algs.end(),
             "local_algorithm", o.local_algorithm,
             "must be a local derivative-free algorithm (LN_COBYLA, LN_BOBYQA, LN_SBPLX, LN_NELDERMEAD)");
  o.polish = ok.boolean("polish", o.polish);
  o.polish_fraction = ok.number("polish_fraction", o.polish_fraction, NumberRange::open(0, 1));
  o.constraint_handling = ok.string("constraint_handling", o.constraint_handling);
  ok.require(o.constraint_handling == "auto" || o.constraint_handling == "auglag" || o.constraint_handling == "penalty",
             "constraint_handling", o.constraint_handling, "must be \"auto\", \"auglag\" or \"penalty\"");
  o.penalty_weight = ok.number("penalty_weight", o.penalty_weight, NumberRange::positive());
  o.max_evals = static_cast<int>(ok.integer("max_evals", o.max_evals));
  ok.require(o.max_evals >= 1, "max_evals", o.max_evals, "must be >= 1");
  o.max_time_s = ok.number("max_time_s", o.max_time_s);
  ok.require(o.max_time_s >= 0, "max_time_s", o.max_time_s, "must be >= 0 (0 = no limit)");
  o.xtol_rel = ok.number("xtol_rel", o.xtol_rel, NumberRange::non_negative());
  o.ftol_rel = ok.number("ftol_rel", o.ftol_rel, NumberRange::non_negative());
  o.ftol_abs = ok.number("ftol_abs", o.ftol_abs, NumberRange::non_negative());
  o.initial_step = ok.number("initial_step", o.initial_step);
  ok.require(o.initial_step > 0 && o.initial_step <= 1, "initial_step", o.initial_step,
             "fraction of the range, must lie in (0, 1]");
  o.population = static_cast<int>(ok.integer("population", 0));
  ok.require(o.population >= 0, "population", o.population, "must be >= 0");
}

/// Reads every section of a study table; the evaluator checks come after.
Study read_study(const toml::table& t, const std::filesystem::path& file, const std::string& command) {
  Study s;
  s.file = file;
  s.command = command;
  TomlReader root(&t, file.string());
  // "best" is what best.toml adds to the resolved study: a best.toml can be
  // run again as a study (the [best] table is ignored).
  root.expect_keys({"study", "objective", "variables", "constraints", "noise", "optimizer", "sweep", "best"});
  read_study_section(s, root.table("study"));
  if (const TomlReader o = root.table("objective"); o.present()) s.objective_table = *o.table();
  read_variables(s, root.table("variables"));
  read_sweep(s, root.table("sweep"));
  if (command == "sweep") sweep_variables(s);
  read_constraints(s, root.table("constraints"));
  read_noise(s.noise, root.table("noise"));
  (void)root.table("best");
  return s;
}

}  // namespace

Study parse_study(const toml::table& t, const std::filesystem::path& file, const std::string& command) {
  return in_file(file.string(), [&] {
    Study s = read_study(t, file, command);
    TomlReader root(&t, file.string());
    TomlReader ok = root.table("optimizer");
    read_optimizer(s.optimizer, ok);
    // The study's own sanity: the objective and its keys, allowed variables.
    const auto ev = make_study_evaluator(s);
    s.rules = merge_design_rules(ev->design_rules(s.variable_names()), s.rules, s.variable_names());
    if (s.blockage_constraint && !ev->has_blockage())
      throw bad_value("constraints.blockage", "true",
                      fmt::format("objective {} does not report blockage (the chute objectives do)", s.objective));
    if (command == "optimize") {
      resolve_population_settings(s, ok, *ev);
    } else {
      for (const char* k : {"generations", "objectives", "hv_reference", "initial"}) (void)ok.get(k);  // a file may serve both commands
    }
    ok.finish();
    if (command == "optimize") (void)start_point(s);
    return s;
  });
}

std::unique_ptr<Evaluator> make_study_evaluator(const Study& s) {
  TomlReader kc(&s.objective_table, s.file.string(), "objective");
  ObjectiveConfig cfg;
  cfg.name = s.objective;
  cfg.table = &s.objective_table;
  cfg.keys = &kc;
  cfg.variables = s.variable_names();
  cfg.study_dir = s.file.has_parent_path() ? s.file.parent_path() : std::filesystem::path(".");
  cfg.blockage = s.blockage_constraint;
  cfg.blockage_tol = s.blockage_tol;
  return make_evaluator(cfg);
}

// ------------------------------------------------------------ geometry ----
std::map<std::string, double> snap_point(const Study& s, const std::map<std::string, double>& x) {
  std::map<std::string, double> out;
  for (const auto& v : s.variables) {
    double val = x.at(v.name);
    const double g = v.grid();
    if (g > 0) {
      double k = std::round(val / g);
      const double eps = 1e-9 * std::max(1.0, std::abs(v.upper));
      if (k * g > v.upper + eps) k -= 1;
      if (k * g < v.lower - eps) k += 1;
      val = k * g;
      if (std::abs(val) < 1e-12) val = 0;  // no "-0"
    }
    // Sweeps take levels as given; the optimiser's box is enforced.
    if (s.command == "optimize") val = std::clamp(val, v.lower, v.upper);
    out[v.name] = val;
  }
  return out;
}

double rule_violation(const Study& s, const std::map<std::string, double>& x) {
  double worst = 0;
  for (const auto& r : s.rules) worst = std::max(worst, r.value(x));
  return worst;
}

double bound_violation(const Study& s, const std::map<std::string, double>& x) {
  double worst = 0;
  for (const auto& v : s.variables) {
    const double xv = x.at(v.name);
    worst = std::max({worst, v.lower - xv, xv - v.upper});
  }
  return worst;
}

namespace {

std::map<std::string, double> to_map(const Study& s, const double* x) {
  std::map<std::string, double> m;
  for (size_t i = 0; i < s.variables.size(); ++i) m[s.variables[i].name] = x[i];
  return m;
}

double sq_violation(unsigned n, const double* x, double*, void* data) {
  const Study& s = *static_cast<const Study*>(data);
  (void)n;
  auto m = to_map(s, x);
  double v = 0;
  for (const auto& r : s.rules) v += std::pow(std::max(0.0, r.value(m)), 2);
  return v;
}
}  // namespace

std::map<std::string, double> find_feasible_point(const Study& s) {
  const size_t n = s.variables.size();
  auto ok = [&](const std::map<std::string, double>& m) { return rule_violation(s, m) <= kFeasTol; };
  std::vector<double> x(n);
  // centre
  for (size_t i = 0; i < n; ++i) x[i] = 0.5 * (s.variables[i].lower + s.variables[i].upper);
  if (auto m = snap_point(s, to_map(s, x.data())); ok(m)) return m;
  // corners (up to 2^12)
  if (n <= 12) {
    for (unsigned mask = 0; mask < (1u << n); ++mask) {
      for (size_t i = 0; i < n; ++i) x[i] = (mask >> i & 1u) ? s.variables[i].upper : s.variables[i].lower;
      if (auto m = snap_point(s, to_map(s, x.data())); ok(m)) return m;
    }
  }
  // random samples
  std::mt19937_64 rng(12345);
  for (int k = 0; k < 2000; ++k) {
    for (size_t i = 0; i < n; ++i)
      x[i] = std::uniform_real_distribution<double>(s.variables[i].lower, s.variables[i].upper)(rng);
    if (auto m = snap_point(s, to_map(s, x.data())); ok(m)) return m;
  }
  // a small NLopt solve: minimise the squared violation over the box
  nlopt_opt o = nlopt_create(NLOPT_LN_SBPLX, static_cast<unsigned>(n));
  std::vector<double> lb(n), ub(n);
  for (size_t i = 0; i < n; ++i) {
    lb[i] = s.variables[i].lower;
    ub[i] = s.variables[i].upper;
    x[i] = 0.5 * (lb[i] + ub[i]);
  }
  nlopt_set_lower_bounds(o, lb.data());
  nlopt_set_upper_bounds(o, ub.data());
  nlopt_set_min_objective(o, sq_violation, const_cast<Study*>(&s));
  nlopt_set_maxeval(o, 20000);
  nlopt_set_stopval(o, 0.0);
  double f = 0;
  nlopt_optimize(o, x.data(), &f);
  nlopt_destroy(o);
  auto m = snap_point(s, to_map(s, x.data()));
  if (ok(m)) return m;
  std::vector<std::string> rules;
  for (const auto& r : s.rules) rules.push_back("\"" + r.text + "\"");
  std::vector<std::string> box;
  for (const auto& v : s.variables) box.push_back(fmt::format("{} in [{}, {}]", v.name, v.lower, v.upper));
  throw bad_value("constraints.design_rules", fmt::format("[{}]", fmt::join(rules, ", ")),
                  fmt::format("no design within the bounds ({}) satisfies every rule (smallest violation {:.3g})",
                              fmt::join(box, ", "), rule_violation(s, m)));
}

bool has_start_design(const Study& s) {
  return std::all_of(s.variables.begin(), s.variables.end(), [](const Variable& v) { return v.start.has_value(); });
}

std::map<std::string, double> start_point(const Study& s) {
  const bool all = has_start_design(s);
  const auto feasible = find_feasible_point(s);  // also: the box admits a design at all
  if (all) {
    std::map<std::string, double> m;
    for (const auto& v : s.variables) m[v.name] = *v.start;
    m = snap_point(s, m);
    for (const auto& r : s.rules) {
      const double viol = r.value(m);
      if (viol > kFeasTol) {
        std::vector<std::string> parts;
        for (const auto& [k, val] : m) parts.push_back(fmt::format("{} = {}", k, val));
        throw bad_value("variables.*.start", fmt::format("{{{}}}", fmt::join(parts, ", ")),
                        fmt::format("infeasible start: violates design rule \"{}\" by {:.3g}", r.text, viol));
      }
    }
    return m;
  }
  for (const auto& v : s.variables)
    if (v.start) {
      // Partial starts: fill the rest with the box centre, then check.
      std::map<std::string, double> m;
      for (const auto& w : s.variables) m[w.name] = w.start.value_or(0.5 * (w.lower + w.upper));
      m = snap_point(s, m);
      if (rule_violation(s, m) <= kFeasTol) return m;
      throw bad_value("variables." + v.name + ".start", *v.start,
                      "infeasible start: with the other variables at the box centre a design rule is violated");
    }
  return feasible;
}

// ------------------------------------------------------------- resolved ----
toml::table resolved_toml(const Study& s) {
  toml::table t;
  t.insert("study", toml::table{{"name", s.name}, {"objective", s.objective}, {"seed", static_cast<std::int64_t>(s.seed)},
                                {"file", s.file.string()}});
  t.insert("objective", s.objective_table);
  toml::table vars;
  for (const auto& v : s.variables) {
    toml::table vt{{"lower", v.lower}, {"upper", v.upper}, {"step", v.step}, {"integer", v.integer}};
    if (v.start) vt.insert("start", *v.start);
    vars.insert(v.name, vt);
  }
  t.insert("variables", vars);
  toml::array rules;
  for (const auto& r : s.rules) rules.push_back(r.text);
  t.insert("constraints", toml::table{{"design_rules", rules}, {"throughput", s.throughput_constraint},
                                      {"throughput_tol", s.throughput_tol},
                                      {"blockage", s.blockage_constraint}, {"blockage_tol", s.blockage_tol}});
  toml::table nt{{"replicates", s.noise.replicates}, {"k_sigma", s.noise.k_sigma}, {"ftol_sigma", s.noise.ftol_sigma},
                 {"reevaluate_top", s.noise.reevaluate_top}, {"reevaluate_replicates", s.noise.reevaluate_replicates}};
  if (s.noise.sigma) nt.insert("sigma", *s.noise.sigma);
  t.insert("noise", nt);
  const auto& o = s.optimizer;
  if (s.command == "optimize")
    t.insert("optimizer", toml::table{{"algorithm", o.algorithm}, {"local_algorithm", o.local_algorithm},
                                      {"constraint_handling", o.constraint_handling},
                                      {"polish", o.polish}, {"polish_fraction", o.polish_fraction}, {"penalty_weight", o.penalty_weight},
                                      {"max_evals", o.max_evals}, {"max_time_s", o.max_time_s}, {"xtol_rel", o.xtol_rel},
                                      {"ftol_rel", o.ftol_rel}, {"ftol_abs", o.ftol_abs}, {"initial_step", o.initial_step},
                                      {"population", o.population}, {"generations", o.generations}});
  if (s.command == "optimize") {
    toml::array objs, ref;
    for (const auto& spec : o.objectives) objs.push_back(spec.text());
    for (double v : o.hv_reference) ref.push_back(v);
    auto* ot = t["optimizer"].as_table();
    ot->insert("objectives", objs);
    if (!ref.empty()) ot->insert("hv_reference", ref);
    if (!o.initial.empty()) {
      toml::array init;
      for (const auto& p : o.initial) {
        toml::table it{{"name", p.name}};
        for (const auto& [n, v] : p.x) it.insert(n, v);
        init.push_back(it);
      }
      ot->insert("initial", init);
    }
  }
  if (s.command == "sweep") {
    toml::table base, levels;
    for (const auto& [k, v] : s.sweep.base) base.insert(k, v);
    for (const auto& [k, vals] : s.sweep.levels) {
      toml::array a;
      for (double v : vals) a.push_back(v);
      levels.insert(k, a);
    }
    t.insert("sweep", toml::table{{"mode", s.sweep.mode}, {"base", base}, {"levels", levels}});
  }
  return t;
}

}  // namespace bionicwear::opt
