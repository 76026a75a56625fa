#pragma once
// Registry of the closed-form wear models (thesis ch. 2, 4.2.5, 5, 6, 7).
//
// Each model has a kebab-case name, a description citing its equations,
// a parameter list (name, unit, default = the thesis value where one
// exists, allowed domain) and a pure function from the resolved inputs
// (SI units; angles in degrees where the name ends in _deg) to named
// outputs.  The CLI `bionicwear analytic` is a thin layer over this file.
//
// Adding a model = one physics function in its own header + one row in
// registry.cpp + one test.
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace bionicwear::analytic {

/// Allowed values of a parameter: lo (<|<=) value (<|<=) hi.
struct Domain {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;
  bool integer = false;  ///< value must be a whole number (e.g. an exponent-set row)
  bool contains(double v) const;
  std::string describe() const;  ///< e.g. "(0, inf)", "[0, 90]", "{1, 2, 3}"
};

/// Common domains.
Domain positive();      ///< (0, inf)
Domain non_negative();  ///< [0, inf)
Domain any_finite();    ///< (-inf, inf)
Domain interval(double lo, double hi, bool lo_open = false, bool hi_open = false);
Domain integers(int lo, int hi);

struct Parameter {
  std::string name;                     ///< CLI key, e.g. "R1", "theta0_deg"
  std::string unit;                     ///< e.g. "m", "m^2/N", "deg", "-"
  std::optional<double> default_value;  ///< thesis value; nullopt = required
  Domain domain;
  std::string description;              ///< meaning and source of the default
};

/// Resolved inputs, keyed by parameter name.
using Inputs = std::map<std::string, double>;
/// Named outputs in a fixed, meaningful order.
using Outputs = std::vector<std::pair<std::string, double>>;

struct Model {
  std::string name;         ///< kebab-case, e.g. "roberts-chute"
  std::string equations;    ///< e.g. "6.1-6.3"
  std::string description;  ///< one paragraph, equations and conventions
  std::vector<Parameter> parameters;
  std::function<Outputs(const Inputs&)> evaluate;
};

/// All registered models, in a stable order.
const std::vector<Model>& models();

/// The model called `name`; throws InputError
/// "model = NAME: unknown model (known: ...)".
const Model& find_model(const std::string& name);

/// Parses and validates user-supplied key=value texts against the model's
/// parameter list: unknown keys, non-numbers, missing required parameters
/// and values outside the domain throw InputError "KEY = VALUE: RULE".
/// Defaults fill the rest.
Inputs resolve_inputs(const Model& model, const std::map<std::string, std::string>& given);

/// Same for numeric inputs (library use).
Inputs resolve_inputs(const Model& model, const Inputs& given);

/// resolve_inputs + evaluate; returns
/// {"model": name, "equations": ..., "inputs": {...}, "outputs": {...}}.
nlohmann::ordered_json run_model(const std::string& name,
                                 const std::map<std::string, std::string>& given);

/// Convenience for tests and other modules: evaluate by name with numeric
/// overrides and return the output called `output` (throws InputError if
/// there is none).
double evaluate_output(const std::string& name, const Inputs& given, const std::string& output);

/// Description of every model for `analytic list --json`.
nlohmann::ordered_json models_json();

}  // namespace bionicwear::analytic
