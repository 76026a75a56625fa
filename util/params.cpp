#include "util/params.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "util/error.hpp"

namespace bionicwear {

double parse_number(const std::string& key, const std::string& text) {
  if (text.empty()) throw bad_value(key, "''", "not a number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const std::string shown = "'" + text + "'";
  if (end == text.c_str() || *end != '\0') throw bad_value(key, shown, "not a finite number");
  if (std::isnan(v) || (std::isinf(v) && errno != ERANGE)) throw bad_value(key, shown, "not a finite number (nan/inf)");
  if (std::isinf(v) || (errno == ERANGE && std::fabs(v) >= 1.0))
    throw bad_value(key, shown, "out of the range of a double (rule: |x| <= 1.8e308)");
  if (v != 0 && std::fabs(v) < std::numeric_limits<double>::min())
    throw bad_value(key, shown, "is finite but subnormal (0 < |x| < 2.2e-308, below the smallest normal double): "
                                "use 0 or a value of magnitude >= 2.2e-308");
  if (errno == ERANGE && v == 0)
    throw bad_value(key, shown, "underflows to 0 (|x| < 4.9e-324, below the smallest double): use 0 if 0 is meant");
  return v;
}

std::map<std::string, std::string> parse_key_values(const std::vector<std::string>& tokens) {
  std::map<std::string, std::string> out;
  for (const auto& t : tokens) {
    const auto eq = t.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("argument '" + t + "': expected key=value");
    auto key = t.substr(0, eq);
    if (!out.emplace(key, t.substr(eq + 1)).second) throw bad_value(key, t.substr(eq + 1), "key given twice");
  }
  return out;
}

}  // namespace bionicwear
