// `bionicwear optimize STUDY.toml -o DIR` and the shared runner of
// `bionicwear sweep` (see cmd_sweep.cpp).  Under mpirun every rank parses
// the study; rank 0 drives, the others evaluate.
#include <cstdio>
#include <optional>

#include <fmt/format.h>

#include "util/error.hpp"
#include "util/output_dir.hpp"
#include "optimize/run.hpp"
#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

struct OptimizeArgs {
  std::string study;
  std::string out;
  std::optional<int> max_evals;
  bool force = false;
  bool no_plots = false;
  bool retry_failed = false;
  bool progress = false;
  int retries = 1;
  bool quiet = false;
};

void add_study_run_options(CLI::App* sub, OptimizeArgs& a) {
  sub->add_option("study", a.study, "study file (TOML)")->required();
  sub->add_option("-o,--out", a.out, "output folder (history.jsonl there is resumed)")->required();
  sub->add_option("--max-evals", a.max_evals,
                  "cap on distinct design points (all runs on DIR together); rerun with a larger N to continue");
  sub->add_flag("--force", a.force, "clear an output folder that holds another study's results");
  sub->add_flag("--no-plots", a.no_plots, "skip the gnuplot PNGs");
  sub->add_flag("--retry-failed", a.retry_failed, "re-run evaluations that failed in the history");
  sub->add_option("--retries", a.retries, "re-queues of a failed evaluation before it is recorded as failed (default 1)");
  sub->add_flag("--progress", a.progress, "show the progress line even when stderr is not a TTY");
  sub->add_flag("-q,--quiet", a.quiet, "no summary on stdout");
}

namespace {
int exit_code_of(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e)) return 2;
  if (dynamic_cast<const SimulationError*>(&e)) return 4;
  return 1;
}

void run_on_this_rank(const std::string& command, const OptimizeArgs& a, const opt::MpiSession& mpi) {
  opt::OptimizeOptions ro;
  ro.out_dir = a.out;
  if (a.max_evals) {
    require(*a.max_evals >= 1, "--max-evals", *a.max_evals, "must be >= 1 (distinct design points)");
    ro.max_evals = *a.max_evals;
  }
  require(a.retries >= 0, "--retries", a.retries, "must be >= 0");
  ro.plots = !a.no_plots;
  ro.retry_failed = a.retry_failed;
  ro.progress = a.progress;
  ro.log = !a.quiet;
  ro.farm.retries = a.retries;
  const opt::Study s = opt::load_study(a.study, command);
  // Rank 0 owns the folder (and its lock) for the whole run; resuming the
  // same study is the folder's purpose, another study's results are not.
  std::optional<OutputDir> out;
  if (mpi.rank() == 0)
    out.emplace(a.out, OutputClaim{command, fmt::format("{} objective={}", s.name, s.objective), a.force, true});
  const opt::RunResult r = opt::run_study(s, ro, mpi);
  if (r.is_worker || a.quiet) return;
  for (const auto& w : r.warnings) fmt::print(stderr, "bionicwear {}: warning: {}\n", command, w);
  fmt::print("{} {}: {} ({} new evaluations, {} cached, {} failed, {} rank(s), {:.2f} s)\n", command, s.name,
             r.stop_reason, r.stats.evaluated, r.stats.cache_hits, r.stats.failures, r.ranks, r.wall_s);
  if (r.best >= 0) {
    const auto& b = r.candidates[static_cast<std::size_t>(r.best)];
    fmt::print("best: {}  objective {:.6g} +- {:.3g}  throughput ratio {:.4f}\n", opt::point_text(b.x), b.mean, b.std,
               b.throughput_ratio);
  } else {
    fmt::print("best: none feasible\n");
  }
  if (r.population.multi_objective && !r.population.hv_history.empty())
    fmt::print("non-dominated set: pareto.csv, hypervolume {:.6g} after {} generation(s)\n", r.population.hv_history.back(),
               r.population.generations);
  fmt::print("results in {}\n", a.out);
}
}  // namespace

void run_study_command(const std::string& command, const OptimizeArgs& a) {
  opt::MpiSession mpi;
  try {
    run_on_this_rank(command, a, mpi);
  } catch (const std::exception& e) {
    // Under mpirun the other ranks wait in the farm for this one: report
    // the error here and end the whole job with its exit code.
    if (mpi.active() && mpi.size() > 1) {
      const int code = exit_code_of(e);
      fmt::print(stderr, "bionicwear {}: rank {} of {}: {}: {}\n", command, mpi.rank(), mpi.size(),
                 code == 2 ? "error" : code == 4 ? "simulation failed" : "internal error", e.what());
      std::fflush(stderr);
      mpi.abort(code);
    }
    throw;
  }
}

void add_optimize_command(CLI::App& app) {
  auto* sub = app.add_subcommand("optimize", "NLopt or pagmo (population, multi-objective) optimisation of a study's variables under the throughput constraint");
  auto args = std::make_shared<OptimizeArgs>();
  add_study_run_options(sub, *args);
  sub->callback([args] { run_study_command("optimize", *args); });
}

}  // namespace bionicwear::cli

namespace bionicwear::cli {
std::shared_ptr<OptimizeArgs> make_optimize_args() { return std::make_shared<OptimizeArgs>(); }
}  // namespace bionicwear::cli
