#include "design/util/params.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "design/util/error.hpp"

namespace bionicwear {

double parse_number(const std::string& key, const std::string& text) {
  if (text.empty()) throw bad_value(key, "''", "not a number");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') throw bad_value(key, "'" + text + "'", "not a finite number");
  if (!std::isfinite(v) || (errno == ERANGE && std::abs(v) > 1.0))
    throw bad_value(key, "'" + text + "'", "beyond the largest finite number (1.8e308)");
  if (errno == ERANGE)
    throw bad_value(key, "'" + text + "'",
                    "below the smallest normal number (2.2e-308): write 0 or a value of a physical size");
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
