// optimize/population + optimize/expression: pagmo algorithms over the farm
// on the shipped known-front benchmarks (studies/opt/), the expression
// objective's errors, resume mid-generation, 1 vs 2 MPI ranks, bad input,
// and active bounds in the report (every algorithm).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "util/error.hpp"
#include "optimize/population.hpp"
#include "optimize/run.hpp"
#include "helpers.hpp"

using namespace bionicwear;
using namespace bionicwear::opt;
using namespace bionicwear::opt::test;
namespace fs = std::filesystem;

namespace {

RunResult run_mem(const Study& s, const std::string& out = {}) {
  MpiSession mpi;
  OptimizeOptions ro;
  ro.plots = false;
  if (!out.empty()) ro.out_dir = out;
  return run_study(s, ro, mpi);
}

/// Hypervolume of a two-objective point set (minimised) against ref,
/// computed directly (independent of pagmo).
double hv2(std::vector<std::pair<double, double>> pts, double r1, double r2) {
  std::sort(pts.begin(), pts.end());
  double hv = 0, best2 = r2;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].first >= r1) break;
    best2 = std::min(best2, pts[i].second);
    const double next = i + 1 < pts.size() ? std::min(pts[i + 1].first, r1) : r1;
    hv += (next - pts[i].first) * (r2 - best2);
  }
  return hv;
}

std::vector<std::pair<double, double>> front_points(const Study& s, const RunResult& r) {
  std::vector<std::pair<double, double>> p;
  for (int i : pareto_front(s, r)) {
    const auto f = minimised_objectives(s, r.candidates[static_cast<std::size_t>(i)]);
    p.emplace_back(f[0], f[1]);
  }
  return p;
}

const char* kSmallMo = R"([study]
objective = "expression"
seed = 4
[objective]
f1 = "x1"
f2 = "(1 + x2) / x1"
g1 = "x2 + 9*x1 >= 6"
g2 = "9*x1 - x2 >= 1"
[variables.x1]
lower = 0.1
upper = 1.0
[variables.x2]
lower = 0.0
upper = 5.0
[optimizer]
algorithm = "pagmo:nsga2"
population = 16
generations = 12
max_evals = 1000
)";

}  // namespace

// ---------------------------------------------------------- expression ----
TEST(Expression, EvaluatesObjectivesAndConstraintsAndRoundTrips) {
  const Study s = study_from(kSmallMo);
  ASSERT_EQ(s.optimizer.objectives.size(), 2u);
  EXPECT_EQ(s.optimizer.objectives[0].name, "f1");
  EXPECT_FALSE(s.optimizer.objectives[1].maximise);
  auto ev = make_study_evaluator(s);
  const Evaluation e = ev->evaluate(DesignPoint{{{"x1", 0.5}, {"x2", 1.0}}}, 1, 0);
  ASSERT_TRUE(e.ok) << e.error;
  EXPECT_DOUBLE_EQ(e.objective, 0.5);
  EXPECT_DOUBLE_EQ(e.objectives.at("f2"), 4.0);
  EXPECT_DOUBLE_EQ(e.constraints.at("g1"), 6.0 - (1.0 + 4.5));  // A >= B  ->  B - A <= 0
  EXPECT_DOUBLE_EQ(e.constraints.at("g2"), 1.0 - (4.5 - 1.0));
  const Evaluation back = evaluation_from_json(to_json(e));
  EXPECT_EQ(back.objectives, e.objectives);
  EXPECT_EQ(back.constraints, e.constraints);
  // A history line written before named objectives existed still reads.
  const Evaluation old = evaluation_from_json(nlohmann::json::parse(R"({"objective": 2.5, "ok": true, "wall_s": 0})"));
  EXPECT_TRUE(old.ok);
  EXPECT_DOUBLE_EQ(old.objective, 2.5);
  EXPECT_TRUE(old.objectives.empty());
}

TEST(Expression, ParseErrorsNameTheKeyTheExpressionAndTheRule) {
  const std::string head = "[study]\nobjective = \"expression\"\n[variables.x1]\nlower = 0.0\nupper = 1.0\n"
                           "[variables.x2]\nlower = 0.0\nupper = 1.0\n[objective]\n";
  auto msg = expect_input_error(head + "f1 = \"x1 + (x2\"\n");
  EXPECT_NE(msg.find("objective.f1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("x1 + (x2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not parse"), std::string::npos) << msg;
  msg = expect_input_error(head + "f1 = \"x1\"\nf2 = \"x1 * z9\"\n");
  EXPECT_NE(msg.find("objective.f2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("z9"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a study variable"), std::string::npos) << msg;
  msg = expect_input_error(head + "f1 = \"x1\"\ng1 = \"x1 + x2\"\n");
  EXPECT_NE(msg.find("objective.g1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("A <= B"), std::string::npos) << msg;
  msg = expect_input_error(head + "f1 = \"x1\"\ng1 = \"x1 <= q\"\n");
  EXPECT_NE(msg.find("objective.g1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("q"), std::string::npos) << msg;
  msg = expect_input_error(head + "f1 = \"x1\"\nh1 = \"x2\"\n");
  EXPECT_NE(msg.find("objective.h1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  msg = expect_input_error(head + "f2 = \"x1\"\n");
  EXPECT_NE(msg.find("objective.f1"), std::string::npos) << msg;
}

// ------------------------------------------------------------ bad input ----
TEST(Population, BadInputIsExit2NamingKeyValueRuleAndWritesNothing) {
  const std::string base = made_tmpdir("bad");
  const std::string mo = kSmallMo;
  auto replace = [](std::string t, const std::string& from, const std::string& to) {
    const auto p = t.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    return t.replace(p, from.size(), to);
  };
  struct Case {
    std::string text, expect1, expect2;
  };
  const std::vector<Case> cases{
      {replace(mo, "pagmo:nsga2", "pagmo:nsga3"), "optimizer.algorithm = pagmo:nsga3", "unknown algorithm"},
      {replace(mo, "population = 16", "population = 10"), "optimizer.population = 10", "multiple of 4"},
      {replace(mo, "population = 16", "population = 4"), "optimizer.population = 4", ">= 5"},
      {replace(mo, "f2 = \"(1 + x2) / x1\"\n", ""), "optimizer.algorithm = pagmo:nsga2", "multi-objective"},
      {replace(mo, "pagmo:nsga2", "pagmo:pso_gen"), "optimizer.algorithm = pagmo:pso_gen", "one objective"},
      {replace(mo, "pagmo:nsga2", "LN_COBYLA"), "optimizer.algorithm = LN_COBYLA", "one objective"},
      {replace(mo, "f2 = \"(1 + x2) / x1\"", "f2 = \"(1 + x2 / x1\""), "objective.f2", "does not parse"},
      {replace(mo, "f2 = \"(1 + x2) / x1\"", "f2 = \"(1 + x3) / x1\""), "objective.f2", "x3"},
      {replace(mo, "max_evals = 1000", "max_evals = 1000\nobjectives = [\"f1\", \"holdup\"]"), "optimizer.objectives = holdup",
       "unknown objective"},
  };
  int k = 0;
  for (const auto& c : cases) expect_refused(fmt::format("{}/case{}", base, k++), c.text, c.expect1, c.expect2);
  fs::remove_all(base);
}

// --------------------------------------------------- known-front benchmarks ----
TEST(Population, Zdt1HypervolumeIsAtLeast98PercentOfTheTrueFront) {
  const Study s = load_study(source("studies/opt/zdt1_nsga2.toml"), "optimize");
  const RunResult r = run_mem(s);
  ASSERT_EQ(r.population.hv_reference, (std::vector<double>{1.1, 1.1}));
  // True front f2 = 1 - sqrt(f1), f1 in [0, 1]: the dominated area inside
  // the reference box is 0.1 * 1.1 + int_0^1 (1.1 - 1 + sqrt(f)) df.
  const double truth = 0.1 * 1.1 + 0.1 + 2.0 / 3.0;
  ASSERT_FALSE(r.population.hv_history.empty());
  const double hv = r.population.hv_history.back();
  EXPECT_GE(hv / truth, 0.98) << "hypervolume " << hv << " of " << truth;
  EXPECT_LE(hv, truth * (1 + 1e-9));
  EXPECT_NEAR(hv, hv2(front_points(s, r), 1.1, 1.1), 1e-9) << "pagmo's hypervolume against a direct sum";
  EXPECT_LE(r.points_evaluated, s.optimizer.max_evals);
  EXPECT_EQ(r.population.generations, s.optimizer.generations);
  for (std::size_t g = 1; g < r.population.hv_history.size(); ++g)
    EXPECT_GE(r.population.hv_history[g], r.population.hv_history[g - 1] - 1e-12) << "an archive never loses volume";
}

TEST(Population, ConstrainedTwoObjectiveFrontIsFeasibleAndCoversTheTrueFront) {
  const std::string out = made_tmpdir("constr");
  const Study s = load_study(source("studies/opt/constr_nsga2.toml"), "optimize");
  const RunResult r = run_mem(s, out);
  // Dense sampling of the true front (x1 in [7/18, 2/3]: x2 = 6 - 9 x1; then x2 = 0).
  std::vector<std::pair<double, double>> truth;
  for (int i = 0; i <= 100000; ++i) {
    const double x1 = 7.0 / 18.0 + (1.0 - 7.0 / 18.0) * i / 100000.0;
    truth.emplace_back(x1, x1 <= 2.0 / 3.0 ? (7.0 - 9.0 * x1) / x1 : 1.0 / x1);
  }
  const double hv_true = hv2(truth, 1.1, 10.0);
  EXPECT_NEAR(hv_true, 5.33266, 1e-4);
  const auto j = read_json(out + "/summary.json");
  EXPECT_GE(j["hypervolume"].get<double>() / hv_true, 0.98);
  EXPECT_EQ(j["hypervolume_history"].size(), static_cast<std::size_t>(s.optimizer.generations + 1));
  EXPECT_EQ(j["hv_reference"], nlohmann::json::parse("[1.1, 10.0]"));
  // One batch per farm call: the baselines, then a generation at a time
  // (the evaluations of every batch add up to the run's).
  ASSERT_FALSE(j["batches"].empty());
  std::int64_t evaluated = 0;
  for (const auto& b : j["batches"]) {
    EXPECT_GT(b["evaluated"].get<std::int64_t>(), 0) << b.dump();
    EXPECT_LE(b["evaluated"].get<std::int64_t>(), b["tasks"].get<std::int64_t>()) << b.dump();
    EXPECT_GE(b["wall_s"].get<double>(), 0) << b.dump();
    evaluated += b["evaluated"].get<std::int64_t>();
  }
  EXPECT_EQ(evaluated, j["evaluations"]["new"].get<std::int64_t>()) << j["evaluations"].dump();
  EXPECT_EQ(j["batches"][1]["tasks"].get<std::int64_t>(), s.optimizer.population) << j["batches"].dump();
  // pareto.csv: the variables then each objective by name; every row feasible.
  std::ifstream in(out + "/pareto.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "x1,x2,f1,f2");
  int rows = 0;
  while (std::getline(in, line)) {
    double x1, x2, f1, f2;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &x1, &x2, &f1, &f2), 4) << line;
    EXPECT_GE(x2 + 9 * x1, 6 - 1e-9) << line;
    EXPECT_GE(9 * x1 - x2, 1 - 1e-9) << line;
    EXPECT_NEAR(f2, (1 + x2) / x1, 1e-6 * f2) << line;
    ++rows;
  }
  EXPECT_GT(rows, 20);
  EXPECT_TRUE(fs::exists(out + "/front/point_000.toml"));
  const Study again = load_study(out + "/front/point_000.toml", "optimize");  // a front point runs again
  EXPECT_EQ(again.optimizer.algorithm, "pagmo:nsga2");
  fs::remove_all(out);
}

TEST(Population, NoisySingleObjectiveWithin2PercentOfTheGridOptimumWithAFifthOfItsEvaluations) {
  const std::string text = read_text(source("studies/opt/noisy_grid_pso.toml"));
  // Grid optimum of the noise-free landscape, by enumerating the grid.
  std::string clean = text;
  clean.replace(clean.find("noise = 0.02"), 12, "noise = 0.0");
  const Study sc = study_from(clean);
  auto ev = make_study_evaluator(sc);
  double grid_best = INFINITY;
  int grid_points = 0;
  for (int i = -50; i <= 50; ++i)
    for (int k = -50; k <= 50; ++k) {
      ++grid_points;
      grid_best = std::min(grid_best, ev->evaluate(DesignPoint{{{"x1", i * 0.1}, {"x2", k * 0.1}}}, 1, 0).objective);
    }
  EXPECT_NEAR(grid_best, 5.0, 1e-9);
  for (const std::string alg : {"pagmo:pso_gen", "pagmo:gaco"}) {
    std::string t = text;
    t.replace(t.find("pagmo:pso_gen"), 13, alg);
    const Study s = study_from(t);
    const RunResult r = run_mem(s);
    ASSERT_GE(r.best, 0) << alg;
    const auto& b = r.candidates[static_cast<std::size_t>(r.best)];
    const double f_true = ev->evaluate(DesignPoint{b.x}, 1, 0).objective;
    EXPECT_LE(f_true, 1.02 * grid_best) << alg << " best " << point_text(b.x);
    EXPECT_LE(r.stats.evaluated, grid_points / 5) << alg;  // every evaluation: baseline, points, re-evaluations
  }
}

// -------------------------------------------------------------- resume ----
TEST(Population, KilledNsga2ResumesMidGenerationToTheSameFront) {
  const std::string base = made_tmpdir("resume");
  std::ofstream(base + "/study.toml") << kSmallMo;
  const std::string f = base + "/study.toml", run = cli() + " optimize " + f + " -q --no-plots -o ";
  ASSERT_EQ(sh(run + base + "/full"), 0);
  const std::string front = read_text(base + "/full/pareto.csv");
  const auto full = read_json(base + "/full/summary.json");
  // (a) stopped mid-generation by the budget (16 initial + 16 + 7), then continued.
  ASSERT_EQ(sh(run + base + "/part --max-evals 39"), 0);
  ASSERT_EQ(sh(run + base + "/part"), 0);
  EXPECT_EQ(read_text(base + "/part/pareto.csv"), front);
  const auto part = read_json(base + "/part/summary.json");
  EXPECT_EQ(part["hypervolume_history"], full["hypervolume_history"]);
  EXPECT_EQ(part["evaluations"]["history_loaded"].get<int>() + part["evaluations"]["new"].get<int>(),
            full["evaluations"]["new"].get<int>());
  // (b) killed: the history cut in the middle of a generation, last line
  // torn, in the folder the killed run had claimed (its owner file).
  fs::create_directories(base + "/cut");
  fs::copy_file(base + "/full/.bionicwear.owner", base + "/cut/.bionicwear.owner");
  {
    std::ifstream in(base + "/full/history.jsonl");
    std::ofstream out(base + "/cut/history.jsonl");
    std::string line;
    for (int i = 0; i < 45 && std::getline(in, line); ++i) out << line << "\n";
    std::getline(in, line);
    out << line.substr(0, line.size() / 2);
  }
  ASSERT_EQ(sh(run + base + "/cut"), 0);
  EXPECT_EQ(read_text(base + "/cut/pareto.csv"), front);
  const auto cut = read_json(base + "/cut/summary.json");
  EXPECT_EQ(cut["evaluations"]["history_loaded"].get<int>(), 45);
  EXPECT_EQ(cut["evaluations"]["new"].get<int>(), full["evaluations"]["new"].get<int>() - 45);
  EXPECT_EQ(cut["hypervolume"], full["hypervolume"]);
  fs::remove_all(base);
}

TEST(Population, TwoRanksGiveTheSameFrontAsOne) {
  const std::string mpiexec = BIONICWEAR_MPIEXEC;
  if (mpiexec.empty() || !fs::exists(mpiexec)) GTEST_SKIP() << "no mpiexec";
  const std::string base = made_tmpdir("mpi");
  std::ofstream(base + "/study.toml") << kSmallMo;
  const std::string f = base + "/study.toml";
  ASSERT_EQ(sh(cli() + " optimize " + f + " -q --no-plots -o " + base + "/one"), 0);
  ASSERT_EQ(sh(mpiexec + " --allow-run-as-root --oversubscribe -n 2 " + cli() + " optimize " + f + " -q --no-plots -o " +
               base + "/two > " + base + "/mpi.log 2>&1"),
            0)
      << read_text(base + "/mpi.log");
  EXPECT_EQ(read_text(base + "/two/pareto.csv"), read_text(base + "/one/pareto.csv"));
  const auto two = read_json(base + "/two/summary.json");
  EXPECT_EQ(two["ranks"].get<int>(), 2);
  EXPECT_EQ(two["hypervolume"], read_json(base + "/one/summary.json")["hypervolume"]);
  std::set<int> ranks;
  std::ifstream in(base + "/two/history.jsonl");
  std::string line;
  while (std::getline(in, line)) ranks.insert(nlohmann::json::parse(line)["rank"].get<int>());
  EXPECT_EQ(ranks, (std::set<int>{0, 1})) << "both ranks evaluated generations";
  fs::remove_all(base);
}

// ------------------------------------------------------ model objectives ----
TEST(Population, WearAgainstThroughputRatioFromAModel) {
  const std::string out = made_tmpdir("wear_tp");
  const Study s = study_from(R"([study]
objective = "analytic:sphere"
seed = 2
[objective]
center = [3.0, 3.0]
throughput_coeffs = [-0.05, -0.05]
throughput0 = 1.3
[variables.x1]
lower = 0.0
upper = 5.0
start = 0.5
[variables.x2]
lower = 0.0
upper = 5.0
start = 0.5
[constraints]
throughput_tol = 0.5
[optimizer]
algorithm = "pagmo:nsga2"
population = 12
generations = 8
objectives = ["wear", "throughput_ratio"]
)");
  ASSERT_TRUE(s.optimizer.objectives[1].maximise);
  const RunResult r = run_mem(s, out);
  std::ifstream in(out + "/pareto.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "x1,x2,wear,throughput_ratio");
  // Along the front, less wear costs throughput (wear falls towards (3, 3), so does the ratio).
  const auto front = pareto_front(s, r);
  ASSERT_GE(front.size(), 3u);
  for (int i : front)
    for (int k : front) {
      const auto& a = r.candidates[static_cast<std::size_t>(i)];
      const auto& b = r.candidates[static_cast<std::size_t>(k)];
      if (a.objectives.at("wear") < b.objectives.at("wear")) {
        EXPECT_LE(a.objectives.at("throughput_ratio"), b.objectives.at("throughput_ratio"));
      }
    }
  // The start design is in the initial generation (marked in pareto.png).
  EXPECT_EQ(r.candidates.front().x, (std::map<std::string, double>{{"x1", 0.5}, {"x2", 0.5}}));
  fs::remove_all(out);
}

TEST(Population, PlotsOfTheFrontAndTheHypervolumeAreDrawn) {
  if (!fs::exists("/usr/bin/gnuplot")) GTEST_SKIP() << "no gnuplot";
  const std::string out = made_tmpdir("plots");
  ASSERT_EQ(sh(cli() + " optimize " + source("studies/opt/constr_nsga2.toml") + " -o " + out +
               " -q --max-evals 200 2> " + out + ".err"),
            0)
      << read_text(out + ".err");
  for (const char* png : {"pareto.png", "hypervolume.png", "convergence.png"}) {
    const fs::path p = fs::path(out) / png;
    ASSERT_TRUE(fs::exists(p)) << png;
    EXPECT_GT(fs::file_size(p), 1000u) << png;
    std::ifstream in(p, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG") << png;
    EXPECT_FALSE(fs::exists(p.string() + ".tmp")) << png;
  }
  const auto j = read_json(out + "/summary.json");
  for (const auto& w : j["warnings"]) EXPECT_EQ(w.get<std::string>().find("gnuplot"), std::string::npos) << w;
  fs::remove_all(out);
  fs::remove(out + ".err");
}

// ------------------------------------------------------- active bounds ----
TEST(Report, ActiveBoundsFlagBoundAndRuleActiveAtTheBestForEveryAlgorithm) {
  const std::string base = made_tmpdir("active");
  const std::string text = R"([study]
objective = "analytic:sphere"
[objective]
center = [7.0, 1.0]
[variables.x1]
lower = 0.0
upper = 5.0
start = 1.0
[variables.x2]
lower = 0.0
upper = 5.0
start = 1.0
[optimizer]
max_evals = 400
)";
  for (const std::string alg : {"LN_COBYLA", "pagmo:pso_gen"}) {
    const std::string out = base + "/" + alg.substr(alg.find(':') + 1);
    run_mem(study_from(text + "algorithm = \"" + alg + "\"\n"), out);
    const auto j = read_json(out + "/summary.json");
    EXPECT_EQ(j["active_bounds"], nlohmann::json::parse(R"(["x1"])")) << alg << ": " << j["best"]["x"];
    const std::string md = read_text(out + "/report.md");
    EXPECT_NE(md.find("x1 = 5 is at its upper bound: widen the range to learn more"), std::string::npos) << md;
  }
  // A design rule holding with equality at the best: centre (1, 3), rule x1 >= x2 -> best (2, 2).
  std::string ruled = text;
  ruled.replace(ruled.find("center = [7.0, 1.0]"), 19, "center = [1.0, 3.0]");
  ruled.replace(ruled.find("start = 1.0"), 11, "start = 3.0");
  const std::string out = base + "/rule";
  run_mem(study_from(ruled + "algorithm = \"LN_COBYLA\"\nxtol_rel = 1e-8\n[constraints]\ndesign_rules = [\"x1 >= x2\"]\n"), out);
  const auto j = read_json(out + "/summary.json");
  EXPECT_EQ(j["active_bounds"], nlohmann::json::parse(R"(["x1 >= x2"])")) << j["best"]["x"];
  fs::remove_all(base);
}

// ------------------------------------------------------ chute objectives ----
namespace bionicwear::studies {
void register_chute_objectives();
}

TEST(Population, ChuteStudyChoosesWearHoldupAndExitSpeed) {
  studies::register_chute_objectives();
  const Study s = load_study(source("studies/opt_abrasive_nsga2.toml"), "optimize");
  ASSERT_EQ(s.optimizer.objectives.size(), 2u);
  EXPECT_EQ(s.optimizer.objectives[1].name, "holdup");
  auto ev = make_study_evaluator(s);
  Evaluation e;
  e.extra = {{"holdup_kg", 2.0}, {"scale_to_full", 10.0}, {"curved_speed_out_m_s", 3.5}};
  EXPECT_DOUBLE_EQ(ev->named_objective(e, "holdup"), 20.0);  // from extra: older histories serve too
  EXPECT_DOUBLE_EQ(ev->named_objective(e, "exit_speed"), 3.5);
  std::string text = read_text(source("studies/opt_abrasive_nsga2.toml"));
  text.replace(text.find("[\"wear\", \"holdup\"]"), 18, "[\"wear\", \"max:exit_speed\", \"throughput_ratio\"]");
  const Study s3 = parse_study(toml::parse(text), source("studies/opt_abrasive_nsga2.toml"), "optimize");
  EXPECT_TRUE(s3.optimizer.objectives[1].maximise);
  EXPECT_TRUE(s3.optimizer.objectives[2].maximise);
  text.replace(text.find("\"throughput_ratio\""), 18, "\"zone9_speed\"");
  try {
    parse_study(toml::parse(text), source("studies/opt_abrasive_nsga2.toml"), "optimize");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& err) {
    const std::string msg = err.what();
    EXPECT_NE(msg.find("optimizer.objectives = zone9_speed"), std::string::npos) << msg;
    EXPECT_NE(msg.find("holdup, exit_speed"), std::string::npos) << msg;
  }
}
