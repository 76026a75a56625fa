// Objective registry, strict TOML key reading and the analytic test
// objectives (sphere, Rosenbrock, constrained quadratic, noisy variants,
// sleep benchmark).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/error.hpp"
#include "optimize/evaluator.hpp"
#include "optimize/expression.hpp"

namespace bionicwear::opt {

// ---------------------------------------------------------------- JSON ----
namespace {
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
double num_of(const nlohmann::json& j, const char* k) {
  auto it = j.find(k);
  if (it == j.end() || !it->is_number()) return std::numeric_limits<double>::quiet_NaN();
  return it->get<double>();
}
}  // namespace

nlohmann::json to_json(const Evaluation& e) {
  nlohmann::json j;
  j["objective"] = num(e.objective);
  j["objective_std"] = num(e.objective_std);
  j["throughput"] = num(e.throughput);
  j["throughput_std"] = num(e.throughput_std);
  j["ok"] = e.ok;
  if (!e.error.empty()) j["error"] = e.error;
  if (!e.extra.empty()) j["extra"] = e.extra;
  for (const auto& [k, v] : e.objectives) j["objectives"][k] = num(v);
  for (const auto& [k, v] : e.constraints) j["constraints"][k] = num(v);
  j["wall_s"] = e.wall_s;
  return j;
}

Evaluation evaluation_from_json(const nlohmann::json& j) {
  Evaluation e;
  e.objective = num_of(j, "objective");
  e.objective_std = num_of(j, "objective_std");
  if (!std::isfinite(e.objective_std)) e.objective_std = 0;
  e.throughput = num_of(j, "throughput");
  e.throughput_std = num_of(j, "throughput_std");
  if (!std::isfinite(e.throughput_std)) e.throughput_std = 0;
  e.ok = j.value("ok", false);
  e.error = j.value("error", std::string());
  if (j.contains("extra")) e.extra = j["extra"];
  for (const char* k : {"objectives", "constraints"}) {
    auto it = j.find(k);
    if (it == j.end() || !it->is_object()) continue;
    auto& m = std::string(k) == "objectives" ? e.objectives : e.constraints;
    for (const auto& [name, v] : it->items()) m[name] = num_of(*it, name.c_str());
  }
  e.wall_s = j.value("wall_s", 0.0);
  return e;
}

// ------------------------------------------------------------ analytic ----
namespace {

std::uint64_t splitmix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double normal_from(std::uint64_t s) {
  std::mt19937_64 rng(s);
  std::normal_distribution<double> nd(0.0, 1.0);
  return nd(rng);
}

enum class Fn { Sphere, Rosenbrock };

struct AnalyticOptions {
  Fn fn = Fn::Sphere;
  std::vector<double> center, weights, throughput_coeffs;
  double throughput0 = 1.0, baseline_throughput = 1.0, baseline_objective = NAN;
  double noise = 0.0, noise_common = 0.5, throughput_noise = 0.0;
  double duration_s = 0.0;
  double baseline_duration_s = -1;  ///< < 0: same as duration_s
  bool spin = false;
  std::map<std::string, double> fail_above;
};

/// f(x) = sum w_i (x_i - c_i)^2 (sphere / quadratic) or the Rosenbrock
/// chain; throughput(x) = throughput0 + sum t_i x_i; optional Gaussian
/// noise sigma * (sqrt(common) z(seed) + sqrt(1 - common) z(seed, x)), so
/// that common random numbers cancel part of the noise in differences.
class AnalyticEvaluator final : public Evaluator {
 public:
  AnalyticEvaluator(std::string name, std::vector<std::string> vars, AnalyticOptions o)
      : name_(std::move(name)), vars_(std::move(vars)), o_(std::move(o)) {
    const size_t n = vars_.size();
    auto fit = [&](std::vector<double>& v, double fill, const char* key) {
      if (v.empty()) v.assign(n, fill);
      require(v.size() == n, std::string("objective.") + key, fmt::format("{}", v),
              fmt::format("needs one entry per variable ({})", n));
    };
    fit(o_.center, o_.fn == Fn::Rosenbrock ? 1.0 : 0.0, "center");
    fit(o_.weights, 1.0, "weights");
    fit(o_.throughput_coeffs, 0.0, "throughput_coeffs");
    if (!std::isfinite(o_.baseline_objective)) o_.baseline_objective = f(std::vector<double>(n, 0.0));
  }

  double f(const std::vector<double>& x) const {
    double s = 0;
    if (o_.fn == Fn::Sphere) {
      for (size_t i = 0; i < x.size(); ++i) s += o_.weights[i] * (x[i] - o_.center[i]) * (x[i] - o_.center[i]);
    } else {
      if (x.size() == 1) return (1 - x[0]) * (1 - x[0]);
      for (size_t i = 0; i + 1 < x.size(); ++i)
        s += 100 * (x[i + 1] - x[i] * x[i]) * (x[i + 1] - x[i] * x[i]) + (1 - x[i]) * (1 - x[i]);
    }
    return s;
  }

  double noise_at(std::uint64_t seed, std::uint64_t point_hash, double sigma, std::uint64_t salt) const {
    if (sigma <= 0) return 0;
    const double zc = normal_from(splitmix(seed ^ salt));
    const double zp = normal_from(splitmix(splitmix(seed ^ salt) ^ point_hash));
    return sigma * (std::sqrt(o_.noise_common) * zc + std::sqrt(1 - o_.noise_common) * zp);
  }

  void burn(double duration_s) const {
    if (duration_s <= 0) return;
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
    if (o_.spin) {
      volatile double sink = 0;
      while (std::chrono::steady_clock::now() < until) sink = sink + 1.0;
    } else {
      std::this_thread::sleep_until(until);
    }
  }

  Evaluation evaluate(const DesignPoint& c, std::uint64_t seed, int /*replicate*/) override {
    std::vector<double> x;
    std::uint64_t h = 0x12345;
    for (const auto& v : vars_) {
      auto it = c.x.find(v);
      if (it == c.x.end()) throw std::runtime_error("candidate lacks variable " + v);
      x.push_back(it->second);
      std::uint64_t bits;
      std::memcpy(&bits, &it->second, sizeof bits);
      h = splitmix(h ^ bits);
    }
    for (const auto& [v, lim] : o_.fail_above)
      if (c.x.at(v) > lim) throw std::runtime_error(fmt::format("simulated failure: {} = {} > {}", v, c.x.at(v), lim));
    burn(o_.duration_s);
    Evaluation e;
    e.objective = f(x) + noise_at(seed, h, o_.noise, 0xA);
    e.objective_std = o_.noise;
    double t = o_.throughput0;
    for (size_t i = 0; i < x.size(); ++i) t += o_.throughput_coeffs[i] * x[i];
    e.throughput = t + noise_at(seed, h, o_.throughput_noise, 0xB);
    e.throughput_std = o_.throughput_noise;
    e.ok = true;
    return e;
  }

  Evaluation evaluate_baseline(std::uint64_t seed, int /*replicate*/) override {
    burn(o_.baseline_duration_s < 0 ? o_.duration_s : o_.baseline_duration_s);
    Evaluation e;
    e.objective = o_.baseline_objective + noise_at(seed, 0xBA5E, o_.noise, 0xA);
    e.objective_std = o_.noise;
    e.throughput = o_.baseline_throughput + noise_at(seed, 0xBA5E, o_.throughput_noise, 0xB);
    e.throughput_std = o_.throughput_noise;
    e.ok = true;
    return e;
  }

  std::string key() const override {
    nlohmann::json j;
    j["fn"] = o_.fn == Fn::Sphere ? "sphere" : "rosenbrock";
    j["vars"] = vars_;
    j["center"] = o_.center;
    j["weights"] = o_.weights;
    j["tc"] = o_.throughput_coeffs;
    j["t0"] = o_.throughput0;
    j["bt"] = o_.baseline_throughput;
    j["bo"] = o_.baseline_objective;
    j["noise"] = o_.noise;
    j["nc"] = o_.noise_common;
    j["tn"] = o_.throughput_noise;
    j["fail"] = o_.fail_above;
    // duration_s/spin do not change results: sweeps timed with different
    // durations may share a cache.
    return name_ + "@v1" + j.dump();
  }

 private:
  std::string name_;
  std::vector<std::string> vars_;
  AnalyticOptions o_;
};

/// Factory for one analytic objective with the given defaults.
EvaluatorFactory analytic_factory(AnalyticOptions defaults, bool constrained_defaults) {
  return [defaults, constrained_defaults](const ObjectiveConfig& cfg) -> std::unique_ptr<Evaluator> {
    AnalyticOptions o = defaults;
    TomlReader& k = *cfg.keys;
    const size_t n = cfg.variables.size();
    require(n >= 1, "variables", n, "an analytic objective needs at least one variable");
    for (const auto& v : cfg.variables)
      require((v.size() >= 2 && v[0] == 'x' && std::all_of(v.begin() + 1, v.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) ||
                  (v.size() == 2 && v[0] >= 'a' && v[0] <= 'j' && v[1] == '0'),
              "variables." + v, v, "unknown variable: analytic objectives take x1, x2, ... or the design names a0-j0");
    if (constrained_defaults) {
      o.center.assign(n, 3.0);
      o.throughput_coeffs.assign(n, -0.01);
      o.throughput0 = 1.02;
    }
    o.center = k.numbers("center", o.center);
    o.weights = k.numbers("weights", o.weights);
    o.throughput_coeffs = k.numbers("throughput_coeffs", o.throughput_coeffs);
    o.throughput0 = k.number("throughput0", o.throughput0);
    o.baseline_throughput = k.number("baseline_throughput", o.baseline_throughput);
    o.baseline_objective = k.number("baseline_objective", o.baseline_objective);
    o.noise = k.number("noise", o.noise);
    require(o.noise >= 0, k.path("noise"), o.noise, "must be >= 0");
    o.noise_common = k.number("noise_common", o.noise_common);
    require(o.noise_common >= 0 && o.noise_common <= 1, k.path("noise_common"), o.noise_common, "must be in [0, 1]");
    o.throughput_noise = k.number("throughput_noise", o.throughput_noise);
    require(o.throughput_noise >= 0, k.path("throughput_noise"), o.throughput_noise, "must be >= 0");
    o.duration_s = k.number("duration_s", o.duration_s);
    require(o.duration_s >= 0 && o.duration_s <= 3600, k.path("duration_s"), o.duration_s, "must be in [0, 3600] s");
    o.baseline_duration_s = k.number("baseline_duration_s", o.baseline_duration_s);
    o.spin = k.boolean("spin", o.spin);
    if (const toml::node* fa = k.get("fail_above")) {
      const toml::table* t = fa->as_table();
      if (!t) throw bad_value(k.path("fail_above"), "?", "must be a table {variable = limit}");
      for (auto&& [vk, vv] : *t) {
        const std::string v(vk.str());
        require(std::find(cfg.variables.begin(), cfg.variables.end(), v) != cfg.variables.end(),
                k.path("fail_above." + v), v, "not a study variable");
        auto lim = vv.value<double>();
        if (!lim) throw bad_value(k.path("fail_above." + v), "?", "must be a number");
        o.fail_above[v] = *lim;
      }
    }
    return std::make_unique<AnalyticEvaluator>(cfg.name, cfg.variables, o);
  };
}

std::vector<ObjectiveEntry>& registry() {
  static std::vector<ObjectiveEntry> r = [] {
    AnalyticOptions sphere, rosen, noisy, sleep;
    rosen.fn = Fn::Rosenbrock;
    noisy.noise = 0.02;
    sleep.duration_s = 0.1;
    AnalyticOptions noisy_rosen = rosen;
    noisy_rosen.noise = 0.02;
    return std::vector<ObjectiveEntry>{
        {"analytic:sphere", "sum w_i (x_i - c_i)^2, throughput throughput0 + t.x (default constant)",
         analytic_factory(sphere, false)},
        {"analytic:rosenbrock", "Rosenbrock chain, minimum 0 at (1, ..., 1)", analytic_factory(rosen, false)},
        {"analytic:constrained-quadratic",
         "sum (x_i - 3)^2 with throughput 1.02 - 0.01 sum x_i: tol 0.02 gives sum x_i <= 4",
         analytic_factory(sphere, true)},
        {"analytic:noisy-quadratic", "constrained-quadratic plus Gaussian noise (default sigma 0.02)",
         analytic_factory(noisy, true)},
        {"analytic:noisy-rosenbrock", "Rosenbrock plus Gaussian noise (default sigma 0.02)",
         analytic_factory(noisy_rosen, false)},
        {"analytic:sleep", "sphere that sleeps (or spins) duration_s per evaluation: farm benchmark",
         analytic_factory(sleep, false)},
        {"expression", "muparser expressions f1, f2, ... (objectives) and g1, ... (constraints) over the study variables",
         &make_expression_evaluator},
        // Later: {"chute:abrasive", ..., &make_chute_abrasive}, {"chute:erosive", ...}.
    };
  }();
  return r;
}

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace

const std::vector<ObjectiveEntry>& builtin_objectives() { return registry(); }

void register_objective(ObjectiveEntry entry) {
  std::lock_guard lock(registry_mutex());
  auto& r = registry();
  for (auto& e : r)
    if (e.name == entry.name) {
      e = std::move(entry);
      return;
    }
  r.push_back(std::move(entry));
}

std::unique_ptr<Evaluator> make_evaluator(ObjectiveConfig cfg) {
  TomlReader fallback(cfg.table, "", "objective");
  if (!cfg.keys) cfg.keys = &fallback;
  EvaluatorFactory factory;
  {
    std::lock_guard lock(registry_mutex());
    std::vector<std::string> names;
    for (const auto& e : registry()) {
      names.push_back(e.name);
      if (e.name == cfg.name) factory = e.factory;
    }
    if (!factory) throw bad_value("study.objective", cfg.name, fmt::format("unknown objective (known: {})", fmt::join(names, ", ")));
  }
  auto ev = factory(cfg);
  cfg.keys->finish();
  const auto allowed = ev->allowed_variables();
  if (!allowed.empty())
    for (const auto& v : cfg.variables)
      require(std::find(allowed.begin(), allowed.end(), v) != allowed.end(), "variables." + v, v,
              fmt::format("not a variable of {} (allowed: {})", cfg.name, fmt::join(allowed, ", ")));
  return ev;
}

}  // namespace bionicwear::opt
