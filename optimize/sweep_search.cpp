// Grid sweeps over a study's variables: the full factorial of the declared
// levels, or one factor at a time around a base point, every distinct
// (snapped) point evaluated in one farm.run call with the baseline.
#include <fmt/format.h>

#include "optimize/candidates.hpp"
#include "util/error.hpp"
#include "util/progress.hpp"

namespace bionicwear::opt {
namespace {

std::vector<std::pair<std::map<std::string, double>, std::string>> sweep_points(const Study& s_) {
  std::vector<std::pair<std::map<std::string, double>, std::string>> pts;
  const auto& lv = s_.sweep.levels;
  if (s_.sweep.mode == "oat") {
    pts.emplace_back(s_.sweep.base, "base");
    for (const auto& [n, vals] : lv)
      for (double v : vals) {
        auto p = s_.sweep.base;
        p[n] = v;
        pts.emplace_back(p, fmt::format("{}={:g}", n, v));
      }
  } else {
    std::vector<std::size_t> idx(lv.size(), 0);
    for (;;) {
      std::map<std::string, double> p;
      std::string label;
      for (std::size_t k = 0; k < lv.size(); ++k) {
        p[lv[k].first] = lv[k].second[idx[k]];
        label += fmt::format("{}{}={:g}", label.empty() ? "" : " ", lv[k].first, lv[k].second[idx[k]]);
      }
      pts.emplace_back(p, label);
      std::size_t k = lv.size();
      while (k > 0) {
        --k;
        if (++idx[k] < lv[k].second.size()) break;
        idx[k] = 0;
        if (k == 0) return pts;
      }
      if (lv.empty()) return pts;
    }
  }
  return pts;
}

}  // namespace

void run_sweep(CandidateBook& book) {
  const Study& s_ = book.study();
  RunResult& res_ = book.result();
  const int R_ = book.replicates();
  auto pts = sweep_points(s_);
  // De-duplicate identical (snapped) points, keep first label.
  std::vector<CandidateResult> cands;
  for (auto& [p, label] : pts) {
    auto x = snap_point(s_, p);
    const std::string pk = book.point_key(x);
    if (book.index().count(pk)) continue;
    CandidateResult c;
    c.x = x;
    c.label = label;
    c.order = static_cast<int>(cands.size());
    c.rule_violation = rule_violation(s_, x);
    book.index()[pk] = c.order;
    cands.push_back(c);
  }
  if (static_cast<int>(cands.size()) > book.max_points()) {
    res_.stop_reason = fmt::format("max_evals reached ({} of {} points)", book.max_points(), cands.size());
    cands.resize(static_cast<std::size_t>(book.max_points()));
  } else {
    res_.stop_reason = fmt::format("all {} distinct points evaluated", cands.size());
  }
  res_.baseline_replicates = std::max(R_, s_.noise.sigma ? 1 : 2);
  std::vector<Task> tasks = book.baseline_tasks();
  for (auto& c : cands) {
    if (c.rule_violation > kFeasTol) {
      res_.warnings.push_back(fmt::format("point {} ({}) violates a design rule: not evaluated", c.order, c.label));
      c.error = "violates a design rule: not evaluated";
      continue;
    }
    c.n = R_;
    auto t = book.tasks_for(c, 0, R_);
    tasks.insert(tasks.end(), t.begin(), t.end());
  }
  Progress prog("sweep", static_cast<double>(tasks.size()), book.options().progress);
  std::size_t done = 0;
  auto recs = book.run_tasks(tasks, [&](std::size_t, const Record&, bool) {
    prog.update(static_cast<double>(++done),
                fmt::format("{} evaluated, {} cached", book.farm_stats().evaluated, book.farm_stats().cache_hits));
  });
  prog.finish();
  std::vector<double> f, t;
  double model_std = 0;
  for (int r = 0; r < res_.baseline_replicates; ++r) {
    const auto& rec = recs[static_cast<std::size_t>(r)];
    if (!rec.eval.ok) throw SimulationError("baseline (smooth) evaluation failed: " + rec.eval.error);
    f.push_back(rec.eval.objective);
    t.push_back(rec.eval.throughput);
    model_std = std::max(model_std, rec.eval.objective_std);
    book.keep_baseline(rec.eval);
  }
  book.finish_baseline(f, t, model_std);
  for (auto& c : cands)
    if (c.n > 0) book.aggregate(c);
  res_.candidates = std::move(cands);
  book.choose_best(true);
}

}  // namespace bionicwear::opt
