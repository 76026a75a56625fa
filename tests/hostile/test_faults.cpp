// Faults around the output folder and the MPI farm: a live run's folder is
// locked, --force clears another study's folder, a run killed with SIGKILL
// mid-optimisation resumes without losing or repeating an evaluation, and an
// error on one MPI rank ends the whole job at once.
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "util/error.hpp"
#include "util/output_dir.hpp"
#include "hostile.hpp"

namespace {

namespace fs = std::filesystem;
using hostile::run_in;

const std::string kQuadratic = hostile::source("studies/opt/quadratic_cobyla.toml");

std::vector<nlohmann::json> history(const fs::path& dir) {
  std::vector<nlohmann::json> v;
  std::ifstream in(dir / "history.jsonl");
  std::string line;
  while (std::getline(in, line))
    if (!line.empty()) v.push_back(nlohmann::json::parse(line));
  return v;
}

const char* kSleepy = R"([study]
name = "sleepy"
objective = "analytic:sleep"
[objective]
duration_s = 0.08
baseline_duration_s = 0.0
[noise]
sigma = 0.0
[variables.x1]
lower = -2.0
upper = 2.0
start = 1.5
[variables.x2]
lower = -2.0
upper = 2.0
start = -1.0
[optimizer]
algorithm = "LN_COBYLA"
max_evals = 24
)";

TEST(OutputFolder, ALiveRunLocksItsFolder) {
  const hostile::ScratchDir scratch_dir("lock");
  const fs::path& dir = scratch_dir.path();
  const bionicwear::OutputDir held(dir / "out", {"optimize", "someone else", false, true});
  const auto r = run_in(dir, "optimize '" + kQuadratic + "' -o out -q --no-plots");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("another run"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "history.jsonl"));
}

TEST(OutputFolder, ForceClearsAnotherStudysFolder) {
  const hostile::ScratchDir scratch_dir("force");
  const fs::path& dir = scratch_dir.path();
  fs::create_directories(dir / "out");
  std::ofstream(dir / "out" / ".bionicwear.owner") << "optimize other objective=analytic:sphere\n";
  std::ofstream(dir / "out" / "history.jsonl") << "{\"not\": \"ours\"}\n";
  std::ofstream(dir / "out" / "notes.txt") << "old";
  ASSERT_EQ(run_in(dir, "optimize '" + kQuadratic + "' -o out -q --no-plots").code, 2);
  EXPECT_TRUE(fs::exists(dir / "out" / "notes.txt"));
  const auto r = run_in(dir, "optimize '" + kQuadratic + "' -o out -q --no-plots --force");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "notes.txt"));
  const auto h = history(dir / "out");
  ASSERT_FALSE(h.empty());
  for (const auto& j : h) EXPECT_TRUE(j.contains("eval")) << j.dump();
  // The folder is now this study's: a rerun resumes it (nothing new).
  ASSERT_EQ(run_in(dir, "optimize '" + kQuadratic + "' -o out -q --no-plots").code, 0);
  EXPECT_EQ(history(dir / "out").size(), h.size());
}

TEST(OutputFolder, SimulateLikeCommandsDoNotResumeSilently) {
  const hostile::ScratchDir scratch_dir("noresume");
  const fs::path& dir = scratch_dir.path();
  {
    const bionicwear::OutputDir a(dir / "out", {"simulate", "demo 1234", false, false});
  }
  std::ofstream(dir / "out" / "result.csv") << "1\n";
  const bionicwear::OutputClaim again{"simulate", "demo 1234", false, false};
  EXPECT_THROW({ const bionicwear::OutputDir d(dir / "out", again); }, bionicwear::InputError);
  const bionicwear::OutputDir forced(dir / "out", {"simulate", "demo 1234", true, false});
  EXPECT_FALSE(fs::exists(dir / "out" / "result.csv"));
}

TEST(Faults, OptimisationKilledWithSigkillResumesWithoutLossOrRepeats) {
  const hostile::ScratchDir scratch_dir("kill_opt");
  const fs::path& dir = scratch_dir.path();
  std::ofstream(dir / "s.toml") << kSleepy;
  ASSERT_EQ(run_in(dir, "optimize s.toml -o whole -q --no-plots").code, 0);
  const auto whole = history(dir / "whole");
  ASSERT_GT(whole.size(), 10u);
  // SIGKILL (no clean-up) part-way through, then the same command again.
  run_in(dir, "optimize s.toml -o cut -q --no-plots", 1, "");
  const auto before = history(dir / "cut");
  EXPECT_LT(before.size(), whole.size()) << "the kill came too late to test anything";
  const auto r = run_in(dir, "optimize s.toml -o cut -q --no-plots");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto after = history(dir / "cut");
  std::set<std::string> keys_whole, keys_after;
  for (const auto& j : whole) keys_whole.insert(j["key"].get<std::string>());
  for (const auto& j : after) EXPECT_TRUE(keys_after.insert(j["key"].get<std::string>()).second) << "repeated " << j["key"];
  EXPECT_EQ(keys_after, keys_whole);
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(after[i], before[i]) << "record " << i << " changed";
}

#ifdef BIONICWEAR_MPIEXEC
std::string mpirun() {
  return std::string("env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ") + BIONICWEAR_MPIEXEC +
         " --oversubscribe -n 2 ";
}

TEST(Mpi, AnUnwritableOutputEndsTheJobAtOnce) {
  if (std::string(BIONICWEAR_MPIEXEC).empty()) GTEST_SKIP() << "no mpiexec";
  const hostile::ScratchDir scratch_dir("mpi_out");
  const fs::path& dir = scratch_dir.path();
  std::ofstream(dir / "file") << "x";
  const auto r = run_in(dir, "optimize '" + kQuadratic + "' -o file/out -q", 30, mpirun());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("file/out"), std::string::npos) << r.err;
}

TEST(Mpi, ACorruptHistoryEndsTheJobAtOnce) {
  if (std::string(BIONICWEAR_MPIEXEC).empty()) GTEST_SKIP() << "no mpiexec";
  const hostile::ScratchDir scratch_dir("mpi_hist");
  const fs::path& dir = scratch_dir.path();
  fs::create_directories(dir / "out");
  std::ofstream(dir / "out" / ".bionicwear.owner")
      << "optimize constrained quadratic (COBYLA) objective=analytic:constrained-quadratic\n";
  std::ofstream(dir / "out" / "history.jsonl") << "garbage\n";
  const auto r = run_in(dir, "optimize '" + kQuadratic + "' -o out -q", 30, mpirun());
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("history.jsonl:1"), std::string::npos) << r.err;
  EXPECT_EQ(hostile::read_file(dir / "out" / "history.jsonl"), "garbage\n");
}
#endif

}  // namespace
