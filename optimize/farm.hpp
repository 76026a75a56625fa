#pragma once
// MPI evaluation farm.  Rank 0 coordinates: it serves cache hits from the
// History, hands tasks out dynamically (one at a time per worker rank),
// evaluates tasks itself on a helper thread so that N ranks give N
// evaluation slots, and appends every finished evaluation to the history.
// Worker ranks run serve() until rank 0 sends stop.  Without mpirun (or
// with one rank) everything runs in-process.
//
// Failure handling: an exception in Evaluator::evaluate becomes
// Evaluation{ok = false, error}; the task is re-queued up to
// FarmOptions::retries times (possibly on another rank), then recorded as
// failed.  A worker *process* that dies cannot be survived under Open MPI's
// default error handler (MPI_ERRORS_ARE_FATAL: mpirun aborts the job); the
// history then holds every finished evaluation and the rerun resumes.
#include <cstdint>
#include <functional>
#include <vector>

#include "optimize/evaluator.hpp"
#include "optimize/history.hpp"

namespace bionicwear::opt {

/// MPI_Init when this process was launched by mpirun/srun (OMPI_*, PMIX_*,
/// PMI_* in the environment) or BIONICWEAR_MPI=1 (Open MPI singleton);
/// otherwise no MPI at all (rank 0 of 1).  MPI_Finalize in the destructor.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool active() const { return active_; }
  /// Aborts all ranks (rank 0 after an unrecoverable error with workers waiting).
  void abort(int code);

 private:
  int rank_ = 0, size_ = 1;
  bool active_ = false, owns_ = false;
};

struct FarmOptions {
  int retries = 1;              ///< re-queues of a failed evaluation
  bool local_slot = true;       ///< rank 0 also evaluates (helper thread)
  bool retry_cached_failures = false;  ///< re-run failures found in the history
};

/// One call of Farm::run (a batch: the baselines, a generation, a
/// sweep's grid, one NLopt point).
struct BatchStats {
  std::int64_t tasks = 0;      ///< tasks handed in
  std::int64_t evaluated = 0;  ///< of them evaluated now (the rest from the cache or duplicates)
  double wall_s = 0;           ///< wall time of the batch
  double eval_wall_s = 0;      ///< sum of its evaluations' wall times
};

struct FarmStats {
  std::int64_t evaluated = 0;      ///< new evaluations
  std::int64_t cache_hits = 0;
  std::int64_t failures = 0;
  double eval_wall_s = 0;          ///< sum of evaluation wall times
  double coordinator_s = 0;        ///< rank 0 time spent outside waiting (I/O, bookkeeping, MPI)
  double run_wall_s = 0;           ///< wall time inside run()
  std::vector<BatchStats> batches;  ///< one per run() call that evaluated something, in order
};

class Farm {
 public:
  /// `ranks` from MpiSession::size() (1: in-process).
  Farm(Evaluator& ev, History& history, int ranks, FarmOptions opt = {});
  ~Farm();  ///< rank 0: sends stop to the workers if stop() was not called
  /// Rank 0: evaluates `tasks` (cache first), returns results in task
  /// order.  `on_done(i, record, cached)` is called as each one finishes.
  std::vector<Record> run(const std::vector<Task>& tasks,
                          const std::function<void(std::size_t, const Record&, bool cached)>& on_done = {});
  /// Worker ranks: evaluate until stop.
  void serve();
  /// Rank 0: releases the workers.
  void stop();
  int ranks() const { return ranks_; }
  const FarmStats& stats() const { return stats_; }

 private:
  Evaluator& ev_;
  History& history_;
  int ranks_;
  FarmOptions opt_;
  FarmStats stats_;
  bool stopped_ = false;
};

/// Evaluates one task in this process (exceptions -> ok = false), timing it.
Evaluation evaluate_task(Evaluator& ev, const Task& t);

nlohmann::json task_to_json(const Task& t);
Task task_from_json(const nlohmann::json& j);

}  // namespace bionicwear::opt
