#pragma once
// Study drivers: `optimize` (NLopt) and `sweep` (grid), on top of the
// Evaluator, the History/cache and the Farm.  Rank 0 drives and writes;
// the other MPI ranks only serve evaluations.
//
// Noise handling (DEM wear is noisy):
//  * common random numbers: replicate r of every candidate and of the
//    baseline uses seed study.seed + r;
//  * noise.replicates evaluations per candidate, value = mean, std over the
//    replicates reported with it;
//  * sigma (noise.sigma, else the std over the baseline replicates, at
//    least 2, or the model's own objective_std) sets NLopt's ftol_abs to
//    ftol_sigma * sigma / sqrt(replicates), so the optimiser stops before
//    chasing differences below the noise;
//  * at the end the top noise.reevaluate_top feasible candidates get
//    noise.reevaluate_replicates extra replicates (one parallel batch) and
//    the best is the lowest mean; candidates within k_sigma standard errors
//    of it are reported as indistinguishable.
//
// Constraints: g_T = (1 - tol) - T(x)/T_smooth <= 0 (throughput) and the
// linear design rules.  constraint_handling "auto": native for LN_COBYLA
// and GN_ISRES, NLopt's AUGLAG wrapper around the algorithm otherwise;
// "penalty": f + w |f_smooth| sum_i (max(0, g_i) + max(0, g_i)^2), design
// rules scaled by the variable ranges.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "optimize/farm.hpp"
#include "optimize/study.hpp"

namespace bionicwear::opt {

struct OptimizeOptions {
  std::filesystem::path out_dir;   ///< empty: memory-only history, no files
  std::optional<int> max_evals;    ///< overrides optimizer.max_evals / caps a sweep's points
  bool plots = true;
  bool retry_failed = false;       ///< re-run failures found in the history
  bool progress = false;           ///< force the progress line
  bool log = false;                ///< one stderr line per finished evaluation (the CLI sets it)
  FarmOptions farm;
};

/// One design point with all its replicates.
struct CandidateResult {
  std::map<std::string, double> x;  ///< snapped
  int order = 0;                    ///< first request order
  int n = 0, n_ok = 0;              ///< replicates evaluated / succeeded
  double mean = NAN, std = 0;       ///< objective over ok replicates (std: sample std, or model's)
  double throughput = NAN, throughput_std = 0;
  double throughput_ratio = NAN;    ///< throughput / smooth throughput (robust objectives: per point, aggregated)
  double rule_violation = 0;        ///< > 0: breaks a design rule (never evaluated if the model needs it)
  bool evaluated = false;
  bool feasible = false;            ///< ok, rules hold, throughput constraint holds
  std::string error;
  std::string label;                ///< sweep: "base", "a0=4", "case 7"
  std::map<std::string, double> objectives;   ///< optimizer.objectives by name: means over ok replicates
  std::map<std::string, double> constraints;  ///< the model's constraint values (g <= 0 holds): means
  /// Why a model constraint is violated (extra.constraint_reasons of the
  /// first replicate that gave one), for the violated ones only.
  std::map<std::string, std::string> constraint_reasons;
  int generation = -1;              ///< pagmo: generation that first requested it (0: initial)
};

/// What a pagmo run adds (optimize/population.hpp).
struct PopulationResult {
  bool used = false;
  bool multi_objective = false;
  int generations = 0;                 ///< generations evaluated after the initial one
  std::vector<double> hv_reference;    ///< minimised form
  std::vector<double> hv_history;      ///< per generation (index 0: initial population)
  std::vector<double> best_history;    ///< one objective: best feasible value per generation
  std::vector<int> evaluations_history;  ///< distinct points evaluated after each generation
};

struct RunResult {
  std::string command;
  int ranks = 1;
  double baseline_objective = NAN, baseline_std = 0, baseline_throughput = NAN;
  int baseline_replicates = 0;
  double sigma = 0;                 ///< noise estimate of one evaluation
  double ftol_abs = 0;              ///< what NLopt was given
  std::vector<CandidateResult> candidates;
  int best = -1;                    ///< index into candidates, -1: no feasible one
  std::vector<int> indistinguishable;  ///< candidates within k_sigma of the best
  std::string stop_reason;
  std::string algorithm_used;       ///< e.g. "AUGLAG(LN_BOBYQA)"
  int nlopt_calls = 0;
  double wall_s = 0;
  FarmStats stats;
  std::size_t history_loaded = 0;   ///< evaluations read back from DIR
  int history_repaired = 0;
  std::vector<std::string> warnings;
  bool is_worker = false;           ///< this rank only served evaluations
  PopulationResult population;
  int points_evaluated = 0;         ///< distinct design points sent to the model (the budget's unit)
};

/// "a0=3 b0=2" (names in order, 6 significant digits), for logs and summaries.
std::string point_text(const std::map<std::string, double>& x);

/// Standard error of a candidate's mean, as the run judges differences: the
/// run's noise sigma when it has one (given or estimated), else the
/// candidate's own spread, over sqrt(replicates).
double mean_standard_error(const RunResult& r, const CandidateResult& c);

/// Runs `s` (s.command) with this process's MPI session.  Writes the
/// output files into opt.out_dir on rank 0.
RunResult run_study(const Study& s, const OptimizeOptions& opt, const MpiSession& mpi);

/// Output files (rank 0): history.csv, candidates.csv, best.toml, best.stl
/// (when the objective exports designs), convergence / sweep plots,
/// summary.json, report.md.  All atomic.
/// Warnings raised while writing (gnuplot missing, STL export failed) are
/// appended to r.warnings.
void write_outputs(const Study& s, RunResult& r, const History& h, Evaluator& ev, const OptimizeOptions& opt);

}  // namespace bionicwear::opt
