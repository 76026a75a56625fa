// Warm-started chute evaluations in a study file (docs/optimize.md,
// "Warm-started evaluations"): warm_start = "smooth" | "design" with
// warm_design, their cache keys and their bad input.  The DEM side of a
// warm start is in tests/studies/test_warm_start.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "util/error.hpp"
#include "optimize/run.hpp"
#include "studies/chute_objective.hpp"
#include "helpers.hpp"

using namespace bionicwear;
using namespace bionicwear::opt;

namespace {

const std::string kCheck = "opt/warm_check_s3_design.toml";

/// The shipped warm-start check with `from` replaced by `to` (once),
/// parsed as a sweep.
Study check_study(const std::string& from = {}, const std::string& to = {}) {
  studies::register_chute_objectives();
  return test::shipped_study(kCheck, from, to, "sweep");
}

std::string key_of(const std::string& from = {}, const std::string& to = {}) {
  return make_study_evaluator(check_study(from, to))->key();
}

std::string check_error(const std::string& from, const std::string& to) {
  try {
    key_of(from, to);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << from << " -> " << to;
  return {};
}

}  // namespace

TEST(WarmKeys, TheSourceDesignIsPartOfTheKey) {
  const std::string design = key_of();
  EXPECT_NE(design.find("|warm design "), std::string::npos) << design;
  EXPECT_NE(design.find("abrasive_a0_g3"), std::string::npos) << design;
  // another source, the smooth stream, the base design, a cold start and
  // another re-settle: five other keys
  const std::string other = key_of("designs/abrasive_a0_g3.toml", "designs/abrasive_d0_g3.toml");
  const std::string smooth = key_of("warm_start = \"design\"\nwarm_design = \"../designs/abrasive_a0_g3.toml\"",
                                    "warm_start = \"smooth\"");
  const std::string base = key_of("warm_design = \"../designs/abrasive_a0_g3.toml\"\n", "");
  const std::string cold = key_of("warm_start = \"design\"\nwarm_design = \"../designs/abrasive_a0_g3.toml\"\n"
                                  "resettle_s = 0.05",
                                  "");
  const std::string longer = key_of("resettle_s = 0.05", "resettle_s = 0.1");
  for (const auto* k : {&other, &smooth, &base, &cold, &longer}) EXPECT_NE(*k, design);
  EXPECT_NE(smooth.find("|warm smooth resettle 0.05"), std::string::npos) << smooth;
  EXPECT_NE(base.find("|warm design "), std::string::npos);
  EXPECT_NE(base, smooth);
  EXPECT_EQ(cold.find("|warm"), std::string::npos) << cold;
}

TEST(WarmKeys, BadInputNamesKeyValueAndRule) {
  std::string e = check_error("warm_start = \"design\"", "warm_start = \"nearby\"");
  EXPECT_NE(e.find("objective.warm_start"), std::string::npos) << e;
  EXPECT_NE(e.find("'nearby'"), std::string::npos) << e;
  EXPECT_NE(e.find("design (from a textured design's steady stream"), std::string::npos) << e;

  e = check_error("abrasive_a0_g3.toml", "no_such_design.toml");
  EXPECT_NE(e.find("objective.warm_design"), std::string::npos) << e;
  EXPECT_NE(e.find("design file not found"), std::string::npos) << e;

  e = check_error("abrasive_a0_g3.toml", "erosive_g2.toml");  // an impact chute under a loading chute's study
  EXPECT_NE(e.find("objective.warm_design"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a loading chute"), std::string::npos) << e;

  e = check_error("warm_start = \"design\"", "warm_start = \"smooth\"");  // warm_design without its switch
  EXPECT_NE(e.find("objective.warm_design"), std::string::npos) << e;
  EXPECT_NE(e.find("warm_start = \"design\" only"), std::string::npos) << e;

  e = check_error("resettle_s = 0.05", "resettle_s = -0.05");
  EXPECT_NE(e.find("objective.resettle_s"), std::string::npos) << e;
  EXPECT_NE(e.find("must be >= 0"), std::string::npos) << e;
}

TEST(WarmKeys, ACandidateStartsFromTheWarmDesignsStream) {
  studies::register_chute_objectives();
  // A few milliseconds of flow: the source design fills for 30 ms, the
  // candidate re-settles 5 ms on its own wall and is measured for 10 ms.
  auto study = [](const std::string& warm) {
    const std::string text = fmt::format(R"([study]
name = "warm from a design"
objective = "chute:abrasive"
seed = 3
[objective]
fidelity = "fast"
metric = "volume"
sim_time_s = 0.03
window_s = [0.02, 0.03]
window_length_s = 0.01
{}
[noise]
replicates = 1
[constraints]
throughput = false
[sweep]
mode = "factorial"
[sweep.levels]
a0 = [3.0]
)",
                                         warm);
    return parse_study(toml::parse(text), test::source("studies/opt/inline.toml"), "sweep");
  };
  const std::string warm = fmt::format("warm_start = \"design\"\nwarm_design = \"{}\"\nresettle_s = 0.005",
                                       test::source("studies/designs/abrasive_d0_g3.toml"));
  const Evaluation e = make_study_evaluator(study(warm))->evaluate({{{"a0", 3.0}}}, 3, 0);
  ASSERT_TRUE(e.ok) << e.error;
  ASSERT_TRUE(e.extra.contains("warm_start")) << e.extra.dump();
  const std::string from = e.extra["warm_start"].get<std::string>();
  EXPECT_NE(from.find("design abrasive_d0_g3's stream at the end of its window (seed 3)"), std::string::npos) << from;
  EXPECT_NEAR(e.extra["simulated_time_s"].get<double>(), 0.015, 2e-3);  // re-settle + window, no fill
  EXPECT_GT(e.extra["max_particles"].get<double>(), 0);
  EXPECT_GT(e.extra["holdup_kg"].get<double>(), 0) << "a window shorter than the hold-up sampling still has one";
  // cold, the same candidate fills from empty instead
  const Evaluation c = make_study_evaluator(study("warm_start = \"none\""))->evaluate({{{"a0", 3.0}}}, 3, 0);
  ASSERT_TRUE(c.ok) << c.error;
  EXPECT_TRUE(c.extra["warm_start"].is_null());
  EXPECT_NEAR(c.extra["simulated_time_s"].get<double>(), 0.03, 2e-3);
  EXPECT_GT(c.extra["holdup_kg"].get<double>(), 0);
}
