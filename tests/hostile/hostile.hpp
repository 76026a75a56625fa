#pragma once
// Shared harness of the hostile-input suite: runs the CLI (BIONICWEAR_CLI)
// inside a fresh scratch folder holding the case's input files, and checks
// the exit code, that stderr names the culprit, and that the folder (and
// any device node named) is exactly as it was before the run.
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

namespace hostile {

namespace fs = std::filesystem;

struct Run {
  int code = -1;
  std::string out, err;
};

/// One bad input: files to lay in the scratch folder, the CLI arguments
/// (run with the scratch folder as working directory), the exit code
/// expected and the words stderr must contain (key, value, rule).
struct Case {
  std::string name;
  std::map<std::string, std::string> files;
  std::string args;
  int code = 2;
  std::vector<std::string> needles;
};

/// gtest prints a case by its name only.
inline void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

inline std::string source(const std::string& rel) { return std::string(BIONICWEAR_SOURCE_DIR) + "/" + rel; }

inline std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Every entry below `dir` (files with their contents, folders by name).
inline std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    m[rel] = e.is_regular_file() ? read_file(e.path()) : std::string("<dir>");
  }
  return m;
}

inline fs::path scratch(const std::string& name) {
  static int counter = 0;
  fs::path d = fs::path(::testing::TempDir()) /
               ("bw_hostile_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A scratch folder (scratch()) removed with the stderr file beside it
/// when the test ends, whatever it asserted.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) : dir_(scratch(name)) {}
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
    fs::remove(dir_.string() + ".stderr", ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const fs::path& path() const { return dir_; }

 private:
  fs::path dir_;
};

/// Runs `prefix BIONICWEAR_CLI args` in `dir` under a time limit.
inline Run run_in(const fs::path& dir, const std::string& args, int timeout_s = 60, const std::string& prefix = "") {
  const fs::path err_file = dir.string() + ".stderr";
  const std::string cmd = "cd '" + dir.string() + "' && timeout -s KILL " + std::to_string(timeout_s) + " " + prefix +
                          std::string(BIONICWEAR_CLI) + " " + args + " 2>'" + err_file.string() + "'";
  Run r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = read_file(err_file);
  fs::remove(err_file);
  return r;
}

/// Runs one case and asserts exit code, culprit named, nothing written.
inline void check(const Case& c) {
  SCOPED_TRACE(c.name + ": bionicwear " + c.args);
  const fs::path dir = scratch(c.name);
  for (const auto& [name, text] : c.files) {
    if (!name.empty() && name.back() == '/') {  // a folder
      fs::create_directories(dir / name);
      continue;
    }
    if (name.rfind("fifo:", 0) == 0) {  // a FIFO
      ::mkfifo((dir / name.substr(5)).c_str(), 0644);
      continue;
    }
    if (name.rfind("chr:", 0) == 0) {  // a character device like /dev/null (needs root)
      if (::mknod((dir / name.substr(4)).c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0)
        GTEST_SKIP() << "mknod needs root: no device node to test against";
      continue;
    }
    const fs::path p = dir / name;
    if (p.has_parent_path()) fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
  }
  const auto before = snapshot(dir);
  struct stat null_before {};
  ::stat("/dev/null", &null_before);
  const Run r = run_in(dir, c.args);
  EXPECT_EQ(r.code, c.code) << "stdout: " << r.out << "\nstderr: " << r.err;
  for (const auto& needle : c.needles)
    EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr lacks \"" << needle << "\":\n" << r.err;
  if (c.code == 2) {
    EXPECT_EQ(snapshot(dir), before) << "the run changed its folder";
    EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << r.err;
  }
  struct stat null_after {};
  ASSERT_EQ(::stat("/dev/null", &null_after), 0);
  EXPECT_TRUE(S_ISCHR(null_after.st_mode)) << "/dev/null is no longer a character device";
  fs::remove_all(dir);
}

inline std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string s = info.param.name;
  for (char& ch : s)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return s;
}

}  // namespace hostile
