#pragma once
// Typed errors for bad input.  Every message names the key, the value and
// the rule that was broken, e.g.
//   a0 = 1.5 mm: rule a0 >= b0 (b0 = 2.0 mm)
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace bionicwear {

/// Bad user input (study file, CLI argument, design parameter).  The CLI
/// prints what() on one line and exits with code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run that failed for physical reasons (blow-up, non-finite state).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Builds "KEY = VALUE: RULE".
template <typename V>
InputError bad_value(const std::string& key, const V& value, const std::string& rule) {
  return InputError(fmt::format("{} = {}: {}", key, value, rule));
}

/// Throws bad_value(key, value, rule) unless ok.
template <typename V>
void require(bool ok, const std::string& key, const V& value, const std::string& rule) {
  if (!ok) throw bad_value(key, value, rule);
}

}  // namespace bionicwear
