#include "util/metadata.hpp"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <string>
#include <vector>

#include "bionicwear/version.hpp"

namespace bionicwear {
namespace {
std::vector<std::string>& command_line() {
  static std::vector<std::string> v;
  return v;
}
}  // namespace

void set_command_line(int argc, const char* const* argv) {
  command_line().assign(argv, argv + argc);
}

std::string version_string() {
  return std::string(kVersion) + " (git " + kGitRevision + ", model " + kModelHash + ")";
}

std::string model_version() { return std::string(kVersion) + "+" + kModelHash; }

nlohmann::json run_metadata() {
  nlohmann::json j;
  j["version"] = kVersion;
  j["git"] = kGitRevision;
  j["model"] = kModelHash;
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  j["created_utc"] = buf;
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) == 0) j["host"] = host;
  if (!command_line().empty()) j["command"] = command_line();
  return j;
}

}  // namespace bionicwear
