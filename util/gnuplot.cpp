#include "util/gnuplot.hpp"

#include <unistd.h>

#include <cstdlib>

#include "util/atomic_file.hpp"

namespace bionicwear {

std::string gnuplot_executable() {
  const char* env = std::getenv("BIONICWEAR_GNUPLOT");
  std::string exe = env && *env ? env : "/usr/bin/gnuplot";
  return ::access(exe.c_str(), X_OK) == 0 ? exe : std::string();
}

bool run_gnuplot_script(const std::filesystem::path& dir, const std::string& name, const std::string& script,
                        std::string* warning) {
  write_file_atomic(dir / name, script);
  return run_gnuplot_file(dir, name, warning);
}

bool run_gnuplot_file(const std::filesystem::path& dir, const std::string& name, std::string* warning) {
  const std::string exe = gnuplot_executable();
  if (exe.empty()) {
    if (warning) *warning = "gnuplot not found: PNG/SVG plots skipped, data and .gp scripts written (install gnuplot-nox)";
    return false;
  }
  const std::string cmd = "cd '" + dir.string() + "' && '" + exe + "' '" + name + "' > /dev/null 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    if (warning) *warning = "gnuplot failed on " + (dir / name).string();
    return false;
  }
  return true;
}

}  // namespace bionicwear
