#pragma once
// design_from_toml on a toml++ table (separate header: toml++ is heavy).
#include <string>

#include <toml++/toml.h>

#include "design/design.hpp"

namespace bionicwear::design {

/// Parses a design TOML table (schema in docs/geometry.md).  Unknown keys
/// are rejected by name; mm and degrees in the file, SI in the result.
/// `source` names the file in error messages.
DesignParams design_from_toml(const toml::table& table, const std::string& source = "design");

}  // namespace bionicwear::design
