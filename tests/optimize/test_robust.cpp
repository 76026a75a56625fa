// Robust objectives (docs/optimize.md "Robust objectives"): operating
// points in [[objective.operating]], mean / worst aggregation, the
// blockage rule, the per-point throughput ratio and the constraint's
// reason in the run's outputs, cache keys, bad input; every shipped
// optimisation study parses and builds its evaluator.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "util/error.hpp"
#include "optimize/robust.hpp"
#include "optimize/run.hpp"
#include "studies/chute_objective.hpp"
#include "studies/operating.hpp"
#include "studies/study.hpp"
#include "helpers.hpp"

using namespace bionicwear;
using namespace bionicwear::opt;
namespace fs = std::filesystem;

namespace {

const fs::path kStudies = fs::path(BIONICWEAR_SOURCE_DIR) / "studies";

using test::read_text;

/// The shipped robust study with `from` replaced by `to` (once), parsed.
Study mo_study(const std::string& from = {}, const std::string& to = {}) {
  studies::register_chute_objectives();
  return test::shipped_study("opt_abrasive_mo.toml", from, to);
}

std::string mo_error(const std::string& from, const std::string& to) {
  try {
    mo_study(from, to);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << from << " -> " << to;
  return {};
}

studies::ChuteCaseResult flowing_case(double outlet, double feed) {
  studies::ChuteCaseResult r;
  r.outlet_rate_kg_s = outlet;
  r.feed_rate_kg_s = feed;
  r.steady = true;
  for (int i = 0; i <= 40; ++i) {
    studies::SeriesPoint p;
    p.t = 0.05 * i;
    p.particles = 1000;
    r.series.push_back(p);
  }
  return r;
}

}  // namespace

// ------------------------------------------------------------ parsing ----
TEST(Robust, OperatingPointsParseIntoTheKey) {
  const Study s = mo_study();
  const std::string key = make_study_evaluator(s)->key();
  EXPECT_NE(key.find("\"name\":\"nominal\""), std::string::npos) << key;
  EXPECT_NE(key.find("\"name\":\"peak\""), std::string::npos) << key;
  EXPECT_NE(key.find("\"feed_kg_s\":41.67"), std::string::npos) << key;
  EXPECT_NE(key.find("aggregate worst"), std::string::npos) << key;
  EXPECT_NE(key.find("|blockage tol 0.05"), std::string::npos) << key;  // blockage_tol = throughput_tol
  EXPECT_TRUE(s.blockage_constraint);
  EXPECT_DOUBLE_EQ(s.blockage_tol, 0.05);
  // A second size distribution and inlet velocity: the [operating] keys.
  const Study d = mo_study("feed_kg_s = 41.67",
                           "radii_mm = [2.0, 3.0]\nmass_fractions = [0.5, 0.5]\ninlet_velocity_m_s = [0.0, -4.0]");
  const std::string kd = make_study_evaluator(d)->key();
  EXPECT_NE(kd.find("\"radii_m\":[0.002,0.003]"), std::string::npos) << kd;
  EXPECT_NE(kd.find("\"inlet_velocity_m_s\":[0.0,-4.0]"), std::string::npos) << kd;
  // Without points the key is the single-point one (older caches still serve).
  studies::register_chute_objectives();
  const Study plain = load_study(kStudies / "opt_abrasive.toml", "optimize");
  EXPECT_EQ(make_study_evaluator(plain)->key().find("|operating"), std::string::npos);
  EXPECT_FALSE(plain.blockage_constraint);
}

TEST(Robust, CacheKeyDiffersWhenThePointsOrTheAggregateDiffer) {
  const std::string k0 = make_study_evaluator(mo_study())->key();
  EXPECT_EQ(make_study_evaluator(mo_study())->key(), k0);
  EXPECT_NE(make_study_evaluator(mo_study("feed_kg_s = 41.67", "feed_kg_s = 41.5"))->key(), k0);
  EXPECT_NE(make_study_evaluator(mo_study("name = \"peak\"", "name = \"surge\""))->key(), k0);
  EXPECT_NE(make_study_evaluator(mo_study("aggregate = \"worst\"", "aggregate = \"mean\""))->key(), k0);
  EXPECT_NE(make_study_evaluator(mo_study("blockage = true ", "blockage_tol = 0.1\nblockage = true "))->key(), k0);
  EXPECT_NE(make_study_evaluator(mo_study("blockage = true ", "blockage = false "))->key(), k0);
}

TEST(Robust, BadInputNamesKeyValueAndRule) {
  std::string m = mo_error("feed_kg_s = 41.67", "feed_kg_s = 41.67\nfeed_tph = 150");
  EXPECT_NE(m.find("objective.operating[1].feed_tph = 150"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key"), std::string::npos) << m;
  m = mo_error("aggregate = \"worst\"", "aggregate = \"median\"");
  EXPECT_NE(m.find("objective.aggregate = 'median'"), std::string::npos) << m;
  EXPECT_NE(m.find("one of mean, worst"), std::string::npos) << m;
  m = mo_error("name = \"peak\"", "name = \"nominal\"");
  EXPECT_NE(m.find("objective.operating[1].name = 'nominal'"), std::string::npos) << m;
  EXPECT_NE(m.find("duplicate"), std::string::npos) << m;
  m = mo_error("feed_kg_s = 41.67", "feed_kg_s = -1.0");
  EXPECT_NE(m.find("objective.operating[1].feed_kg_s = -1"), std::string::npos) << m;
  m = mo_error("name = \"peak\"", "label = \"peak\"");
  EXPECT_NE(m.find("objective.operating[1].name"), std::string::npos) << m;
  m = mo_error("feed_kg_s = 41.67", "radii_mm = [1.0, 2.0]");
  EXPECT_NE(m.find("objective.operating[1].mass_fractions"), std::string::npos) << m;
  m = mo_error("blockage = true ", "blockage_tol = 1.5\nblockage = true ");
  EXPECT_NE(m.find("constraints.blockage_tol = 1.5"), std::string::npos) << m;
  // A study file's [operating] table reads through the same function.
  try {
    studies::study_from_toml_text("[study]\nsmooth = \"designs/loading_smooth.toml\"\ndesigns = "
                                  "[\"designs/abrasive_g2.toml\"]\n[operating]\nfeed_kg_s = 0.0\n",
                                  kStudies, "t.toml");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("operating.feed_kg_s = 0"), std::string::npos) << e.what();
  }
  // The blockage constraint needs a model that reports it.
  try {
    parse_study(toml::parse("[study]\nobjective = \"analytic:sphere\"\n[variables.x1]\nlower = -1.0\nupper = 1.0\n"
                            "[constraints]\nblockage = true\n"),
                "t.toml", "optimize");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("constraints.blockage = true"), std::string::npos) << e.what();
  }
}

TEST(Robust, BadInputOnTheCommandLineExitsTwoAndWritesNothing) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("bionicwear_robust_cli_{}", ::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string text = read_text(kStudies / "opt_abrasive_mo.toml");
  text.replace(text.find("aggregate = \"worst\""), 19, "aggregate = \"best\" ");
  text.replace(text.find("designs/abrasive_g2"), 19, (kStudies / "designs/abrasive_g2").string());
  text.replace(text.find("designs/loading_smooth"), 22, (kStudies / "designs/loading_smooth").string());
  std::ofstream(dir / "bad.toml") << text;
  const std::string cmd = fmt::format("{} optimize {} -o {} -q --no-plots 2> {}", BIONICWEAR_CLI,
                                      (dir / "bad.toml").string(), (dir / "out").string(), (dir / "err").string());
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, 2);
  EXPECT_FALSE(fs::exists(dir / "out"));
  const std::string err = read_text(dir / "err");
  EXPECT_NE(err.find("objective.aggregate = 'best'"), std::string::npos) << err;
  fs::remove_all(dir);
}

// -------------------------------------------------------- aggregation ----
TEST(Robust, AggregateMeanAndWorst) {
  const std::vector<double> v{1.0, 4.0, 2.5};
  EXPECT_DOUBLE_EQ(aggregate_values(v, Aggregate::mean, false), 2.5);
  EXPECT_DOUBLE_EQ(aggregate_values(v, Aggregate::mean, true), 2.5);
  EXPECT_DOUBLE_EQ(aggregate_values(v, Aggregate::worst, false), 4.0);  // minimised: the largest
  EXPECT_DOUBLE_EQ(aggregate_values(v, Aggregate::worst, true), 1.0);   // maximised: the smallest
  EXPECT_TRUE(std::isnan(aggregate_values({}, Aggregate::mean, false)));
  EXPECT_TRUE(std::isnan(aggregate_values({1.0, NAN}, Aggregate::worst, false)));
  EXPECT_EQ(aggregate_from_string("k", "worst"), Aggregate::worst);
  EXPECT_THROW(aggregate_from_string("k", "max"), InputError);
}

TEST(Robust, ChuteEvaluatorAggregatesPerPointNumbers) {
  // Synthetic per-point numbers (no DEM): a design and the smooth chute.
  Evaluation e, b1, b2;
  e.extra = {{"operating",
              {{{"name", "nominal"}, {"holdup_kg", 2.0}, {"exit_speed_m_s", 3.0}, {"throughput_kg_s", 27.0}},
               {{"name", "peak"}, {"holdup_kg", 5.0}, {"exit_speed_m_s", 1.0}, {"throughput_kg_s", 36.0}}}}};
  b1.extra = {{"operating", {{{"throughput_kg_s", 27.0}}, {{"throughput_kg_s", 40.0}}}}};
  b2.extra = {{"operating", {{{"throughput_kg_s", 27.0}}, {{"throughput_kg_s", 50.0}}}}};
  const auto worst = make_study_evaluator(mo_study());
  EXPECT_DOUBLE_EQ(worst->directed_objective(e, "holdup", false), 5.0);
  EXPECT_DOUBLE_EQ(worst->directed_objective(e, "exit_speed", true), 1.0);   // max:exit_speed: its least
  EXPECT_DOUBLE_EQ(worst->directed_objective(e, "exit_speed", false), 3.0);
  EXPECT_DOUBLE_EQ(worst->named_objective(e, "holdup"), 5.0);
  // Per point against the smooth chute there (mean over its replicates 45).
  EXPECT_DOUBLE_EQ(*worst->throughput_ratio(e, {b1, b2}), 0.8);
  const auto mean = make_study_evaluator(mo_study("aggregate = \"worst\"", "aggregate = \"mean\""));
  EXPECT_DOUBLE_EQ(mean->directed_objective(e, "holdup", false), 3.5);
  EXPECT_DOUBLE_EQ(*mean->throughput_ratio(e, {b1, b2}), 0.9);
  // Single-point studies keep the optimiser's ratio.
  studies::register_chute_objectives();
  EXPECT_FALSE(make_study_evaluator(load_study(kStudies / "opt_abrasive.toml", "optimize"))->throughput_ratio(e, {b1}));
}

// ----------------------------------------------------------- blockage ----
TEST(Robust, BlockageRule) {
  using studies::blockage_check;
  using studies::blockage_reason;
  // Flowing: outlet = feed, steady.
  EXPECT_FALSE(blockage_reason(flowing_case(4.17, 4.17), 4.17, 0.05));
  EXPECT_LT(blockage_check(flowing_case(4.17, 4.17), 4.17, 0.05).g, 0);
  // Within the tolerance: 96 % of the feed with tol 5 %.
  EXPECT_FALSE(blockage_reason(flowing_case(0.96 * 4.17, 4.17), 4.17, 0.05));
  // Outlet short of the feed by more than the tolerance.
  auto short_r = blockage_reason(flowing_case(0.8 * 4.17, 4.17), 4.17, 0.05);
  ASSERT_TRUE(short_r);
  EXPECT_NE(short_r->find("80.0 % of the feed"), std::string::npos) << *short_r;
  EXPECT_NEAR(blockage_check(flowing_case(0.8 * 4.17, 4.17), 4.17, 0.05).g, 0.15, 1e-12);
  // Not steady and the hold-up still grows: 400 particles/s over the last
  // 0.5 s, around a mean of 1700: +11.8 %.
  auto growing = flowing_case(4.17, 4.17);
  growing.steady = false;
  for (auto& p : growing.series) p.particles = static_cast<std::size_t>(1000 + 400 * p.t);
  EXPECT_NEAR(studies::holdup_growth(growing), 200.0 / 1700.0, 0.002);
  auto grow_r = blockage_reason(growing, 4.17, 0.05);
  ASSERT_TRUE(grow_r);
  EXPECT_NE(grow_r->find("hold-up still grows"), std::string::npos) << *grow_r;
  EXPECT_GT(blockage_check(growing, 4.17, 0.05).g, 0);
  // The same growth with a steady flag, or unsteady but flat: not blocked.
  growing.steady = true;
  EXPECT_FALSE(blockage_reason(growing, 4.17, 0.05));
  auto flat = flowing_case(4.17, 4.17);
  flat.steady = false;
  EXPECT_FALSE(blockage_reason(flat, 4.17, 0.05));
  // A falling hold-up is no blockage either.
  for (auto& p : flat.series) p.particles = static_cast<std::size_t>(1000 - 200 * p.t);
  EXPECT_FALSE(blockage_reason(flat, 4.17, 0.05));
  // No outlet at all.
  EXPECT_TRUE(blockage_reason(flowing_case(0.0, 4.17), 4.17, 0.05));
}

// --------------------------------- the driver honours both (stand-in) ----
namespace {
/// Two "operating points" of an analytic stand-in: wear (x1 - 3)^2 and
/// (x1 - 3)^2 + 1, per-point throughputs, a blockage for x1 > 3.5.
class RobustStandIn : public Evaluator {
 public:
  Evaluation evaluate(const DesignPoint& c, std::uint64_t, int) override { return at(c.x.at("x1")); }
  Evaluation evaluate_baseline(std::uint64_t, int) override { return at(0.0); }
  std::string key() const override { return "test:robust v1"; }
  bool has_blockage() const override { return true; }
  std::optional<double> throughput_ratio(const Evaluation& e, const std::vector<Evaluation>& base) const override {
    const double r0 = e.extra["tp"][0].get<double>() / base.at(0).extra["tp"][0].get<double>();
    const double r1 = e.extra["tp"][1].get<double>() / base.at(0).extra["tp"][1].get<double>();
    return aggregate_values({r0, r1}, Aggregate::worst, true);
  }

 private:
  static Evaluation at(double x) {
    Evaluation e;
    e.ok = true;
    e.objective = aggregate_values({(x - 3) * (x - 3), (x - 3) * (x - 3) + 1}, Aggregate::worst, false);
    e.throughput = 10.0;
    e.extra = {{"tp", {10.0, x > 2.5 ? 12.0 : 15.0}}};
    e.constraints["blockage"] = x - 3.5;
    if (x > 3.5) e.extra["constraint_reasons"]["blockage"] = fmt::format("peak: x1 = {} chokes", x);
    return e;
  }
};
}  // namespace

TEST(Robust, DriverUsesThePerPointRatioAndReportsTheBlockage) {
  register_objective({"test:robust", "robust stand-in",
                      [](const ObjectiveConfig&) { return std::unique_ptr<Evaluator>(std::make_unique<RobustStandIn>()); }});
  const Study s = parse_study(toml::parse(R"([study]
objective = "test:robust"
[sweep]
mode = "oat"
base = { x1 = 1.0 }
levels = { x1 = [2.0, 3.0, 4.0] }
[constraints]
throughput_tol = 0.25
blockage = true
[noise]
sigma = 0.1
)"),
                              "t.toml", "sweep");
  const fs::path out = fs::temp_directory_path() / fmt::format("bionicwear_robust_run_{}", ::getpid());
  fs::remove_all(out);
  MpiSession mpi;
  OptimizeOptions ro;
  ro.plots = false;
  ro.out_dir = out;
  const RunResult r = run_study(s, ro, mpi);
  std::map<double, const CandidateResult*> by_x;
  for (const auto& c : r.candidates) by_x[c.x.at("x1")] = &c;
  ASSERT_EQ(by_x.size(), 4u);
  EXPECT_DOUBLE_EQ(by_x[2.0]->throughput_ratio, 1.0);
  EXPECT_DOUBLE_EQ(by_x[3.0]->throughput_ratio, 0.8);  // the peak point's 12 / 15, not 10 / 10
  EXPECT_TRUE(by_x[3.0]->feasible);
  EXPECT_FALSE(by_x[4.0]->feasible);
  EXPECT_EQ(by_x[4.0]->constraint_reasons.at("blockage"), "peak: x1 = 4 chokes");
  EXPECT_EQ(r.best, by_x[3.0]->order);
  const std::string md = read_text(out / "report.md");
  EXPECT_NE(md.find("no (blockage: peak: x1 = 4 chokes)"), std::string::npos) << md;
  const auto j = nlohmann::json::parse(read_text(out / "summary.json"));
  ASSERT_EQ(j["constraint_violations"].size(), 1u) << j["constraint_violations"];
  EXPECT_EQ(j["constraint_violations"][0]["constraints"]["blockage"], "peak: x1 = 4 chokes");
  // The reason is in the history record too.
  EXPECT_NE(read_text(out / "history.jsonl").find("peak: x1 = 4 chokes"), std::string::npos);
  fs::remove_all(out);
}

// ------------------------------------------------------ shipped studies ----
TEST(Robust, EveryShippedOptimisationStudyParsesAndBuildsItsEvaluator) {
  studies::register_chute_objectives();
  std::vector<fs::path> files;
  for (const auto& dir : {kStudies, kStudies / "opt"})
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string f = e.path().filename().string();
      if (e.path().extension() == ".toml" && (dir != kStudies || f.rfind("opt_", 0) == 0)) files.push_back(e.path());
    }
  int robust = 0;
  for (const auto& f : files) {
    SCOPED_TRACE(f.string());
    const std::string command = read_text(f).find("[sweep]") != std::string::npos ? "sweep" : "optimize";
    const Study s = load_study(f, command);
    const auto ev = make_study_evaluator(s);
    EXPECT_FALSE(ev->key().empty());
    if (ev->key().find("|operating") != std::string::npos) ++robust;
  }
  EXPECT_GE(files.size(), 16u);
  EXPECT_EQ(robust, 1);  // opt_abrasive_mo.toml
  const Study wide = load_study(kStudies / "opt_abrasive_wide.toml", "optimize");
  EXPECT_DOUBLE_EQ(wide.variable("b0")->upper, 2.9);
  EXPECT_EQ(wide.rules.size(), 4u);
  const Study mo = load_study(kStudies / "opt_abrasive_mo.toml", "optimize");
  EXPECT_EQ(mo.optimizer.algorithm, "pagmo:nsga2");
  EXPECT_EQ(mo.optimizer.population, 8);
  EXPECT_EQ(mo.optimizer.generations, 3);
  ASSERT_EQ(mo.optimizer.objectives.size(), 2u);
  EXPECT_EQ(mo.optimizer.objectives[1].name, "holdup");
}
