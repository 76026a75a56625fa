#include "analytic/registry.hpp"

#include <cmath>
#include <set>

#include <fmt/format.h>

#include "util/params.hpp"
#include "util/error.hpp"
#include "util/params.hpp"

namespace bionicwear::analytic {

namespace detail {
std::vector<Model> build_models();  // registry_models.cpp
}

bool Domain::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  if (integer && std::floor(v) != v) return false;
  return true;
}

namespace {
std::string num(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return fmt::format("{}", v);
}
}  // namespace

std::string Domain::describe() const {
  if (integer) {
    std::string s = "{";
    for (int i = static_cast<int>(lo); i <= static_cast<int>(hi); ++i)
      s += (i == static_cast<int>(lo) ? "" : ", ") + std::to_string(i);
    return s + "}";
  }
  return fmt::format("{}{}, {}{}", lo_open ? "(" : "[", num(lo), num(hi), hi_open ? ")" : "]");
}

Domain positive() { return Domain{0.0, std::numeric_limits<double>::infinity(), true, true}; }
Domain non_negative() { return Domain{0.0, std::numeric_limits<double>::infinity(), false, true}; }
Domain any_finite() { return Domain{}; }
Domain interval(double lo, double hi, bool lo_open, bool hi_open) {
  return Domain{lo, hi, lo_open, hi_open};
}
Domain integers(int lo, int hi) { return Domain{double(lo), double(hi), false, false, true}; }

const std::vector<Model>& models() {
  static const std::vector<Model> all = detail::build_models();
  return all;
}

const Model& find_model(const std::string& name) {
  for (const auto& m : models())
    if (m.name == name) return m;
  std::string known;
  for (const auto& m : models()) known += (known.empty() ? "" : ", ") + m.name;
  throw bad_value("model", name, "unknown model (known: " + known + ")");
}

namespace {
const Parameter* find_parameter(const Model& model, const std::string& key) {
  for (const auto& p : model.parameters)
    if (p.name == key) return &p;
  return nullptr;
}

std::string parameter_names(const Model& model) {
  std::string s;
  for (const auto& p : model.parameters) s += (s.empty() ? "" : ", ") + p.name;
  return s;
}

Inputs resolve(const Model& model, const Inputs& given) {
  for (const auto& [key, value] : given) {
    if (!find_parameter(model, key))
      throw bad_value(key, value,
                      fmt::format("unknown parameter of model {} (parameters: {})", model.name,
                                  parameter_names(model)));
  }
  Inputs out;
  for (const auto& p : model.parameters) {
    const auto it = given.find(p.name);
    double v;
    if (it != given.end()) {
      v = it->second;
    } else if (p.default_value) {
      v = *p.default_value;
    } else {
      throw InputError(fmt::format("{} = (missing): required parameter of model {} [{}], allowed {}",
                                   p.name, model.name, p.unit, p.domain.describe()));
    }
    require(p.domain.contains(v), p.name, v,
            fmt::format("must lie in {} [{}] ({})", p.domain.describe(), p.unit, p.description));
    out[p.name] = v;
  }
  return out;
}
}  // namespace

Inputs resolve_inputs(const Model& model, const Inputs& given) { return resolve(model, given); }

Inputs resolve_inputs(const Model& model, const std::map<std::string, std::string>& given) {
  Inputs numeric;
  for (const auto& [key, text] : given) {
    if (!find_parameter(model, key))
      throw bad_value(key, text,
                      fmt::format("unknown parameter of model {} (parameters: {})", model.name,
                                  parameter_names(model)));
    numeric[key] = parse_number(key, text);
  }
  return resolve(model, numeric);
}

namespace {
nlohmann::ordered_json to_json(const Model& model, const Inputs& in, const Outputs& out) {
  nlohmann::ordered_json j;
  j["model"] = model.name;
  j["equations"] = model.equations;
  auto& ji = j["inputs"] = nlohmann::ordered_json::object();
  for (const auto& p : model.parameters) ji[p.name] = in.at(p.name);
  auto& jo = j["outputs"] = nlohmann::ordered_json::object();
  for (const auto& [k, v] : out) {
    if (std::isfinite(v))
      jo[k] = v;
    else
      jo[k] = nullptr;  // JSON has no inf/nan; null = "not defined for these inputs"
  }
  return j;
}
}  // namespace

nlohmann::ordered_json run_model(const std::string& name,
                                 const std::map<std::string, std::string>& given) {
  const Model& m = find_model(name);
  const Inputs in = resolve_inputs(m, given);
  return to_json(m, in, m.evaluate(in));
}

double evaluate_output(const std::string& name, const Inputs& given, const std::string& output) {
  const Model& m = find_model(name);
  const Outputs out = m.evaluate(resolve_inputs(m, given));
  for (const auto& [k, v] : out)
    if (k == output) return v;
  throw bad_value("output", output, "model " + name + " has no such output");
}

nlohmann::ordered_json models_json() {
  nlohmann::ordered_json arr = nlohmann::ordered_json::array();
  for (const auto& m : models()) {
    nlohmann::ordered_json jm;
    jm["name"] = m.name;
    jm["equations"] = m.equations;
    jm["description"] = m.description;
    auto& jp = jm["parameters"] = nlohmann::ordered_json::array();
    for (const auto& p : m.parameters) {
      nlohmann::ordered_json e;
      e["name"] = p.name;
      e["unit"] = p.unit;
      if (p.default_value)
        e["default"] = *p.default_value;
      else
        e["default"] = nullptr;
      e["domain"] = p.domain.describe();
      e["description"] = p.description;
      jp.push_back(e);
    }
    arr.push_back(jm);
  }
  return arr;
}

}  // namespace bionicwear::analytic
