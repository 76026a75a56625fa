#include "optimize/expression.hpp"

#include <muParser.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <random>
#include <regex>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/error.hpp"

namespace bionicwear::opt {
namespace {

std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

double gauss(std::uint64_t s) {
  std::mt19937_64 rng(s);
  return std::normal_distribution<double>(0.0, 1.0)(rng);
}

struct Expr {
  std::string key;   ///< "f1", "g2"
  std::string text;  ///< as written
  std::string lhs, rhs;  ///< constraint: lhs <= rhs (rhs empty for objectives)
};

/// Splits "A <= B" / "A >= B" at the one top-level comparison into A - B <= 0.
Expr split_constraint(const std::string& key, const std::string& text) {
  std::vector<std::size_t> at;
  for (std::size_t p = 0; p + 1 < text.size(); ++p)
    if ((text[p] == '<' || text[p] == '>') && text[p + 1] == '=') at.push_back(p);
  const std::string shown = "\"" + text + "\"";
  if (at.size() != 1)
    throw bad_value("objective." + key, shown,
                    "a constraint is one comparison \"A <= B\" or \"A >= B\" (holds when true)");
  const std::size_t p = at.front();
  Expr e{key, text, text.substr(0, p), text.substr(p + 2)};
  if (text[p] == '>') std::swap(e.lhs, e.rhs);
  return e;
}

class ExpressionEvaluator final : public Evaluator {
 public:
  ExpressionEvaluator(std::vector<std::string> vars, std::vector<Expr> f, std::vector<Expr> g, double noise,
                      double common)
      : vars_(std::move(vars)), f_(std::move(f)), g_(std::move(g)), noise_(noise), common_(common),
        values_(vars_.size(), 0.0) {
    for (const auto& e : f_) parsers_.push_back(make_parser(e, e.text));
    for (const auto& e : g_) parsers_.push_back(make_parser(e, "(" + e.lhs + ") - (" + e.rhs + ")"));
  }

  Evaluation evaluate(const DesignPoint& c, std::uint64_t seed, int /*replicate*/) override {
    std::lock_guard lock(m_);
    std::uint64_t h = 0x5eed;
    for (std::size_t i = 0; i < vars_.size(); ++i) {
      auto it = c.x.find(vars_[i]);
      if (it == c.x.end()) throw std::runtime_error("candidate lacks variable " + vars_[i]);
      values_[i] = it->second;
      std::uint64_t bits;
      std::memcpy(&bits, &it->second, sizeof bits);
      h = mix(h ^ bits);
    }
    Evaluation e;
    e.ok = true;
    for (std::size_t k = 0; k < parsers_.size(); ++k) {
      const bool objective = k < f_.size();
      const Expr& ex = objective ? f_[k] : g_[k - f_.size()];
      double v = parsers_[k]->Eval();
      if (objective && noise_ > 0) {
        const std::uint64_t salt = mix(0xF00D + k);
        v += noise_ * (std::sqrt(common_) * gauss(mix(seed ^ salt)) +
                       std::sqrt(1.0 - common_) * gauss(mix(mix(seed ^ salt) ^ h)));
      }
      if (!std::isfinite(v) && e.ok) {
        e.ok = false;
        e.error = fmt::format("{} = \"{}\" is not finite here", ex.key, ex.text);
      }
      (objective ? e.objectives : e.constraints)[ex.key] = v;
    }
    e.objective = e.objectives.at(f_.front().key);
    e.objective_std = noise_;
    return e;
  }

  Evaluation evaluate_baseline(std::uint64_t, int) override {
    Evaluation e;
    e.objective = 0.0;
    e.objective_std = noise_;
    e.ok = true;
    return e;
  }

  std::string key() const override {
    nlohmann::json j;
    j["vars"] = vars_;
    for (const auto& e : f_) j["f"][e.key] = e.text;
    for (const auto& e : g_) j["g"][e.key] = e.text;
    j["noise"] = noise_;
    j["nc"] = common_;
    return "expression@v1" + j.dump();
  }
  bool has_throughput() const override { return false; }
  std::vector<std::string> objective_names() const override {
    std::vector<std::string> n;
    for (const auto& e : f_) n.push_back(e.key);
    return n;
  }

 private:
  std::unique_ptr<mu::Parser> make_parser(const Expr& e, const std::string& formula) {
    auto p = std::make_unique<mu::Parser>();
    const std::string key = "objective." + e.key, shown = "\"" + e.text + "\"";
    try {
      for (std::size_t i = 0; i < vars_.size(); ++i) p->DefineVar(vars_[i], &values_[i]);
      p->SetExpr(formula);
      (void)p->Eval();  // muparser parses on the first evaluation
      if (p->GetNumResults() != 1) throw bad_value(key, shown, "one expression, no commas");
    } catch (const mu::Parser::exception_type& ex) {
      const bool unknown = ex.GetCode() == mu::ecUNASSIGNABLE_TOKEN;
      if (unknown)
        throw bad_value(key, shown,
                        fmt::format("names {}, which is not a study variable (variables: {})", ex.GetToken(),
                                    fmt::join(vars_, ", ")));
      throw bad_value(key, shown, "expression does not parse (muparser syntax, ^ is power): " + ex.GetMsg());
    }
    return p;
  }

  std::vector<std::string> vars_;
  std::vector<Expr> f_, g_;
  double noise_, common_;
  std::vector<double> values_;  ///< bound to the parsers by pointer: never resized
  std::vector<std::unique_ptr<mu::Parser>> parsers_;
  std::mutex m_;
};

}  // namespace

std::unique_ptr<Evaluator> make_expression_evaluator(const ObjectiveConfig& cfg) {
  TomlReader& k = *cfg.keys;
  require(!cfg.variables.empty(), "variables", "(none)", "an expression objective needs at least one variable");
  std::vector<std::pair<int, Expr>> f, g;
  static const std::regex fkey("f([1-9][0-9]*)"), gkey("g([1-9][0-9]*)");
  if (cfg.table)
    for (auto&& [kk, v] : *cfg.table) {
      const std::string key(kk.str());
      std::smatch m;
      const bool is_f = std::regex_match(key, m, fkey);
      if (!is_f && !std::regex_match(key, m, gkey)) continue;  // finish() reports it
      const int n = std::stoi(m[1].str());
      const std::string text = k.string(key, "");
      require(!text.empty(), k.path(key), "\"\"", "an expression over the study variables");
      if (is_f)
        f.emplace_back(n, Expr{key, text, text, ""});
      else
        g.emplace_back(n, split_constraint(key, text));
    }
  auto by_number = [](const auto& a, const auto& b) { return a.first < b.first; };
  std::sort(f.begin(), f.end(), by_number);
  std::sort(g.begin(), g.end(), by_number);
  for (std::size_t i = 0; i < f.size(); ++i)
    require(f[i].first == static_cast<int>(i + 1), fmt::format("objective.f{}", i + 1), "(missing)",
            fmt::format("objectives are numbered f1, f2, ... without gaps (found {})", f[i].second.key));
  require(!f.empty(), "objective.f1", "(missing)", "an expression objective names at least f1 = \"...\"");
  std::vector<Expr> fe, ge;
  for (auto& [n, e] : f) fe.push_back(e);
  for (auto& [n, e] : g) ge.push_back(e);
  const double noise = k.number("noise", 0.0);
  require(noise >= 0, k.path("noise"), noise, "must be >= 0");
  const double common = k.number("noise_common", 0.5);
  require(common >= 0 && common <= 1, k.path("noise_common"), common, "must be in [0, 1]");
  return std::make_unique<ExpressionEvaluator>(cfg.variables, fe, ge, noise, common);
}

}  // namespace bionicwear::opt
