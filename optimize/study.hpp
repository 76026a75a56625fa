#pragma once
// Optimisation / sweep study files (TOML) parsed into typed, validated
// structs.  Layout (all sections optional except as noted; every unknown
// key is an InputError naming it):
//
//   [study]       name, objective (required, registry name), seed (1)
//   [objective]   options of the evaluator (see its factory)
//   [variables.NAME]  lower, upper (required), start, step (manufacturing
//                 grid, 0 = continuous), integer (false)      -- optimize
//   [constraints] design_rules = ["c0 >= 2*a0 + 1"] (added to the model's
//                 own design rules: merge_design_rules),
//                 throughput = true, throughput_tol = 0.02,
//                 blockage = false, blockage_tol (= throughput_tol)
//   [noise]       replicates (1), sigma (estimated if absent), k_sigma (2),
//                 ftol_sigma (1), reevaluate_top (3), reevaluate_replicates (0)
//   [optimizer]   algorithm ("LN_COBYLA"), local_algorithm ("LN_COBYLA"),
//                 polish (true), polish_fraction (0.2),
//                 constraint_handling ("auto" | "auglag" | "penalty"),
//                 penalty_weight (1e3), max_evals (200), max_time_s (0 = none),
//                 xtol_rel (1e-4), ftol_rel (0), ftol_abs (0),
//                 initial_step (0.1 of the range), population (0 = NLopt default),
//                 generations, objectives, hv_reference   -- pagmo: see
//                 optimize/population.hpp and docs/optimize-population.md
//   [sweep]       mode ("oat" | "factorial"), [sweep.base] NAME = value,
//                 [sweep.levels] NAME = [v1, v2, ...]            -- sweep
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "optimize/evaluator.hpp"

namespace bionicwear::opt {

struct Variable {
  std::string name;
  double lower = 0, upper = 0;
  std::optional<double> start;
  double step = 0;       ///< manufacturing grid (grid origin 0); 0: continuous
  bool integer = false;  ///< integer-valued (grid step 1 unless step > 1)
  double grid() const { return integer ? std::max(step, 1.0) : step; }
};

/// A linear design rule normalised to  sum coef_i x_i + constant <= 0.
/// Strict inequalities ("b0 < 3") are enforced in their closure (b0 <= 3).
struct LinearRule {
  std::string text;
  std::string name;  ///< what reports call it: the text, or the design's name for a design rule
  std::map<std::string, double> coef;
  double constant = 0;
  double value(const std::map<std::string, double>& x) const;  ///< <= 0 when satisfied
};

/// Parses "a0 >= b0", "2*a0 - b0 <= 3.5", "c0 > 1.5 a0"; `key` names the
/// study key for errors.  Every identifier must be in `names`.
LinearRule parse_linear_rule(const std::string& text, const std::vector<std::string>& names, const std::string& key);

/// The rules a study enforces: the model's design rules (Evaluator::
/// design_rules, in their order), then the study's own.  A study rule with
/// the same coefficients as a design rule restates it: equal, it is dropped
/// (harmless); tighter (say "c0 >= 2*a0 + 1" for the design's "c0 > 2*a0"),
/// it takes the design rule's place; looser, it is an InputError naming
/// both.  `study` holds constraints.design_rules in file order.
std::vector<LinearRule> merge_design_rules(const std::vector<NamedRule>& design, const std::vector<LinearRule>& study,
                                           const std::vector<std::string>& names);

struct NoiseSettings {
  int replicates = 1;
  std::optional<double> sigma;
  double k_sigma = 2.0;
  double ftol_sigma = 1.0;
  int reevaluate_top = 3;
  int reevaluate_replicates = 0;
};

/// One objective of a (multi-objective) study: "wear" (the model's
/// objective), "throughput_ratio" (throughput / smooth throughput), or a
/// name the model reports (Evaluator::objective_names(): holdup,
/// exit_speed, an expression study's f1, f2, ...).  Written "max:NAME" /
/// "min:NAME"; without a prefix throughput_ratio is maximised, all others
/// minimised.
struct ObjectiveSpec {
  std::string name;
  bool maximise = false;
  std::string text() const { return (maximise ? "max:" : "min:") + name; }
};

/// A named design placed in a population algorithm's initial generation
/// (optimizer.initial): a reference design, e.g. one of the thesis's groups,
/// evaluated with the rest and marked in pareto.png and the report.
struct InitialPoint {
  std::string name;
  std::map<std::string, double> x;  ///< every study variable (unnamed ones at their start)
};

struct OptimizerSettings {
  std::string algorithm = "LN_COBYLA";
  std::string local_algorithm = "LN_COBYLA";  ///< MLSL's local search and the polish
  bool polish = true;            ///< global algorithms: finish with local_algorithm from the best point
  double polish_fraction = 0.2;  ///< share of max_evals (the study's, not --max-evals) kept for the polish
  std::string constraint_handling = "auto";
  double penalty_weight = 1e3;
  int max_evals = 200;
  double max_time_s = 0;
  double xtol_rel = 1e-4, ftol_rel = 0, ftol_abs = 0;
  double initial_step = 0.1;
  int population = 0;  ///< NLopt: its population; pagmo: individuals per generation (0: algorithm default)
  int generations = 0;  ///< pagmo: generations after the initial population (0: from max_evals)
  std::vector<ObjectiveSpec> objectives;  ///< resolved: never empty for optimize
  std::vector<double> hv_reference;       ///< hypervolume reference point (empty: from the first generation)
  std::vector<InitialPoint> initial;      ///< pagmo: designs of the initial generation after the start design
};

struct SweepSettings {
  std::string mode = "oat";
  std::map<std::string, double> base;
  std::vector<std::pair<std::string, std::vector<double>>> levels;
};

struct Study {
  std::filesystem::path file;
  std::string command;  ///< "optimize" or "sweep"
  std::string name;
  std::string objective;
  std::uint64_t seed = 1;
  toml::table objective_table;
  std::vector<Variable> variables;  ///< optimize: declared; sweep: from [sweep.levels]
  std::vector<LinearRule> rules;
  bool throughput_constraint = true;
  double throughput_tol = 0.02;
  bool blockage_constraint = false;  ///< constraints.blockage (models with has_blockage())
  double blockage_tol = 0.02;        ///< constraints.blockage_tol (default: throughput_tol)
  NoiseSettings noise;
  OptimizerSettings optimizer;
  SweepSettings sweep;

  std::vector<std::string> variable_names() const;
  const Variable* variable(const std::string& n) const;
};

/// Algorithm names accepted in optimizer.algorithm / local_algorithm.
const std::vector<std::string>& known_algorithms();
/// "pagmo:..." algorithms (population based, batch evaluated).
bool is_pagmo_algorithm(const std::string& name);
/// Algorithms that optimise several objectives at once (pagmo:nsga2).
bool is_multi_objective_algorithm(const std::string& name);

/// Reads and validates a study for `command` ("optimize" | "sweep").
/// Throws InputError naming key, value and rule.  Does not evaluate.
Study load_study(const std::filesystem::path& file, const std::string& command);
Study parse_study(const toml::table& t, const std::filesystem::path& file, const std::string& command);

/// Builds the study's evaluator (strict key checking of [objective]).
std::unique_ptr<Evaluator> make_study_evaluator(const Study& s);

/// Snaps a point to the manufacturing grid and the bounds.
std::map<std::string, double> snap_point(const Study& s, const std::map<std::string, double>& x);
/// A design rule or constraint holds at a point when its violation is at
/// most this (rounding of the rules' coefficients).
constexpr double kFeasTol = 1e-9;
/// Largest design-rule violation (0 when all rules hold).
double rule_violation(const Study& s, const std::map<std::string, double>& x);
/// Largest bound violation (0 inside the box).
double bound_violation(const Study& s, const std::map<std::string, double>& x);

/// Optimize: checks that the box and the design rules admit a design
/// (corners, centre, samples, then an NLopt feasibility solve); returns a
/// feasible snapped point.  InputError if none is found.
std::map<std::string, double> find_feasible_point(const Study& s);
/// True when every variable has a `start`: the study names a start design.
bool has_start_design(const Study& s);
/// The start point: variables.*.start if all given (InputError when it
/// violates bounds or rules), else the box centre if feasible, else the
/// point from find_feasible_point().  Snapped.
std::map<std::string, double> start_point(const Study& s);

/// The resolved study (defaults filled in) as TOML, for best.toml.
toml::table resolved_toml(const Study& s);

}  // namespace bionicwear::opt
