// NLopt searches over a study's candidates: local (COBYLA, BOBYQA, Sbplx,
// Nelder-Mead) and global (DIRECT-L, CRS2, ISRES, MLSL) algorithms, design
// rules and the throughput constraint handled natively, by AUGLAG or by an
// exact penalty; a pagmo population run with an NLopt polish of its best.
#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>

#include <fmt/format.h>

#include "optimize/candidates.hpp"
#include "util/error.hpp"
#include "util/progress.hpp"

namespace bionicwear::opt {
namespace {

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

class NloptSearch {
 public:
  explicit NloptSearch(CandidateBook& book) : book_(book), s_(book.study()), res_(book.result()), ev_(book.evaluator()) {}

  void run() {
    Progress prog("optimize", book_.max_points(), book_.options().progress);
    book_.set_progress(&prog);
    book_.run_baseline();
    res_.ftol_abs = std::max(s_.optimizer.ftol_abs, s_.noise.ftol_sigma * res_.sigma / std::sqrt(static_cast<double>(book_.replicates())));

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
      book_.set_phase_limit(
          std::max(1, static_cast<int>(std::lround(s_.optimizer.max_evals * (1.0 - s_.optimizer.polish_fraction)))));
    }
    const bool pagmo = is_pagmo_algorithm(alg);
    nlopt_result rc = NLOPT_SUCCESS;
    std::string why;
    if (pagmo)
      why = run_population(s_, book_);
    else
      rc = run_nlopt(alg, x, s_.optimizer.initial_step);
    if (polish && !book_.stopped()) {
      book_.open_phase();
      book_.choose_best(false);
      if (res_.best >= 0) {
        const auto& b = res_.candidates[static_cast<std::size_t>(res_.best)];
        for (std::size_t i = 0; i < n; ++i) x[i] = b.x.at(s_.variables[i].name);
        rc = run_nlopt(s_.optimizer.local_algorithm, x, std::min(0.05, s_.optimizer.initial_step));
      }
    }
    res_.stop_reason = book_.stopped() ? book_.stop_why() : result_text(rc);
    if (pagmo && !book_.stopped()) res_.stop_reason = polish ? why + "; polish: " + result_text(rc) : why;
    if (rc < 0 && rc != NLOPT_FORCED_STOP && rc != NLOPT_ROUNDOFF_LIMITED)
      res_.warnings.push_back("NLopt returned " + result_text(rc));
    prog.finish(res_.stop_reason);
    book_.set_progress(nullptr);
    book_.choose_best(true);
  }

 private:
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

  double objective(const double* x) {
    ++res_.nlopt_calls;
    const int i = book_.request(to_map(x));
    const CandidateResult c = res_.candidates[static_cast<std::size_t>(i)];  // copy: book_.request() may grow the vector
    double f;
    if (c.n_ok == 0 && !c.evaluated && c.rule_violation > kFeasTol) {
      // Not evaluated (the model has no design there): value of the
      // repaired (projected) design plus an exact penalty on the violation,
      // so the landscape stays continuous across the rule.
      const auto rep = repair(c.x);
      double f_rep = fail_value();
      if (rule_violation(s_, rep) <= kFeasTol) {
        const auto& cr = res_.candidates[static_cast<std::size_t>(book_.request(rep))];
        if (cr.n_ok > 0) f_rep = cr.mean;
      }
      double p = 0;
      for (const auto& r : s_.rules) {
        const double g = r.value(c.x) / book_.rule_scale(r);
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
      const double gt = book_.throughput_g(c);
      if (gt > 0) p += gt + gt * gt;
      const auto m = to_map(x);
      for (const auto& r : s_.rules) {
        const double g = r.value(m) / book_.rule_scale(r);
        if (g > 0) p += g + g * g;
      }
      f += s_.optimizer.penalty_weight * scale() * p;
    }
    return f;
  }

  double throughput_constraint(const double* x) {
    const int i = book_.request(to_map(x));
    return book_.throughput_g(res_.candidates[static_cast<std::size_t>(i)]);
  }

  // NLopt C callbacks: exceptions never cross into C.
  struct RuleCtx {
    NloptSearch* d;
    const LinearRule* rule;
  };
  static double cb_objective(unsigned, const double* x, double*, void* data) {
    auto* d = static_cast<NloptSearch*>(data);
    return d->guard([&] { return d->objective(x); }, 0.0);
  }
  static double cb_throughput(unsigned, const double* x, double*, void* data) {
    auto* d = static_cast<NloptSearch*>(data);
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
      // Distinct points are capped by book_.request(); this only bounds repeated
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
    nlopt_set_min_objective(main, &NloptSearch::cb_objective, this);
    std::vector<RuleCtx> ctx;
    ctx.reserve(s_.rules.size());
    if (!penalty_) {
      if (s_.throughput_constraint && ev_.has_throughput())
        nlopt_add_inequality_constraint(main, &NloptSearch::cb_throughput, this, 1e-8);
      for (const auto& r : s_.rules) {
        ctx.push_back(RuleCtx{this, &r});
        nlopt_add_inequality_constraint(main, &NloptSearch::cb_rule, &ctx.back(), 1e-9);
      }
    }
    double fmin = 0;
    const nlopt_result rc = nlopt_optimize(main, x.data(), &fmin);
    nlopt_destroy(main);
    opt_handle_ = nullptr;
    if (error_) std::rethrow_exception(error_);
    return rc;
  }

  CandidateBook& book_;
  const Study& s_;
  RunResult& res_;
  Evaluator& ev_;
  bool penalty_ = false;
  double worst_ok_ = 0;
  double step_frac_ = 0.1;
  nlopt_opt opt_handle_ = nullptr;
  std::exception_ptr error_;
};

}  // namespace

void run_optimize(CandidateBook& book) { NloptSearch(book).run(); }

}  // namespace bionicwear::opt
