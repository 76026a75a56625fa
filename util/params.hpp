#pragma once
// Strict parsing of user-supplied numbers and key=value lists (CLI
// `analytic MODEL k=v ...`, `verify --set k=v`).
#include <map>
#include <string>
#include <vector>

namespace bionicwear {

/// Parses a whole string as a finite, normal (or zero) double; throws
/// InputError naming the rule it breaks: not a number (trailing junk
/// included), nan/inf, out of a double's range, subnormal.
double parse_number(const std::string& key, const std::string& text);

/// Splits "k=v" tokens into a map.  Throws InputError on a token without
/// '=' or an empty key, and on a key given twice.
std::map<std::string, std::string> parse_key_values(const std::vector<std::string>& tokens);

}  // namespace bionicwear
