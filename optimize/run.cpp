#include "optimize/run.hpp"

#include <nlopt.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <numeric>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/error.hpp"
#include "util/progress.hpp"
#include "optimize/population.hpp"

namespace bionicwear::opt {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kFeasTol = 1e-9;

nlopt_algorithm algorithm_id(const std::string& name) {
  if (name == "LN_COBYLA") return NLOPT_LN_COBYLA;
  if (name == "LN_BOBYQA") return NLOPT_LN_BOBYQA;
  if (name == "LN_SBPLX") return NLOPT_LN_SBPLX;
  if (name == "LN_NELDERMEAD") return NLOPT_LN_NELDERMEAD;
  if (name == "GN_DIRECT_L") return NLOPT_GN_DIRECT_L;
  if (name == "GN_CRS2_LM") return NLOPT_GN_CRS2_LM;
  if (name == "GN_ISRES") return NLOPT_GN_ISRES;
  if (name == "G_MLSL_LDS") return NLOPT_G_MLSL_LDS;
  throw bad_value("optimizer.algorithm", name, "unknown algorithm");
}

bool native_constraints(const std::string& name) { return name == "LN_COBYLA" || name == "GN_ISRES"; }
bool is_global(const std::string& name) { return name[0] == 'G' || is_pagmo_algorithm(name); }

std::string result_text(nlopt_result r) {
  switch (r) {
    case NLOPT_SUCCESS: return "success";
    case NLOPT_STOPVAL_REACHED: return "stopval reached";
    case NLOPT_FTOL_REACHED: return "ftol reached (differences below tolerance / noise)";
    case NLOPT_XTOL_REACHED: return "xtol reached";
    case NLOPT_MAXEVAL_REACHED: return "NLopt maxeval reached";
    case NLOPT_MAXTIME_REACHED: return "max_time_s reached";
    case NLOPT_FORCED_STOP: return "forced stop";
    case NLOPT_ROUNDOFF_LIMITED: return "roundoff limited";
    case NLOPT_OUT_OF_MEMORY: return "out of memory";
    case NLOPT_INVALID_ARGS: return "invalid arguments";
    default: return fmt::format("NLopt failure {}", static_cast<int>(r));
  }
}

class Driver final : public PopulationHooks {
 public:
  Driver(const Study& s, const RunOptions& opt, Evaluator& ev, History& hist, Farm& farm, RunResult& res)
      : s_(s), opt_(opt), ev_(ev), hist_(hist), farm_(farm), res_(res), key_(ev.key()) {
    R_ = s.noise.replicates;
    max_points_ = opt.max_evals.value_or(s.command == "optimize" ? s.optimizer.max_evals : 1 << 30);
    require(max_points_ >= 1, "--max-evals", max_points_, "must be >= 1");
  }

  std::uint64_t seed_of(int r) const { return s_.seed + static_cast<std::uint64_t>(r); }

  std::string point_key(const std::map<std::string, double>& x) const {
    std::string k;
    for (const auto& [n, v] : x) k += fmt::format("|{}={:.12g}", n, v);
    return k;
  }

  std::vector<Task> tasks_for(const CandidateResult& c, int r0, int r1) const {
    std::vector<Task> t;
    for (int r = r0; r < r1; ++r) t.push_back(make_task(key_, Candidate{c.x}, seed_of(r), r));
    return t;
  }
  std::vector<Task> baseline_tasks() const {
    std::vector<Task> t;
    for (int r = 0; r < res_.baseline_replicates; ++r) t.push_back(make_task(key_, Candidate{}, seed_of(r), r, true));
    return t;
  }

  void aggregate(CandidateResult& c) {
    std::vector<double> f, tp;
    double fstd = 0, tstd = 0;
    c.n_ok = 0;
    c.error.clear();
    std::map<std::string, double> osum, gsum;
    std::map<std::string, std::string> reasons;
    std::vector<double> ratios;
    for (int r = 0; r < c.n; ++r) {
      const Record* rec = hist_.find(cache_key(key_, make_task(key_, Candidate{c.x}, seed_of(r), r)));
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

  /// One stderr line per finished evaluation (RunOptions::log), so a log
  /// file shows how far a long run is.
  void log_record(const Record& r, bool cached) const {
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
  std::vector<Record> run_tasks(const std::vector<Task>& tasks,
                                const std::function<void(std::size_t, const Record&, bool)>& also = {}) {
    return farm_.run(tasks, [&](std::size_t i, const Record& r, bool cached) {
      log_record(r, cached);
      if (also) also(i, r, cached);
    });
  }

  void progress_tick() {
    if (progress_) progress_->update(static_cast<double>(res_.candidates.size()),
                                     fmt::format("{} evaluated, {} cached", farm_.stats().evaluated, farm_.stats().cache_hits));
  }

  // ---- baseline
  void run_baseline() {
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
  void keep_baseline(const Evaluation& e) {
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

  void finish_baseline(const std::vector<double>& f, const std::vector<double>& t, double model_std) {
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
  int request(const std::map<std::string, double>& raw) {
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
  std::vector<int> evaluate_batch(const std::vector<std::map<std::string, double>>& raw) override {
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

  double violation(const CandidateResult& c) const override {
    double v = std::max(0.0, throughput_g(c));
    for (const auto& r : s_.rules) v += std::max(0.0, r.value(c.x) / rule_scale(r));
    for (const auto& [k, g] : c.constraints) v += std::max(0.0, g);
    return v;
  }
  RunResult& result() override { return res_; }

  /// Alternating projection onto the violated design rules and the box,
  /// then snapped to the grid.
  std::map<std::string, double> repair(std::map<std::string, double> x) const {
    for (int it = 0; it < 50; ++it) {
      bool moved = false;
      for (const auto& r : s_.rules) {
        const double g = r.value(x);
        if (g <= 0) continue;
        double nn = 0;
        for (const auto& [n, c] : r.coef) nn += c * c;
        for (const auto& [n, c] : r.coef) x[n] -= (g + 1e-12) * c / nn;
        moved = true;
      }
      for (const auto& v : s_.variables) x[v.name] = std::clamp(x[v.name], v.lower, v.upper);
      if (!moved) break;
    }
    auto snapped = snap_point(s_, x);
    if (rule_violation(s_, snapped) <= kFeasTol) return snapped;
    // Snapping broke a rule: try the neighbouring grid points.
    for (const auto& v : s_.variables) {
      const double g = v.grid();
      if (g <= 0) continue;
      for (double d : {g, -g}) {
        auto t = snapped;
        t[v.name] = std::clamp(t[v.name] + d, v.lower, v.upper);
        if (rule_violation(s_, t) <= kFeasTol) return t;
      }
    }
    return snapped;
  }

  std::map<std::string, double> to_map(const double* x) const {
    std::map<std::string, double> m;
    for (std::size_t i = 0; i < s_.variables.size(); ++i) m[s_.variables[i].name] = x[i];
    return m;
  }

  double scale() const {
    const double b = std::abs(res_.baseline_objective);
    return (std::isfinite(b) && b > 0) ? b : 1.0;
  }
  double fail_value() const { return 10.0 * std::max(scale(), worst_ok_) + 1.0; }

  double rule_scale(const LinearRule& r) const {
    double sc = 0;
    for (const auto& [n, c] : r.coef) {
      const Variable* v = s_.variable(n);
      sc += std::abs(c) * std::max(v->upper - v->lower, 1e-12);
    }
    return std::max(sc, 1e-12);
  }

  double throughput_g(const CandidateResult& c) const {
    if (!s_.throughput_constraint || !ev_.has_throughput()) return -1.0;
    if (c.n_ok == 0) return 1.0;
    return (1.0 - s_.throughput_tol) - c.throughput_ratio;
  }

  double objective(const double* x) {
    ++res_.nlopt_calls;
    const int i = request(to_map(x));
    const CandidateResult c = res_.candidates[static_cast<std::size_t>(i)];  // copy: request() may grow the vector
    double f;
    if (c.n_ok == 0 && !c.evaluated && c.rule_violation > kFeasTol) {
      // Not evaluated (the model has no design there): value of the
      // repaired (projected) design plus an exact penalty on the violation,
      // so the landscape stays continuous across the rule.
      const auto rep = repair(c.x);
      double f_rep = fail_value();
      if (rule_violation(s_, rep) <= kFeasTol) {
        const auto& cr = res_.candidates[static_cast<std::size_t>(request(rep))];
        if (cr.n_ok > 0) f_rep = cr.mean;
      }
      double p = 0;
      for (const auto& r : s_.rules) {
        const double g = r.value(c.x) / rule_scale(r);
        if (g > 0) p += g + g * g;
      }
      f = f_rep + s_.optimizer.penalty_weight * scale() * p;
      if (penalty_) return f;  // the penalty below would count the rules twice
    } else if (c.n_ok == 0) {
      f = fail_value() * (1.0 + c.rule_violation);
    } else {
      f = c.mean;
      worst_ok_ = std::max(worst_ok_, std::abs(f));
    }
    for (const auto& [k, g] : c.constraints)  // the model's own constraints: always a penalty
      if (g > 0) f += s_.optimizer.penalty_weight * scale() * (g + g * g);
    if (penalty_) {
      double p = 0;
      const double gt = throughput_g(c);
      if (gt > 0) p += gt + gt * gt;
      const auto m = to_map(x);
      for (const auto& r : s_.rules) {
        const double g = r.value(m) / rule_scale(r);
        if (g > 0) p += g + g * g;
      }
      f += s_.optimizer.penalty_weight * scale() * p;
    }
    return f;
  }

  double throughput_constraint(const double* x) {
    const int i = request(to_map(x));
    return throughput_g(res_.candidates[static_cast<std::size_t>(i)]);
  }

  // NLopt C callbacks: exceptions never cross into C.
  struct RuleCtx {
    Driver* d;
    const LinearRule* rule;
  };
  static double cb_objective(unsigned, const double* x, double*, void* data) {
    auto* d = static_cast<Driver*>(data);
    return d->guard([&] { return d->objective(x); }, 0.0);
  }
  static double cb_throughput(unsigned, const double* x, double*, void* data) {
    auto* d = static_cast<Driver*>(data);
    return d->guard([&] { return d->throughput_constraint(x); }, 0.0);
  }
  static double cb_rule(unsigned, const double* x, double*, void* data) {
    auto* rc = static_cast<RuleCtx*>(data);
    return rc->rule->value(rc->d->to_map(x));
  }
  template <typename F>
  double guard(F&& f, double dflt) {
    if (error_) return dflt;
    try {
      return f();
    } catch (const StopEvaluations&) {
      nlopt_force_stop(opt_handle_);
      return fail_value();
    } catch (...) {
      error_ = std::current_exception();
      nlopt_force_stop(opt_handle_);
      return dflt;
    }
  }

  void set_common(nlopt_opt o, const std::vector<double>& lb, const std::vector<double>& ub, bool outer) {
    const std::size_t n = lb.size();
    nlopt_set_lower_bounds(o, lb.data());
    nlopt_set_upper_bounds(o, ub.data());
    if (s_.optimizer.xtol_rel > 0) nlopt_set_xtol_rel(o, s_.optimizer.xtol_rel);
    if (s_.optimizer.ftol_rel > 0) nlopt_set_ftol_rel(o, s_.optimizer.ftol_rel);
    if (res_.ftol_abs > 0) nlopt_set_ftol_abs(o, res_.ftol_abs);
    std::vector<double> xabs(n, 0.0), step(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double g = s_.variables[i].grid();
      xabs[i] = g > 0 ? 0.5 * g : 0.0;
      step[i] = std::max(step_frac_ * (ub[i] - lb[i]), 2.0 * g);
      if (step[i] <= 0) step[i] = 1e-3;
    }
    nlopt_set_xtol_abs(o, xabs.data());
    nlopt_set_initial_step(o, step.data());
    if (s_.optimizer.population > 0) nlopt_set_population(o, static_cast<unsigned>(s_.optimizer.population));
    if (outer) {
      // Distinct points are capped by request(); this only bounds repeated
      // calls at already-evaluated (snapped) points.
      nlopt_set_maxeval(o, 50 * s_.optimizer.max_evals + 1000);
      if (s_.optimizer.max_time_s > 0) nlopt_set_maxtime(o, s_.optimizer.max_time_s);
    }
  }

  nlopt_opt make_sub(nlopt_algorithm a, const std::vector<double>& lb, const std::vector<double>& ub, bool global) {
    nlopt_opt sub = nlopt_create(a, static_cast<unsigned>(lb.size()));
    set_common(sub, lb, ub, false);
    // Sub-problems get a share of the budget so the outer loop can iterate.
    nlopt_set_maxeval(sub, std::max(global ? 30 : 20, s_.optimizer.max_evals / (global ? 4 : 3)));
    return sub;
  }

  /// One NLopt run of `alg` from x (in place); returns NLopt's result code.
  nlopt_result run_nlopt(const std::string& alg, std::vector<double>& x, double step_frac) {
    const std::size_t n = s_.variables.size();
    std::vector<double> lb(n), ub(n);
    for (std::size_t i = 0; i < n; ++i) {
      lb[i] = s_.variables[i].lower;
      ub[i] = s_.variables[i].upper;
    }
    step_frac_ = step_frac;
    const bool has_constraints = !s_.rules.empty() || (s_.throughput_constraint && ev_.has_throughput());
    std::string mode = s_.optimizer.constraint_handling;
    if (mode == "auto") mode = (!has_constraints || native_constraints(alg)) ? "native" : "auglag";
    penalty_ = (mode == "penalty") && has_constraints;
    if (!penalty_ && has_constraints && !native_constraints(alg)) mode = "auglag";

    auto make_alg = [&](bool outer) -> nlopt_opt {
      nlopt_opt o = nlopt_create(algorithm_id(alg), static_cast<unsigned>(n));
      set_common(o, lb, ub, outer);
      if (alg == "G_MLSL_LDS") {
        nlopt_opt loc = make_sub(algorithm_id(s_.optimizer.local_algorithm), lb, ub, false);
        nlopt_set_local_optimizer(o, loc);
        nlopt_destroy(loc);
      }
      return o;
    };
    const std::string inner = alg == "G_MLSL_LDS" ? fmt::format("G_MLSL_LDS({})", s_.optimizer.local_algorithm) : alg;
    nlopt_opt main = nullptr;
    std::string used;
    if (mode == "auglag") {
      main = nlopt_create(NLOPT_AUGLAG, static_cast<unsigned>(n));
      set_common(main, lb, ub, true);
      nlopt_opt sub = make_alg(false);
      nlopt_set_maxeval(sub, std::max(is_global(alg) ? 60 : 20, s_.optimizer.max_evals / (is_global(alg) ? 3 : 4)));
      nlopt_set_local_optimizer(main, sub);
      nlopt_destroy(sub);
      used = "AUGLAG(" + inner + ")";
    } else {
      main = make_alg(true);
      used = penalty_ ? "penalty(" + inner + ")" : inner;
    }
    res_.algorithm_used += (res_.algorithm_used.empty() ? "" : " + polish ") + used;
    opt_handle_ = main;
    nlopt_set_min_objective(main, &Driver::cb_objective, this);
    std::vector<RuleCtx> ctx;
    ctx.reserve(s_.rules.size());
    if (!penalty_) {
      if (s_.throughput_constraint && ev_.has_throughput())
        nlopt_add_inequality_constraint(main, &Driver::cb_throughput, this, 1e-8);
      for (const auto& r : s_.rules) {
        ctx.push_back(RuleCtx{this, &r});
        nlopt_add_inequality_constraint(main, &Driver::cb_rule, &ctx.back(), 1e-9);
      }
    }
    double fmin = 0;
    const nlopt_result rc = nlopt_optimize(main, x.data(), &fmin);
    nlopt_destroy(main);
    opt_handle_ = nullptr;
    if (error_) std::rethrow_exception(error_);
    return rc;
  }

  void run_optimize() {
    Progress prog("optimize", max_points_, opt_.progress);
    progress_ = &prog;
    run_baseline();
    res_.ftol_abs = std::max(s_.optimizer.ftol_abs, s_.noise.ftol_sigma * res_.sigma / std::sqrt(static_cast<double>(R_)));

    const std::size_t n = s_.variables.size();
    std::vector<double> x(n);
    const auto start = start_point(s_);
    for (std::size_t i = 0; i < n; ++i) x[i] = start.at(s_.variables[i].name);
    const std::string& alg = s_.optimizer.algorithm;
    const bool polish = is_global(alg) && s_.optimizer.polish && !is_multi_objective_algorithm(alg);
    nlopt_srand(s_.seed);
    if (polish) {
      // The split comes from the study's max_evals, not --max-evals, so a
      // capped run and its continuation follow the same path.
      phase_limit_ = std::max(1, static_cast<int>(std::lround(s_.optimizer.max_evals * (1.0 - s_.optimizer.polish_fraction))));
    }
    const bool pagmo = is_pagmo_algorithm(alg);
    nlopt_result rc = NLOPT_SUCCESS;
    std::string why;
    if (pagmo)
      why = run_population(s_, *this);
    else
      rc = run_nlopt(alg, x, s_.optimizer.initial_step);
    if (polish && !stopped_) {
      phase_over_ = false;
      phase_limit_ = 1 << 30;
      choose_best(false);
      if (res_.best >= 0) {
        const auto& b = res_.candidates[static_cast<std::size_t>(res_.best)];
        for (std::size_t i = 0; i < n; ++i) x[i] = b.x.at(s_.variables[i].name);
        rc = run_nlopt(s_.optimizer.local_algorithm, x, std::min(0.05, s_.optimizer.initial_step));
      }
    }
    res_.stop_reason = stopped_ ? stop_why_ : result_text(rc);
    if (pagmo && !stopped_) res_.stop_reason = polish ? why + "; polish: " + result_text(rc) : why;
    if (rc < 0 && rc != NLOPT_FORCED_STOP && rc != NLOPT_ROUNDOFF_LIMITED)
      res_.warnings.push_back("NLopt returned " + result_text(rc));
    prog.finish(res_.stop_reason);
    progress_ = nullptr;
    choose_best(true);
  }

  // ---- sweep
  std::vector<std::pair<std::map<std::string, double>, std::string>> sweep_points() const {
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

  void run_sweep() {
    auto pts = sweep_points();
    // De-duplicate identical (snapped) points, keep first label.
    std::vector<CandidateResult> cands;
    for (auto& [p, label] : pts) {
      auto x = snap_point(s_, p);
      const std::string pk = point_key(x);
      if (index_.count(pk)) continue;
      CandidateResult c;
      c.x = x;
      c.label = label;
      c.order = static_cast<int>(cands.size());
      c.rule_violation = rule_violation(s_, x);
      index_[pk] = c.order;
      cands.push_back(c);
    }
    if (static_cast<int>(cands.size()) > max_points_) {
      res_.stop_reason = fmt::format("max_evals reached ({} of {} points)", max_points_, cands.size());
      cands.resize(static_cast<std::size_t>(max_points_));
    } else {
      res_.stop_reason = fmt::format("all {} distinct points evaluated", cands.size());
    }
    res_.baseline_replicates = std::max(R_, s_.noise.sigma ? 1 : 2);
    std::vector<Task> tasks = baseline_tasks();
    for (auto& c : cands) {
      if (c.rule_violation > kFeasTol) {
        res_.warnings.push_back(fmt::format("point {} ({}) violates a design rule: not evaluated", c.order, c.label));
        c.error = "violates a design rule: not evaluated";
        continue;
      }
      c.n = R_;
      auto t = tasks_for(c, 0, R_);
      tasks.insert(tasks.end(), t.begin(), t.end());
    }
    Progress prog("sweep", static_cast<double>(tasks.size()), opt_.progress);
    std::size_t done = 0;
    auto recs = run_tasks(tasks, [&](std::size_t, const Record&, bool) {
      prog.update(static_cast<double>(++done),
                  fmt::format("{} evaluated, {} cached", farm_.stats().evaluated, farm_.stats().cache_hits));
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
      keep_baseline(rec.eval);
    }
    finish_baseline(f, t, model_std);
    for (auto& c : cands)
      if (c.n > 0) aggregate(c);
    res_.candidates = std::move(cands);
    choose_best(true);
  }

  // ---- best among candidates, noise-aware
  void choose_best(bool final_choice) {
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

 private:
  const Study& s_;
  const RunOptions& opt_;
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
  bool stopped_ = false, penalty_ = false;
  std::string stop_why_;
  double worst_ok_ = 0;
  double step_frac_ = 0.1;
  nlopt_opt opt_handle_ = nullptr;
  std::exception_ptr error_;
  Progress* progress_ = nullptr;
};

}  // namespace

std::string point_text(const std::map<std::string, double>& x) {
  std::string t;
  for (const auto& [n, v] : x) t += fmt::format("{}{}={:.6g}", t.empty() ? "" : " ", n, v);
  return t;
}

double mean_standard_error(const RunResult& r, const CandidateResult& c) {
  const double sd = r.sigma > 0 ? r.sigma : c.std;
  return sd / std::sqrt(static_cast<double>(std::max(c.n_ok, 1)));
}

RunResult run_study(const Study& s, const RunOptions& opt, const MpiSession& mpi) {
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
  FarmOptions fo = opt.farm;
  fo.retry_cached_failures = opt.retry_failed;
  Farm farm(*ev, hist, mpi.size(), fo);
  Driver d(s, opt, *ev, hist, farm, res);
  if (s.command == "optimize")
    d.run_optimize();
  else
    d.run_sweep();
  farm.stop();
  hist.flush();
  res.stats = farm.stats();
  res.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (!opt.out_dir.empty()) write_outputs(s, res, hist, *ev, opt);
  return res;
}

}  // namespace bionicwear::opt
