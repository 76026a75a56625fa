// optimizer.initial: named reference designs in a population algorithm's
// initial generation, evaluated with it, placed against the front in
// summary.json and the report, marked in pareto.png; and their bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "helpers.hpp"

using namespace bionicwear::opt::test;
namespace fs = std::filesystem;

namespace {

// Two objectives whose front is x2 = 0, 0 <= x1 <= 1: "on the front" is
// Pareto-optimal (nothing can dominate it), "above the front" is that point
// lifted off it, so the first dominates it whatever else the run finds.
const char* kStudy = R"([study]
objective = "expression"
seed = 3
[objective]
f1 = "x1^2 + x2^2"
f2 = "(x1 - 1)^2 + x2^2"
[variables.x1]
lower = -1.0
upper = 2.0
start = 1.5
[variables.x2]
lower = -1.0
upper = 2.0
start = 1.0
[constraints]
design_rules = ["x1 - x2 <= 1.8"]
[optimizer]
algorithm = "pagmo:nsga2"
population = 8
generations = 4
max_evals = 40
[[optimizer.initial]]
name = "on the front"
x1 = 0.5
x2 = 0.0
[[optimizer.initial]]
name = "above the front"
x1 = 0.5
)";

std::string replace(std::string t, const std::string& from, const std::string& to) {
  const auto p = t.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return p == std::string::npos ? t : t.replace(p, from.size(), to);
}

}  // namespace

TEST(InitialDesigns, AreEvaluatedAfterTheStartPlacedAgainstTheFrontAndMarked) {
  const std::string out = made_tmpdir("initial");
  std::ofstream(out + "/study.toml") << kStudy;
  ASSERT_EQ(sh(cli() + " optimize " + out + "/study.toml -o " + out + "/run -q 2> " + out + "/err.txt"), 0)
      << read_text(out + "/err.txt");
  // The initial generation: the start design, then the two named designs
  // (the second's x2 taken from its start).
  std::vector<nlohmann::json> xs;
  std::ifstream hist(out + "/run/history.jsonl");
  for (std::string line; std::getline(hist, line);) {
    const auto x = nlohmann::json::parse(line)["x"];
    if (!x.empty()) xs.push_back(x);  // (the baselines have no design point)
  }
  ASSERT_GE(xs.size(), 8u);
  EXPECT_EQ(xs[0], (nlohmann::json{{"x1", 1.5}, {"x2", 1.0}}));
  EXPECT_EQ(xs[1], (nlohmann::json{{"x1", 0.5}, {"x2", 0.0}}));
  EXPECT_EQ(xs[2], (nlohmann::json{{"x1", 0.5}, {"x2", 1.0}}));

  const auto j = read_json(out + "/run/summary.json");
  ASSERT_EQ(j["initial_designs"].size(), 2u);
  const auto& on = j["initial_designs"][0];
  const auto& above = j["initial_designs"][1];
  EXPECT_EQ(on["name"], "on the front");
  EXPECT_EQ(on["status"], "on the front");
  EXPECT_DOUBLE_EQ(on["objectives"]["f1"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(on["objectives"]["f2"].get<double>(), 0.25);
  EXPECT_EQ(above["x"], (nlohmann::json{{"x1", 0.5}, {"x2", 1.0}}));
  EXPECT_DOUBLE_EQ(above["objectives"]["f1"].get<double>(), 1.25);
  EXPECT_EQ(above["status"].get<std::string>().rfind("dominated by front point ", 0), 0u) << above["status"];
  // The front point named dominates it.
  const int k = std::stoi(above["status"].get<std::string>().substr(25));
  const auto& q = j["pareto_front"][static_cast<std::size_t>(k)]["objectives"];
  EXPECT_LE(q["f1"].get<double>(), 1.25);
  EXPECT_LE(q["f2"].get<double>(), 1.25);
  EXPECT_LT(q["f1"].get<double>() + q["f2"].get<double>(), 2.5);

  const std::string report = read_text(out + "/run/report.md");
  EXPECT_NE(report.find("| above the front | 1.25 | 1.25 | dominated by front point"), std::string::npos) << report;
  // pareto.png marks them: their points and labels are in the plot's data.
  const std::string dat = read_text(out + "/run/pareto.dat");
  EXPECT_NE(dat.find("0.25 \"on the front\""), std::string::npos) << dat;
  EXPECT_NE(read_text(out + "/run/pareto.gp").find("title 'initial designs'"), std::string::npos);
  // The resolved study keeps them (provenance).
  const std::string best = read_text(out + "/run/best.toml");
  EXPECT_NE(best.find("[[optimizer.initial]]"), std::string::npos) << best;
  EXPECT_NE(best.find("name = 'above the front'"), std::string::npos) << best;
  fs::remove_all(out);
}

TEST(InitialDesigns, BadInputIsExit2NamingKeyValueRuleAndWritesNothing) {
  const std::string base = made_tmpdir("initial_bad");
  struct Case {
    std::string text, expect1, expect2;
  };
  const std::string s = kStudy;
  std::vector<Case> cases{
      {replace(s, "x1 = 0.5\nx2 = 0.0", "x1 = 0.5\nx3 = 0.0"), "optimizer.initial[0].x3 = 0.0", "not a study variable"},
      {replace(s, "x1 = 0.5\nx2 = 0.0", "x1 = 2.5\nx2 = 0.0"), "optimizer.initial[0].x1 = 2.5", "outside the bounds"},
      {replace(s, "x1 = 0.5\nx2 = 0.0", "x1 = 2.0\nx2 = 0.0"), "optimizer.initial[0].name = on the front",
       "breaks the design rule"},
      {replace(s, "name = \"above the front\"", "name = \"on the front\""), "optimizer.initial[1].name = on the front",
       "names two initial designs"},
      {replace(s, "start = 1.0\n", ""), "optimizer.initial[1].x2", "no start to take"},
      {replace(replace(s, "start = 1.5\n", "start = 1.5\nstep = 0.25\n"), "x1 = 0.5\nx2 = 0.0", "x1 = 0.6\nx2 = 0.0"),
       "optimizer.initial[0].x1 = 0.6", "not on the manufacturing grid of variables.x1 (multiples of 0.25)"},
      {replace(replace(s, "algorithm = \"pagmo:nsga2\"", "algorithm = \"LN_COBYLA\""), "max_evals = 40",
               "max_evals = 40\nobjectives = [\"f1\"]"),
       "optimizer.initial = 2 design(s)", "only population algorithms"},
  };
  // Too many: 8 individuals, the start design first, leave room for 7.
  std::string many = s;
  for (int i = 0; i < 6; ++i) many += fmt::format("[[optimizer.initial]]\nname = \"extra {}\"\n", i);
  cases.push_back({many, "optimizer.initial = 8 design(s)", "at most 7 fit"});
  int k = 0;
  for (const auto& c : cases) expect_refused(fmt::format("{}/case{}", base, k++), c.text, c.expect1, c.expect2);
  fs::remove_all(base);
}
