#pragma once
// The shipped design files, for the mesher tests.
#include <filesystem>
#include <string>

#include "design/design.hpp"

namespace bionicwear::mesher::test_files {
inline std::filesystem::path designs() {
  return std::filesystem::path(BIONICWEAR_SOURCE_DIR) / "studies" / "designs";
}
inline design::Design load(const std::string& name) { return design::load_design(designs() / (name + ".toml")); }
}  // namespace bionicwear::mesher::test_files
