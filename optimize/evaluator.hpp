#pragma once
// The optimiser's only view of a physical model: an Evaluator maps a design
// point (DesignPoint) plus a random seed to a noisy objective value and a
// throughput, and evaluates the smooth reference once (the baseline).
//
// Plugging in a new objective (e.g. the chute DEM) is one registry row:
//
//   std::unique_ptr<Evaluator> make_chute_abrasive(const ObjectiveConfig& cfg);
//   // in builtin_objectives() (optimize/objectives.cpp):
//   {"chute:abrasive", "DEM wear of the loading chute (a0-d0)", &make_chute_abrasive},
//
// The factory reads its own options from cfg.table (the study's
// [objective] table) through cfg.keys, so unknown keys are errors naming
// the key.  It runs once on every MPI rank, so it must be deterministic and
// must not write files.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "util/toml_reader.hpp"

namespace bionicwear::opt {

/// A design point: variable name -> value in the study's units (mm for
/// a0-j0, free units for the analytic x1..xn).  Values are already
/// snapped to the manufacturing grid when an Evaluator sees them.
struct DesignPoint {
  std::map<std::string, double> x;
};

/// A design rule a model states for its variables (a linear inequality in
/// the syntax of constraints.design_rules).
struct NamedRule {
  std::string name;        ///< e.g. "a0 >= b0 (particles can pass)"
  std::string expression;  ///< e.g. "a0 >= b0"
};

/// Result of one evaluation (one candidate, one seed/replicate).
struct Evaluation {
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< wear (volume or rate), minimised
  double objective_std = 0.0;   ///< noise estimate the model itself reports (0 if none)
  double throughput = std::numeric_limits<double>::quiet_NaN();  ///< steady outlet mass flow, same units as baseline
  double throughput_std = 0.0;
  bool ok = false;              ///< false: evaluation failed, `error` says why
  std::string error;
  nlohmann::json extra = nlohmann::json::object();  ///< model-specific numbers (per-zone wear, ...)
  /// Named objectives beyond `objective` (e.g. holdup, exit_speed, or an
  /// expression study's f1, f2); written to the history only when non-empty,
  /// so older history lines read back with empty maps.
  std::map<std::string, double> objectives;
  /// Named constraint values g <= 0 the model reports (expression studies).
  std::map<std::string, double> constraints;
  double wall_s = 0.0;          ///< filled in by the farm
};

nlohmann::json to_json(const Evaluation& e);
Evaluation evaluation_from_json(const nlohmann::json& j);

/// Optional hook: writes the design of a candidate as STL to `stl_path`
/// (only objectives that own a geometry provide one; analytic ones don't).
using DesignExport = std::function<void(const DesignPoint&, const std::filesystem::path& stl_path)>;

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  /// Evaluates `c` with random stream `seed` (common random numbers: the
  /// farm passes the same seed to every candidate for a given replicate).
  /// May throw; the farm turns an exception into ok = false.
  virtual Evaluation evaluate(const DesignPoint& c, std::uint64_t seed, int replicate) = 0;
  /// The smooth reference (chute without texture) under the same seed.
  /// Its throughput is the constraint's reference, its objective the
  /// baseline of the reduction %.
  virtual Evaluation evaluate_baseline(std::uint64_t seed, int replicate) = 0;
  /// Identity for the evaluation cache: objective + fidelity + options +
  /// model version.  Two evaluators with equal keys must give equal
  /// results for equal (candidate, seed).
  virtual std::string key() const = 0;
  /// True when the model reports a throughput (the constraint applies).
  virtual bool has_throughput() const { return true; }
  /// True when points violating the study's design rules must never be
  /// evaluated (e.g. a0 < b0 has no valid geometry).  The optimiser then
  /// returns a penalty value for them without calling evaluate().
  virtual bool needs_feasible_design() const { return false; }
  /// The design rules of the model's geometry over `variables` (the
  /// chute objectives: the texture's, from the design).  The study enforces
  /// them and may add its own (merge_design_rules).
  virtual std::vector<NamedRule> design_rules(const std::vector<std::string>& variables) const {
    (void)variables;
    return {};
  }
  /// Allowed variable names (empty: any name).
  virtual std::vector<std::string> allowed_variables() const { return {}; }
  /// Names of the objectives this model reports in Evaluation::objectives
  /// (selectable in optimizer.objectives besides "wear" and
  /// "throughput_ratio").  The expression objective's default objectives.
  virtual std::vector<std::string> objective_names() const { return {}; }
  /// Value of objective `name` (one of objective_names()) in an evaluation
  /// of this model; the default reads Evaluation::objectives.  A model may
  /// compute it from Evaluation::extra instead, so histories written before
  /// it named the objective still serve from the cache.  NaN when missing.
  virtual double named_objective(const Evaluation& e, const std::string& name) const {
    const auto it = e.objectives.find(name);
    return it == e.objectives.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
  }
  /// Objective `name` of an evaluation as the optimiser ranks it, told
  /// whether it is maximised: a model that aggregates over operating points
  /// takes the worst point by that direction.  Default: named_objective().
  virtual double directed_objective(const Evaluation& e, const std::string& name, bool maximise) const {
    (void)maximise;
    return named_objective(e, name);
  }
  /// The throughput ratio of a candidate's evaluation against the smooth
  /// reference's evaluations (one per baseline replicate), for models that
  /// compare point by point (robust objectives).  Empty: the optimiser's
  /// throughput / mean smooth throughput.
  virtual std::optional<double> throughput_ratio(const Evaluation& e, const std::vector<Evaluation>& baseline) const {
    (void)e;
    (void)baseline;
    return std::nullopt;
  }
  /// True when the model reports the "blockage" constraint
  /// (constraints.blockage = true needs it).
  virtual bool has_blockage() const { return false; }
  /// STL export of a design, or an empty function.
  virtual DesignExport design_export() const { return {}; }
};

struct ObjectiveConfig {
  std::string name;                       ///< e.g. "analytic:sphere"
  const toml::table* table = nullptr;     ///< the study's [objective] table (may be null)
  TomlReader* keys = nullptr;             ///< reads cfg.table with strict key checking
  std::vector<std::string> variables;     ///< variable names the study declares
  std::filesystem::path study_dir;        ///< for relative paths in the table
  bool blockage = false;                  ///< constraints.blockage: report the "blockage" constraint
  double blockage_tol = 0.02;             ///< constraints.blockage_tol (default: throughput_tol)
};

using EvaluatorFactory = std::function<std::unique_ptr<Evaluator>(const ObjectiveConfig&)>;

struct ObjectiveEntry {
  std::string name;
  std::string description;
  EvaluatorFactory factory;
};

/// All objectives known by name (analytic ones, later the chute).
const std::vector<ObjectiveEntry>& builtin_objectives();
/// Adds an entry at run time (tests, plug-ins).  Replaces an equal name.
void register_objective(ObjectiveEntry entry);
/// Builds the named evaluator; InputError "study.objective = NAME: unknown
/// objective (known: ...)" for an unknown name.  Calls cfg.keys->finish().
std::unique_ptr<Evaluator> make_evaluator(ObjectiveConfig cfg);

}  // namespace bionicwear::opt
