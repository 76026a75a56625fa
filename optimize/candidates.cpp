#include "optimize/candidates.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include <fmt/format.h>

#include "util/error.hpp"
#include "util/progress.hpp"

namespace bionicwear::opt {

CandidateBook::CandidateBook(const Study& s, const OptimizeOptions& opt, Evaluator& ev, History& hist, Farm& farm,
                             RunResult& res)
    : s_(s), opt_(opt), ev_(ev), hist_(hist), farm_(farm), res_(res), key_(ev.key()) {
  R_ = s.noise.replicates;
  max_points_ = opt.max_evals.value_or(s.command == "optimize" ? s.optimizer.max_evals : 1 << 30);
  require(max_points_ >= 1, "--max-evals", max_points_, "must be >= 1");
}

std::string CandidateBook::point_key(const std::map<std::string, double>& x) const {
  std::string k;
  for (const auto& [n, v] : x) k += fmt::format("|{}={:.12g}", n, v);
  return k;
}

std::vector<Task> CandidateBook::tasks_for(const CandidateResult& c, int r0, int r1) const {
  std::vector<Task> t;
  for (int r = r0; r < r1; ++r) t.push_back(make_task(key_, DesignPoint{c.x}, seed_of(r), r));
  return t;
}
std::vector<Task> CandidateBook::baseline_tasks() const {
  std::vector<Task> t;
  for (int r = 0; r < res_.baseline_replicates; ++r) t.push_back(make_task(key_, DesignPoint{}, seed_of(r), r, true));
  return t;
}

void CandidateBook::aggregate(CandidateResult& c) {
  std::vector<double> f, tp;
  double fstd = 0, tstd = 0;
  c.n_ok = 0;
  c.error.clear();
  std::map<std::string, double> osum, gsum;
  std::map<std::string, std::string> reasons;
  std::vector<double> ratios;
  for (int r = 0; r < c.n; ++r) {
    const Record* rec = hist_.find(cache_key(key_, make_task(key_, DesignPoint{c.x}, seed_of(r), r)));
    if (!rec) continue;
    if (!rec->eval.ok) {
      if (c.error.empty()) c.error = rec->eval.error;
      continue;
    }
    ++c.n_ok;
    f.push_back(rec->eval.objective);
    tp.push_back(rec->eval.throughput);
    fstd = std::max(fstd, rec->eval.objective_std);
    tstd = std::max(tstd, rec->eval.throughput_std);
    for (const auto& spec : s_.optimizer.objectives)
      osum[spec.name] += spec.name == "wear" ? rec->eval.objective
                                             : ev_.directed_objective(rec->eval, spec.name, spec.maximise);
    for (const auto& [g, v] : rec->eval.constraints) gsum[g] += v;
    if (const auto ratio = ev_.throughput_ratio(rec->eval, baseline_evals_)) ratios.push_back(*ratio);
    if (const auto it = rec->eval.extra.find("constraint_reasons"); it != rec->eval.extra.end() && it->is_object())
      for (const auto& [g, why] : it->items())
        if (why.is_string() && !reasons.count(g)) reasons[g] = why.get<std::string>();
  }
  c.evaluated = true;
  auto mean_std = [](const std::vector<double>& v, double model_std, double& m, double& sd) {
    m = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
    if (v.size() >= 2) {
      double ss = 0;
      for (double x : v) ss += (x - m) * (x - m);
      sd = std::sqrt(ss / static_cast<double>(v.size() - 1));
    } else {
      sd = model_std;
    }
  };
  if (c.n_ok > 0) {
    mean_std(f, fstd, c.mean, c.std);
    mean_std(tp, tstd, c.throughput, c.throughput_std);
    c.throughput_ratio = ratios.size() == static_cast<std::size_t>(c.n_ok)
                             ? std::accumulate(ratios.begin(), ratios.end(), 0.0) / static_cast<double>(c.n_ok)
                             : c.throughput / res_.baseline_throughput;
    for (const auto& [k, v] : osum) c.objectives[k] = v / c.n_ok;
    if (osum.count("throughput_ratio")) c.objectives["throughput_ratio"] = c.throughput_ratio;
    for (const auto& [k, v] : gsum) c.constraints[k] = v / c.n_ok;
  }
  double gmax = 0;
  c.constraint_reasons.clear();
  for (const auto& [k, v] : c.constraints) {
    gmax = std::max(gmax, v);
    if (v > kFeasTol) c.constraint_reasons[k] = reasons.count(k) ? reasons[k] : fmt::format("{} = {:.3g} > 0", k, v);
  }
  const bool tp_ok = !s_.throughput_constraint || !ev_.has_throughput() ||
                     (std::isfinite(c.throughput_ratio) && c.throughput_ratio >= 1.0 - s_.throughput_tol - kFeasTol);
  c.feasible = c.n_ok > 0 && c.rule_violation <= kFeasTol && tp_ok && gmax <= kFeasTol;
}

/// One stderr line per finished evaluation (OptimizeOptions::log), so a log
/// file shows how far a long run is.
void CandidateBook::log_record(const Record& r, bool cached) const {
  if (!opt_.log) return;
  const std::string what = r.task.baseline ? "smooth baseline" : point_text(r.task.c.x);
  if (::isatty(STDERR_FILENO)) fmt::print(stderr, "\r\x1b[K");  // over the progress line
  if (!r.eval.ok)
    fmt::print(stderr, "[{} evaluated] {} seed {}: FAILED: {}\n", farm_.stats().evaluated, what, r.task.seed,
               r.eval.error);
  else
    fmt::print(stderr, "[{} evaluated] {} seed {}: objective {:.6g}, throughput {:.4g}{}\n",
               farm_.stats().evaluated, what, r.task.seed, r.eval.objective, r.eval.throughput,
               cached ? " (from the history)" : fmt::format(", {:.0f} s", r.eval.wall_s));
}
std::vector<Record> CandidateBook::run_tasks(const std::vector<Task>& tasks,
                              const std::function<void(std::size_t, const Record&, bool)>& also) {
  return farm_.run(tasks, [&](std::size_t i, const Record& r, bool cached) {
    log_record(r, cached);
    if (also) also(i, r, cached);
  });
}

void CandidateBook::progress_tick() {
  if (progress_) progress_->update(static_cast<double>(res_.candidates.size()),
                                   fmt::format("{} evaluated, {} cached", farm_.stats().evaluated, farm_.stats().cache_hits));
}

// ---- baseline
void CandidateBook::run_baseline() {
  res_.baseline_replicates = std::max(R_, s_.noise.sigma ? 1 : 2);
  auto recs = run_tasks(baseline_tasks());
  std::vector<double> f, t;
  double model_std = 0;
  for (const auto& r : recs) {
    if (!r.eval.ok) throw SimulationError("baseline (smooth) evaluation failed: " + r.eval.error);
    f.push_back(r.eval.objective);
    t.push_back(r.eval.throughput);
    model_std = std::max(model_std, r.eval.objective_std);
    keep_baseline(r.eval);
  }
  finish_baseline(f, t, model_std);
}

/// A baseline replicate: the reference of the per-point throughput ratio;
/// a model constraint the smooth chute itself violates is a warning.
void CandidateBook::keep_baseline(const Evaluation& e) {
  baseline_evals_.push_back(e);
  for (const auto& [g, v] : e.constraints) {
    if (v <= kFeasTol) continue;
    std::string why = fmt::format("{} = {:.3g}", g, v);
    if (const auto it = e.extra.find("constraint_reasons");
        it != e.extra.end() && it->is_object() && it->contains(g) && (*it)[g].is_string())
      why = (*it)[g].get<std::string>();
    const std::string w = fmt::format("the smooth baseline violates constraint {}: {}", g, why);
    if (std::find(res_.warnings.begin(), res_.warnings.end(), w) == res_.warnings.end()) res_.warnings.push_back(w);
  }
}

void CandidateBook::finish_baseline(const std::vector<double>& f, const std::vector<double>& t, double model_std) {
  const double n = static_cast<double>(f.size());
  res_.baseline_objective = std::accumulate(f.begin(), f.end(), 0.0) / n;
  res_.baseline_throughput = std::accumulate(t.begin(), t.end(), 0.0) / n;
  double ss = 0;
  for (double x : f) ss += (x - res_.baseline_objective) * (x - res_.baseline_objective);
  const double sample = f.size() >= 2 ? std::sqrt(ss / (n - 1)) : 0.0;
  res_.baseline_std = f.size() >= 2 ? sample : model_std;
  res_.sigma = s_.noise.sigma ? *s_.noise.sigma : std::max(sample, model_std);
  if (s_.throughput_constraint && ev_.has_throughput())
    require(std::isfinite(res_.baseline_throughput) && res_.baseline_throughput > 0, "baseline throughput",
            res_.baseline_throughput, "the smooth chute must carry material (> 0) for the throughput constraint");
}

// ---- one candidate (optimize)
int CandidateBook::request(const std::map<std::string, double>& raw) {
  auto x = snap_point(s_, raw);
  const std::string pk = point_key(x);
  if (auto it = index_.find(pk); it != index_.end()) return it->second;
  if (stopped_) throw StopEvaluations{stop_why_};
  if (phase_over_) throw StopEvaluations{"phase budget"};
  CandidateResult c;
  c.x = x;
  c.order = static_cast<int>(res_.candidates.size());
  c.rule_violation = rule_violation(s_, x);
  if (c.rule_violation > kFeasTol && ev_.needs_feasible_design()) {
    c.error = "violates a design rule: not evaluated";
  } else {
    if (evaluated_points_ >= max_points_) {
      stopped_ = true;
      stop_why_ = fmt::format("max_evals reached ({})", max_points_);
      throw StopEvaluations{stop_why_};
    }
    if (evaluated_points_ >= phase_limit_) {
      phase_over_ = true;
      throw StopEvaluations{"phase budget"};
    }
    res_.points_evaluated = ++evaluated_points_;
    c.n = R_;
    run_tasks(tasks_for(c, 0, R_));
    aggregate(c);
  }
  res_.candidates.push_back(c);
  index_[pk] = c.order;
  progress_tick();
  return c.order;
}

// ---- a batch of candidates (pagmo: one generation), one farm.run call
std::vector<int> CandidateBook::evaluate_batch(const std::vector<std::map<std::string, double>>& raw) {
  std::vector<int> out(raw.size(), -1);
  std::vector<CandidateResult> fresh;
  std::vector<Task> tasks;
  std::vector<std::string> fresh_keys, keys(raw.size());
  std::string stop;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    auto x = snap_point(s_, raw[i]);
    keys[i] = point_key(x);
    if (index_.count(keys[i]) || std::count(fresh_keys.begin(), fresh_keys.end(), keys[i]) || !stop.empty()) continue;
    CandidateResult c;
    c.x = x;
    c.rule_violation = rule_violation(s_, x);
    if (c.rule_violation > kFeasTol && ev_.needs_feasible_design()) {
      c.error = "violates a design rule: not evaluated";
    } else if (evaluated_points_ >= max_points_ || evaluated_points_ >= phase_limit_) {
      (evaluated_points_ >= max_points_ ? stopped_ : phase_over_) = true;
      if (stopped_) stop_why_ = fmt::format("max_evals reached ({})", max_points_);
      stop = stopped_ ? stop_why_ : "phase budget";
      continue;
    } else {
      res_.points_evaluated = ++evaluated_points_;
      c.n = R_;
      auto t = tasks_for(c, 0, R_);
      tasks.insert(tasks.end(), t.begin(), t.end());
    }
    fresh_keys.push_back(keys[i]);
    fresh.push_back(std::move(c));
  }
  if (!tasks.empty()) run_tasks(tasks);
  for (std::size_t k = 0; k < fresh.size(); ++k) {
    auto& c = fresh[k];
    c.order = static_cast<int>(res_.candidates.size());
    if (c.n > 0) aggregate(c);
    index_[fresh_keys[k]] = c.order;
    res_.candidates.push_back(std::move(c));
  }
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (auto it = index_.find(keys[i]); it != index_.end()) out[i] = it->second;
  progress_tick();
  if (!stop.empty()) throw StopEvaluations{stop};
  return out;
}

double CandidateBook::violation(const CandidateResult& c) const {
  double v = std::max(0.0, throughput_g(c));
  for (const auto& r : s_.rules) v += std::max(0.0, r.value(c.x) / rule_scale(r));
  for (const auto& [k, g] : c.constraints) v += std::max(0.0, g);
  return v;
}

double CandidateBook::rule_scale(const LinearRule& r) const {
  double sc = 0;
  for (const auto& [n, c] : r.coef) {
    const Variable* v = s_.variable(n);
    sc += std::abs(c) * std::max(v->upper - v->lower, 1e-12);
  }
  return std::max(sc, 1e-12);
}

double CandidateBook::throughput_g(const CandidateResult& c) const {
  if (!s_.throughput_constraint || !ev_.has_throughput()) return -1.0;
  if (c.n_ok == 0) return 1.0;
  return (1.0 - s_.throughput_tol) - c.throughput_ratio;
}

// ---- best among candidates, noise-aware
void CandidateBook::choose_best(bool final_choice) {
  res_.best = -1;
  res_.indistinguishable.clear();
  std::vector<int> feas;
  for (const auto& c : res_.candidates)
    if (c.feasible) feas.push_back(c.order);
  auto by_mean = [&](int a, int b) {
    const auto& ca = res_.candidates[static_cast<std::size_t>(a)];
    const auto& cb = res_.candidates[static_cast<std::size_t>(b)];
    return ca.mean < cb.mean || (ca.mean == cb.mean && a < b);
  };
  std::sort(feas.begin(), feas.end(), by_mean);
  if (feas.empty()) return;
  const int extra = s_.noise.reevaluate_replicates;
  const int top = std::min<int>(s_.noise.reevaluate_top, static_cast<int>(feas.size()));
  if (final_choice && extra > 0 && top > 0) {
    std::vector<Task> tasks;
    for (int k = 0; k < top; ++k) {
      auto& c = res_.candidates[static_cast<std::size_t>(feas[static_cast<std::size_t>(k)])];
      auto t = tasks_for(c, c.n, c.n + extra);
      tasks.insert(tasks.end(), t.begin(), t.end());
      c.n += extra;
    }
    run_tasks(tasks);
    for (int k = 0; k < top; ++k) aggregate(res_.candidates[static_cast<std::size_t>(feas[static_cast<std::size_t>(k)])]);
    feas.erase(std::remove_if(feas.begin(), feas.end(),
                              [&](int i) { return !res_.candidates[static_cast<std::size_t>(i)].feasible; }),
               feas.end());
    std::sort(feas.begin(), feas.end(), by_mean);
    if (feas.empty()) return;
  }
  res_.best = feas.front();
  const auto& b = res_.candidates[static_cast<std::size_t>(res_.best)];
  for (int i : feas) {
    const auto& c = res_.candidates[static_cast<std::size_t>(i)];
    const double se = std::hypot(mean_standard_error(res_, b), mean_standard_error(res_, c));
    if (c.mean - b.mean <= s_.noise.k_sigma * se) res_.indistinguishable.push_back(i);
  }
}

}  // namespace bionicwear::opt
