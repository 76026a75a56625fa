#pragma once
// pagmo2 population algorithms beside NLopt: optimizer.algorithm =
// "pagmo:nsga2" (several objectives), "pagmo:pso_gen" or "pagmo:gaco" (one
// objective).  Every generation goes to the evaluation farm as one batch
// (a pagmo batch fitness evaluator backed by the farm), so N ranks evaluate
// N individuals at once; with one rank the batch runs sequentially.
//
// Everything the NLopt driver has holds here too: points snapped to the
// manufacturing grid, noise.replicates with common random numbers, the
// history/cache (a killed run replays the same generations -- every pagmo
// algorithm and the initial population are seeded from study.seed -- and
// finds them in the history), max_evals / --max-evals as a cap on distinct
// design points.
//
// Constraints (design rules, the throughput constraint, an expression
// study's g1, g2, ...) become a penalty on every objective:
//   f_i + penalty_weight * max(1, |f_i|) * (v + v^2),
// v the sum of the normalised violations; design-rule violators the model
// cannot evaluate get the worst objective seen plus the same penalty.
//
// Hypervolume (several objectives): of the non-dominated set of all
// feasible points evaluated so far, after every generation, against
// optimizer.hv_reference, or else against a reference fixed from the
// initial generation: max_i + 0.1 (max_i - min_i) per objective (in the
// minimised form: maximised objectives negated).  A resumed run replays the
// initial generation from the history, so the reference is the same.
#include <map>
#include <string>
#include <vector>

#include "optimize/run.hpp"

namespace bionicwear::opt {

/// Thrown by PopulationHooks::evaluate_batch when the evaluation budget
/// (or a phase budget) ends; what fitted was evaluated first.
struct StopEvaluations {
  std::string why;
};

/// What the population driver needs from the study driver (run.cpp).
class PopulationHooks {
 public:
  virtual ~PopulationHooks() = default;
  /// Evaluates the batch through the farm (one farm.run call): snapped,
  /// de-duplicated against every candidate so far, cached.  Returns the
  /// candidate index of each point.
  virtual std::vector<int> evaluate_batch(const std::vector<std::map<std::string, double>>& xs) = 0;
  /// Sum of the normalised constraint violations of a candidate (0: all hold).
  virtual double violation(const CandidateResult& c) const = 0;
  virtual RunResult& result() = 0;
};

/// Runs s.optimizer.algorithm ("pagmo:...") to its generations or the
/// budget; fills result().population.  Returns the stop reason.
std::string run_population(const Study& s, PopulationHooks& hooks);

/// A candidate's objective vector in minimised form (maximised objectives
/// negated), NaN where an objective is missing.
std::vector<double> minimised_objectives(const Study& s, const CandidateResult& c);
/// a dominates b (both minimised): no worse in every objective, better in one.
bool dominates(const std::vector<double>& a, const std::vector<double>& b);
/// Indices (into r.candidates) of the non-dominated feasible candidates,
/// in request order; one per distinct objective vector.
std::vector<int> pareto_front(const Study& s, const RunResult& r);
/// Hypervolume of `points` (minimised form) against `ref`; points not
/// strictly better than ref in every objective contribute nothing.
double hypervolume_of(const std::vector<std::vector<double>>& points, const std::vector<double>& ref);

/// A variable at one of its bounds or a design rule that holds with
/// equality at `x` (within half a grid step / 1e-6 of the range).
struct ActiveConstraint {
  std::string name;     ///< variable name or the rule's text
  std::string message;  ///< "b0 = 3 is at its upper bound: widen the range to learn more"
};
std::vector<ActiveConstraint> active_constraints(const Study& s, const std::map<std::string, double>& x);

/// summary.json keys of a pagmo run (objectives, hypervolume,
/// hypervolume_history, hv_reference, pareto_front, generations, ...).
void add_population_summary(const Study& s, const RunResult& r, nlohmann::json& j);

/// pareto.csv, pareto.dat/.png, hypervolume.dat/.png, front/point_NNN.toml
/// (+ .stl when the objective exports designs); returns report.md lines.
/// Only for multi-objective runs.  Warnings go to r.warnings.
std::string write_population_outputs(const Study& s, RunResult& r, Evaluator& ev, const std::filesystem::path& dir,
                                     bool plots);

}  // namespace bionicwear::opt
