// pagmo2 population algorithms over the evaluation farm (see population.hpp).
#include "optimize/population.hpp"

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/gaco.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/utils/generic.hpp>
#include <pagmo/utils/hypervolume.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::opt {

std::vector<double> minimised_objectives(const Study& s, const CandidateResult& c) {
  std::vector<double> f;
  for (const auto& spec : s.optimizer.objectives) {
    const auto it = c.objectives.find(spec.name);
    const double v = it == c.objectives.end() ? NAN : it->second;
    f.push_back(spec.maximise ? -v : v);
  }
  return f;
}

/// a dominates b (minimisation).
bool dominates(const std::vector<double>& a, const std::vector<double>& b) {
  bool better = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] > b[i]) return false;
    if (a[i] < b[i]) better = true;
  }
  return better;
}

namespace {

bool all_finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

/// Shared state of one pagmo run: the problem and the batch evaluator
/// hold a pointer to it (pagmo copies both).
class Context {
 public:
  Context(const Study& s, PopulationHooks& h) : s_(s), h_(h), m_(s.optimizer.objectives.size()) {
    worst_.assign(m_, NAN);
  }

  std::size_t nobj() const { return m_; }
  std::size_t dim() const { return s_.variables.size(); }

  /// Evaluates a flat batch of decision vectors as one farm batch; returns
  /// the flat penalised fitness.  `generation`: counts as a generation.
  pagmo::vector_double evaluate(const pagmo::vector_double& dvs, bool generation) {
    const std::size_t n = dim(), k = dvs.size() / n;
    std::vector<std::map<std::string, double>> xs(k);
    for (std::size_t i = 0; i < k; ++i)
      for (std::size_t j = 0; j < n; ++j) xs[i][s_.variables[j].name] = dvs[i * n + j];
    RunResult& r = h_.result();
    const std::size_t before = r.candidates.size();
    std::vector<int> idx;
    try {
      idx = h_.evaluate_batch(xs);
    } catch (const StopEvaluations&) {
      for (std::size_t c = before; c < r.candidates.size(); ++c) r.candidates[c].generation = generation_;
      throw;
    }
    for (std::size_t c = before; c < r.candidates.size(); ++c) r.candidates[c].generation = generation_;
    // Worst values first (in batch order), so the penalties of this batch
    // do not depend on the order inside it.
    for (int i : idx) {
      const auto f = minimised_objectives(s_, r.candidates[static_cast<std::size_t>(i)]);
      for (std::size_t o = 0; o < m_; ++o)
        if (std::isfinite(f[o])) worst_[o] = std::isfinite(worst_[o]) ? std::max(worst_[o], f[o]) : f[o];
    }
    pagmo::vector_double out;
    out.reserve(k * m_);
    for (int i : idx) {
      const auto fit = fitness(r.candidates[static_cast<std::size_t>(i)]);
      out.insert(out.end(), fit.begin(), fit.end());
    }
    if (generation) end_generation();
    return out;
  }

  void end_generation() {
    RunResult& r = h_.result();
    auto& p = r.population;
    if (generation_ > 0) p.generations = generation_;
    p.evaluations_history.push_back(r.points_evaluated);
    if (m_ >= 2) {
      if (p.hv_reference.empty()) p.hv_reference = reference_from(r);
      std::vector<std::vector<double>> pts;
      for (int i : pareto_front(s_, r)) pts.push_back(minimised_objectives(s_, r.candidates[static_cast<std::size_t>(i)]));
      p.hv_history.push_back(p.hv_reference.empty() ? NAN : hypervolume_of(pts, p.hv_reference));
    } else {
      double best = NAN;
      for (const auto& c : r.candidates)
        if (c.feasible) {
          const double f = minimised_objectives(s_, c)[0];
          if (!std::isfinite(best) || f < best) best = f;
        }
      p.best_history.push_back(best);
    }
    ++generation_;
  }

 private:
  pagmo::vector_double fitness(const CandidateResult& c) const {
    const double v = h_.violation(c);
    const double w = s_.optimizer.penalty_weight * (v + v * v);
    auto f = minimised_objectives(s_, c);
    const bool ok = c.n_ok > 0 && all_finite(f);
    for (std::size_t o = 0; o < m_; ++o) {
      if (!ok) {
        const double worst = std::isfinite(worst_[o]) ? worst_[o] : 0.0;
        f[o] = worst + std::max(1.0, std::abs(worst)) * (1.0 + w);
      } else {
        f[o] += std::max(1.0, std::abs(f[o])) * w;
      }
    }
    return f;
  }

  /// max_i + 0.1 (max_i - min_i) over the feasible points so far.
  std::vector<double> reference_from(const RunResult& r) const {
    std::vector<double> lo(m_, INFINITY), hi(m_, -INFINITY);
    bool any = false;
    for (const auto& c : r.candidates) {
      const auto f = minimised_objectives(s_, c);
      if (!c.feasible || !all_finite(f)) continue;
      any = true;
      for (std::size_t o = 0; o < m_; ++o) {
        lo[o] = std::min(lo[o], f[o]);
        hi[o] = std::max(hi[o], f[o]);
      }
    }
    if (!any) return {};
    std::vector<double> ref(m_);
    for (std::size_t o = 0; o < m_; ++o) {
      const double span = hi[o] - lo[o];
      ref[o] = hi[o] + (span > 0 ? 0.1 * span : 0.1 * std::max(1.0, std::abs(hi[o])));
    }
    return ref;
  }

  const Study& s_;
  PopulationHooks& h_;
  std::size_t m_;
  std::vector<double> worst_;
  int generation_ = 0;
};

/// The pagmo user-defined problem: box bounds, fitness through the farm.
struct FarmProblem {
  Context* ctx = nullptr;
  pagmo::vector_double lb, ub;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return ctx->evaluate(x, false); }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const { return {lb, ub}; }
  pagmo::vector_double::size_type get_nobj() const { return ctx->nobj(); }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
  std::string get_name() const { return "bionicwear study"; }
};

/// The batch fitness evaluator: one generation = one farm batch.
struct FarmBfe {
  Context* ctx = nullptr;
  pagmo::vector_double operator()(const pagmo::problem&, const pagmo::vector_double& dvs) const {
    return ctx->evaluate(dvs, true);
  }
};

pagmo::algorithm make_algorithm(const Study& s, Context& ctx) {
  const auto& o = s.optimizer;
  const unsigned gen = static_cast<unsigned>(o.generations);
  const unsigned seed = static_cast<unsigned>(s.seed * 2654435761ULL + 17);
  const pagmo::bfe b{FarmBfe{&ctx}};
  if (o.algorithm == "pagmo:nsga2") {
    pagmo::nsga2 a(gen, 0.95, 10., 1.0 / static_cast<double>(ctx.dim()), 50., seed);
    a.set_bfe(b);
    return pagmo::algorithm{a};
  }
  if (o.algorithm == "pagmo:pso_gen") {
    const unsigned neighb = std::min(4u, static_cast<unsigned>(o.population) - 1u);
    pagmo::pso_gen a(gen, 0.7298, 2.05, 2.05, 0.5, 5u, 2u, std::max(1u, neighb), false, seed);
    a.set_bfe(b);
    return pagmo::algorithm{a};
  }
  if (o.algorithm == "pagmo:gaco") {
    const unsigned ker = std::min(63u, static_cast<unsigned>(o.population));
    pagmo::gaco a(gen, ker, 1.0, 0., 0.01, 1u, 7u, 100000u, 100000u, 0., false, seed);
    a.set_bfe(b);
    return pagmo::algorithm{a};
  }
  throw bad_value("optimizer.algorithm", o.algorithm, "unknown pagmo algorithm");
}

}  // namespace

std::vector<int> pareto_front(const Study& s, const RunResult& r) {
  std::vector<int> cand;
  std::vector<std::vector<double>> f;
  for (const auto& c : r.candidates) {
    if (!c.feasible) continue;
    auto v = minimised_objectives(s, c);
    if (!all_finite(v)) continue;
    cand.push_back(c.order);
    f.push_back(std::move(v));
  }
  std::vector<int> front;
  for (std::size_t i = 0; i < cand.size(); ++i) {
    bool keep = true;
    for (std::size_t j = 0; j < cand.size() && keep; ++j)
      if (j != i && (dominates(f[j], f[i]) || (j < i && f[j] == f[i]))) keep = false;
    if (keep) front.push_back(cand[i]);
  }
  return front;
}

double hypervolume_of(const std::vector<std::vector<double>>& points, const std::vector<double>& ref) {
  std::vector<pagmo::vector_double> inside;
  for (const auto& p : points) {
    bool in = p.size() == ref.size();
    for (std::size_t i = 0; in && i < p.size(); ++i) in = p[i] < ref[i];
    if (in) inside.push_back(p);
  }
  if (inside.empty()) return 0.0;
  return pagmo::hypervolume(inside, true).compute(ref);
}

std::string run_population(const Study& s, PopulationHooks& hooks) {
  RunResult& r = hooks.result();
  r.population.used = true;
  r.population.multi_objective = s.optimizer.objectives.size() >= 2;
  r.population.hv_reference = s.optimizer.hv_reference;
  r.algorithm_used = fmt::format("{} (population {}, {} generations, seed {})", s.optimizer.algorithm,
                                 s.optimizer.population, s.optimizer.generations, s.seed);
  Context ctx(s, hooks);
  FarmProblem udp;
  udp.ctx = &ctx;
  for (const auto& v : s.variables) {
    udp.lb.push_back(v.lower);
    udp.ub.push_back(v.upper);
  }
  pagmo::problem prob{udp};
  // The initial population: seeded random points, the start design first
  // when every variable has a start, then the optimizer.initial designs;
  // evaluated as one batch.
  const std::size_t np = static_cast<std::size_t>(s.optimizer.population), n = s.variables.size();
  pagmo::detail::random_engine_type rng(static_cast<unsigned>(s.seed * 40503ULL + 7));
  pagmo::vector_double dvs;
  const bool all_start = has_start_design(s);
  const std::size_t first_initial = all_start ? 1 : 0;
  for (std::size_t i = 0; i < np; ++i) {
    pagmo::vector_double x = pagmo::random_decision_vector(prob, rng);
    if (i == 0 && all_start)
      for (std::size_t j = 0; j < n; ++j) x[j] = *s.variables[j].start;
    if (i >= first_initial && i - first_initial < s.optimizer.initial.size())
      for (std::size_t j = 0; j < n; ++j) x[j] = s.optimizer.initial[i - first_initial].x.at(s.variables[j].name);
    dvs.insert(dvs.end(), x.begin(), x.end());
  }
  try {
    const auto fit = ctx.evaluate(dvs, true);
    pagmo::population pop(prob, 0u, static_cast<unsigned>(s.seed + 1));
    const std::size_t m = ctx.nobj();
    for (std::size_t i = 0; i < np; ++i)
      pop.push_back(pagmo::vector_double(dvs.begin() + static_cast<long>(i * n), dvs.begin() + static_cast<long>((i + 1) * n)),
                    pagmo::vector_double(fit.begin() + static_cast<long>(i * m), fit.begin() + static_cast<long>((i + 1) * m)));
    pagmo::algorithm algo = make_algorithm(s, ctx);
    pop = algo.evolve(pop);
  } catch (const StopEvaluations& e) {
    ctx.end_generation();  // the partial generation counts
    return e.why;
  }
  return fmt::format("{} generations done", s.optimizer.generations);
}

std::vector<ActiveConstraint> active_constraints(const Study& s, const std::map<std::string, double>& x) {
  std::vector<ActiveConstraint> out;
  for (const auto& v : s.variables) {
    const auto it = x.find(v.name);
    if (it == x.end() || v.upper <= v.lower) continue;
    const double tol = std::max(0.5 * v.grid(), 1e-6 * (v.upper - v.lower));
    const bool lo = it->second <= v.lower + tol, hi = it->second >= v.upper - tol;
    if (!lo && !hi) continue;
    out.push_back({v.name, fmt::format("{} = {:.6g} is at its {} bound: widen the range to learn more", v.name,
                                       it->second, hi ? "upper" : "lower")});
  }
  for (const auto& r : s.rules) {
    double scale = 0;
    for (const auto& [n, c] : r.coef) {
      const Variable* v = s.variable(n);
      scale += std::abs(c) * std::max(v ? std::max(v->grid(), 1e-6 * (v->upper - v->lower)) : 1e-6, 1e-12);
    }
    const double g = r.value(x);
    if (g <= 1e-9 && g >= -scale)
      out.push_back({r.name, fmt::format("design rule \"{}\"{} holds with equality (within a grid step): relaxing it "
                                         "may lower the objective",
                                         r.text, r.name == r.text ? "" : " (" + r.name + ")")});
  }
  return out;
}

}  // namespace bionicwear::opt
