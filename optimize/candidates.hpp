#pragma once
// The candidates of one optimisation or sweep.  Every point a search asks
// for is snapped to the study's grid, evaluated once through the farm (its
// replicates with common random numbers, cached in the history, logged),
// aggregated over its replicates and kept in the run's result in the
// order asked.  It also holds the smooth baseline, the evaluation budget
// (--max-evals and the global phase's share) and the noise-aware choice of
// the best.  The searches (NLopt in nlopt_search.cpp, pagmo in
// population.cpp, grids in sweep_search.cpp) ask it for points.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "optimize/farm.hpp"
#include "optimize/population.hpp"
#include "optimize/run.hpp"
#include "optimize/study.hpp"

namespace bionicwear {
class Progress;
}

namespace bionicwear::opt {

class CandidateBook final : public PopulationHooks {
 public:
  CandidateBook(const Study& s, const OptimizeOptions& opt, Evaluator& ev, History& hist, Farm& farm, RunResult& res);

  // ---- evaluation
  std::uint64_t seed_of(int r) const { return s_.seed + static_cast<std::uint64_t>(r); }
  /// The candidate's key: its snapped coordinates.
  std::string point_key(const std::map<std::string, double>& x) const;
  /// The farm tasks of replicates [r0, r1) of a candidate / of the baseline.
  std::vector<Task> tasks_for(const CandidateResult& c, int r0, int r1) const;
  std::vector<Task> baseline_tasks() const;
  /// Runs tasks through the farm, logging each record (and calling `also`).
  std::vector<Record> run_tasks(const std::vector<Task>& tasks,
                                const std::function<void(std::size_t, const Record&, bool)>& also = {});
  /// Mean, spread, objectives, constraints and feasibility of a candidate
  /// over its replicates in the history.
  void aggregate(CandidateResult& c);

  // ---- baseline (the smooth chute)
  void run_baseline();
  /// A baseline replicate: the reference of the per-point throughput ratio;
  /// a model constraint the smooth chute itself violates is a warning.
  void keep_baseline(const Evaluation& e);
  void finish_baseline(const std::vector<double>& f, const std::vector<double>& t, double model_std);

  // ---- candidates
  /// The index of the candidate at `raw` (snapped), evaluated on first
  /// request; throws StopEvaluations once the budget is spent.
  int request(const std::map<std::string, double>& raw);
  /// A batch of candidates (pagmo: one generation) in one farm.run call.
  std::vector<int> evaluate_batch(const std::vector<std::map<std::string, double>>& raw) override;
  double violation(const CandidateResult& c) const override;
  RunResult& result() override { return res_; }
  /// The best feasible candidate by mean (the top re-evaluated first when
  /// `final_choice`), and those within k_sigma standard errors of it.
  void choose_best(bool final_choice);

  // ---- constraint scales
  /// A design rule's scale: sum |c_i| (upper_i - lower_i).
  double rule_scale(const LinearRule& r) const;
  /// The throughput constraint's value (<= 0 holds; -1 when there is none).
  double throughput_g(const CandidateResult& c) const;

  // ---- what the searches read and steer
  const Study& study() const { return s_; }
  const OptimizeOptions& options() const { return opt_; }
  Evaluator& evaluator() { return ev_; }
  const FarmStats& farm_stats() const { return farm_.stats(); }
  int replicates() const { return R_; }
  int max_points() const { return max_points_; }
  bool stopped() const { return stopped_; }
  const std::string& stop_why() const { return stop_why_; }
  /// Caps the distinct points of the current phase (a global search before
  /// its local polish); open_phase() lifts the cap.
  void set_phase_limit(int n) { phase_limit_ = n; }
  void open_phase() {
    phase_over_ = false;
    phase_limit_ = 1 << 30;
  }
  void set_progress(Progress* p) { progress_ = p; }
  /// Snapped point key -> candidate index.
  std::map<std::string, int>& index() { return index_; }

 private:
  void log_record(const Record& r, bool cached) const;
  void progress_tick();

  const Study& s_;
  const OptimizeOptions& opt_;
  Evaluator& ev_;
  History& hist_;
  Farm& farm_;
  RunResult& res_;
  std::string key_;
  int R_ = 1;
  int max_points_ = 0;
  int evaluated_points_ = 0;
  int phase_limit_ = 1 << 30;
  bool phase_over_ = false;
  std::map<std::string, int> index_;
  std::vector<Evaluation> baseline_evals_;  ///< the smooth replicates (per-point throughput ratios)
  bool stopped_ = false;
  std::string stop_why_;
  Progress* progress_ = nullptr;
};

/// The NLopt (and pagmo, with optional NLopt polish) optimisation of a study.
void run_optimize(CandidateBook& book);
/// The grid sweep of a study (full factorial or one at a time).
void run_sweep(CandidateBook& book);

}  // namespace bionicwear::opt
