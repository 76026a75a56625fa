// `bionicwear optimize STUDY.toml -o DIR` and the shared runner of
// `bionicwear sweep` (see cmd_sweep.cpp).  Under mpirun every rank parses
// the study; rank 0 drives, the others evaluate.
#include <fmt/format.h>

#include "design/util/error.hpp"
#include "optimize/run.hpp"
#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

struct OptimizeArgs {
  std::string study;
  std::string out;
  int max_evals = 0;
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
  sub->add_flag("--no-plots", a.no_plots, "skip the gnuplot PNGs");
  sub->add_flag("--retry-failed", a.retry_failed, "re-run evaluations that failed in the history");
  sub->add_option("--retries", a.retries, "re-queues of a failed evaluation before it is recorded as failed (default 1)");
  sub->add_flag("--progress", a.progress, "show the progress line even when stderr is not a TTY");
  sub->add_flag("-q,--quiet", a.quiet, "no summary on stdout");
}

void run_study_command(const std::string& command, const OptimizeArgs& a) {
  opt::MpiSession mpi;
  opt::RunOptions ro;
  ro.out_dir = a.out;
  if (a.max_evals != 0) {
    require(a.max_evals >= 1, "--max-evals", a.max_evals, "must be >= 1");
    ro.max_evals = a.max_evals;
  }
  require(a.retries >= 0, "--retries", a.retries, "must be >= 0");
  ro.plots = !a.no_plots;
  ro.retry_failed = a.retry_failed;
  ro.progress = a.progress;
  ro.log = !a.quiet;
  ro.farm.retries = a.retries;
  const opt::Study s = opt::load_study(a.study, command);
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
