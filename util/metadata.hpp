#pragma once
// Provenance written next to every result: version, git revision, time,
// host, command line.
#include <nlohmann/json.hpp>

namespace bionicwear {

/// {"version", "git", "model", "created_utc", "host"} plus "command" when
/// the CLI registered it with set_command_line().  "git" and "model" are
/// stamped at build time (scripts/stamp.cmake).
nlohmann::json run_metadata();
void set_command_line(int argc, const char* const* argv);
std::string version_string();  ///< "0.1.0 (git abc123, model 0123456789ab)"
/// What caches key on: "0.1.0+<model hash>", the hash of the sources that
/// can change a result (design/, mesher/, dem/, the chute case/objective)
/// and the compiler and flags.  Docs, tests, reports and the optimiser do
/// not enter it.
std::string model_version();

}  // namespace bionicwear
