#pragma once
// Provenance written next to every result: version, git revision, time,
// host, command line.
#include <nlohmann/json.hpp>

namespace bionicwear {

/// {"version", "git", "created_utc", "host"} plus "command" when the CLI
/// registered it with set_command_line().
nlohmann::json run_metadata();
void set_command_line(int argc, const char* const* argv);
std::string version_string();  ///< "0.1.0 (git abc123)"

}  // namespace bionicwear
