#pragma once
// Helpers shared by the optimiser's test files: study text to a Study,
// the InputError a text raises, scratch folders, the CLI, and reading
// back what a run wrote.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "util/error.hpp"
#include "optimize/study.hpp"

namespace bionicwear::opt::test {

inline Study study_from(const std::string& text, const std::string& command = "optimize") {
  return parse_study(toml::parse(text), "test.toml", command);
}

/// The InputError's message for `text` (a test failure if there is none).
inline std::string expect_input_error(const std::string& text, const std::string& command = "optimize") {
  try {
    study_from(text, command);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return {};
}

/// A scratch path, removed (not created).
inline std::string tmpdir(const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / fmt::format("bionicwear_opt_{}_{}", name, ::getpid());
  std::filesystem::remove_all(p);
  return p.string();
}
/// A scratch folder, empty.
inline std::string made_tmpdir(const std::string& name) {
  const std::string p = tmpdir(name);
  std::filesystem::create_directories(p);
  return p;
}

inline int sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
inline std::string cli() { return BIONICWEAR_CLI; }
inline std::string source(const std::string& rel) { return std::string(BIONICWEAR_SOURCE_DIR) + "/" + rel; }

inline std::string read_text(const std::string& f) {
  std::ifstream in(f);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
/// The shipped study studies/`name` with the first `from` replaced by `to`
/// (when given), parsed for `command` (optimize or sweep).  Objectives it
/// names must be registered first.
inline Study shipped_study(const std::string& name, const std::string& from = {}, const std::string& to = {},
                           const std::string& command = "optimize") {
  const std::string file = source("studies/" + name);
  std::string text = read_text(file);
  if (!from.empty()) {
    const auto at = text.find(from);
    if (at == std::string::npos) throw std::logic_error("test: '" + from + "' not in " + name);
    text.replace(at, from.size(), to);
  }
  return parse_study(toml::parse(text), file, command);
}
inline nlohmann::json read_json(const std::string& f) {
  std::ifstream in(f);
  return nlohmann::json::parse(in);
}
inline std::vector<nlohmann::json> read_history(const std::string& dir) {
  std::vector<nlohmann::json> v;
  std::ifstream in(dir + "/history.jsonl");
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) v.push_back(nlohmann::json::parse(line));
  return v;
}

/// A study the CLI must refuse before it writes anything: `text` written
/// to DIR/study.toml, `bionicwear optimize` on it exits 2, its stderr names
/// `expect1` and `expect2` (key = value, rule), and DIR/out does not exist.
inline void expect_refused(const std::string& dir, const std::string& text, const std::string& expect1,
                           const std::string& expect2) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/study.toml") << text;
  EXPECT_EQ(sh(cli() + " optimize " + dir + "/study.toml -o " + dir + "/out -q 2> " + dir + "/err.txt"), 2) << text;
  const std::string err = read_text(dir + "/err.txt");
  EXPECT_NE(err.find(expect1), std::string::npos) << err;
  EXPECT_NE(err.find(expect2), std::string::npos) << err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << "nothing written";
}

}  // namespace bionicwear::opt::test
