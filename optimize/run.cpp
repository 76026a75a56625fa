#include "optimize/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "optimize/candidates.hpp"

namespace bionicwear::opt {

using Clock = std::chrono::steady_clock;

std::string point_text(const std::map<std::string, double>& x) {
  std::string t;
  for (const auto& [n, v] : x) t += fmt::format("{}{}={:.6g}", t.empty() ? "" : " ", n, v);
  return t;
}

double mean_standard_error(const RunResult& r, const CandidateResult& c) {
  const double sd = r.sigma > 0 ? r.sigma : c.std;
  return sd / std::sqrt(static_cast<double>(std::max(c.n_ok, 1)));
}

/// A warning when the history holds records of another evaluator key
/// (other objective settings or fidelity, or another bionicwear model):
/// they stay in the file but are never reused, so a resumed run evaluates
/// those points again; empty when there are none.
static std::string foreign_records(const History& hist, const std::string& evaluator_key) {
  const std::string mine = cache_key(evaluator_key, Task{}).substr(0, 16);
  std::size_t other = 0;
  for (const auto& r : hist.records())
    if (r.task.key.compare(0, 16, mine) != 0) ++other;
  if (other == 0) return {};
  return fmt::format("history.jsonl: {} of its {} records were evaluated with other settings or another bionicwear "
                     "model (their cache key differs); they are kept but not reused, so those points are evaluated "
                     "again",
                     other, hist.records().size());
}

RunResult run_study(const Study& s, const OptimizeOptions& opt, const MpiSession& mpi) {
  RunResult res;
  res.command = s.command;
  res.ranks = mpi.size();
  auto ev = make_study_evaluator(s);
  if (mpi.rank() != 0) {
    History none;
    Farm farm(*ev, none, mpi.size(), opt.farm);
    farm.serve();
    res.is_worker = true;
    return res;
  }
  const auto t0 = Clock::now();
  std::filesystem::path hist_file;
  if (!opt.out_dir.empty()) {
    std::filesystem::create_directories(opt.out_dir);
    hist_file = opt.out_dir / "history.jsonl";
  }
  History hist(hist_file);
  res.history_loaded = hist.loaded();
  res.history_repaired = hist.repaired_lines();
  if (res.history_repaired > 0)
    res.warnings.push_back(fmt::format("history.jsonl: cut {} torn line(s) left by a killed run", res.history_repaired));
  if (const std::string w = foreign_records(hist, ev->key()); !w.empty()) {
    res.warnings.push_back(w);
    if (opt.log) fmt::print(stderr, "bionicwear {}: warning: {}\n", s.command, w);
  }
  FarmOptions fo = opt.farm;
  fo.retry_cached_failures = opt.retry_failed;
  Farm farm(*ev, hist, mpi.size(), fo);
  CandidateBook book(s, opt, *ev, hist, farm, res);
  if (s.command == "optimize")
    run_optimize(book);
  else
    run_sweep(book);
  farm.stop();
  hist.flush();
  res.stats = farm.stats();
  res.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!opt.out_dir.empty()) write_outputs(s, res, hist, *ev, opt);
  return res;
}

}  // namespace bionicwear::opt
