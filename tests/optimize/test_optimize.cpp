// optimize/: study parsing and validation, every NLopt algorithm setting on
// analytic functions with known constrained minima (with and without
// noise), grid snapping, the cache/history, resume after a kill, failure
// handling, and the MPI farm (1 rank vs 2 ranks under mpiexec).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "util/error.hpp"
#include "optimize/run.hpp"
#include "helpers.hpp"

using namespace bionicwear;
using namespace bionicwear::opt;
using namespace bionicwear::opt::test;
namespace fs = std::filesystem;

namespace {

const char* kQuadratic = R"(
[study]
objective = "analytic:constrained-quadratic"
[variables.x1]
lower = 0.0
upper = 5.0
start = 0.5
[variables.x2]
lower = 0.0
upper = 5.0
start = 0.5
)";

std::string with_optimizer(const std::string& base, const std::string& opt_lines) {
  return base + "[optimizer]\n" + opt_lines + "\n";
}

RunResult run_mem(const Study& s, std::optional<int> max_evals = std::nullopt) {
  MpiSession mpi;
  OptimizeOptions ro;
  ro.max_evals = max_evals;
  return run_study(s, ro, mpi);
}

const CandidateResult& best_of(const RunResult& r) {
  EXPECT_GE(r.best, 0);
  return r.candidates.at(static_cast<std::size_t>(std::max(r.best, 0)));
}

std::string write_study(const std::string& dir, const std::string& text) {
  fs::create_directories(dir);
  const std::string f = dir + "/study.toml";
  std::ofstream(f) << text;
  return f;
}

}  // namespace

// ------------------------------------------------------------- parsing ----
TEST(Study, LinearRules) {
  const std::vector<std::string> names{"a0", "b0", "c0"};
  auto r = parse_linear_rule("a0 >= b0", names, "k");
  EXPECT_DOUBLE_EQ(r.value({{"a0", 3}, {"b0", 2}, {"c0", 0}}), -1.0);
  r = parse_linear_rule("2*a0 - b0 <= 3.5", names, "k");
  EXPECT_DOUBLE_EQ(r.value({{"a0", 3}, {"b0", 2}, {"c0", 0}}), 0.5);
  r = parse_linear_rule("c0 > 1.5 a0 + 1", names, "k");
  EXPECT_DOUBLE_EQ(r.value({{"a0", 2}, {"b0", 0}, {"c0", 5}}), -1.0);
  EXPECT_THROW(parse_linear_rule("a0 * b0 >= 1", names, "k"), InputError);
  EXPECT_THROW(parse_linear_rule("a0 = b0", names, "k"), InputError);
  EXPECT_THROW(parse_linear_rule("z9 >= 1", names, "k"), InputError);
}

TEST(Study, BadInputNamesKeyValueRule) {
  const std::string q = kQuadratic;
  auto msg = expect_input_error(q + "[optimizer]\nalgorithm = \"LN_FOO\"\n");
  EXPECT_NE(msg.find("optimizer.algorithm = LN_FOO"), std::string::npos) << msg;
  msg = expect_input_error(q + "[optimizer]\nmaxevals = 3\n");
  EXPECT_NE(msg.find("optimizer.maxevals"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
  msg = expect_input_error(q + "[objective]\ncentre = [1, 2]\n");
  EXPECT_NE(msg.find("objective.centre"), std::string::npos) << msg;
  msg = expect_input_error(q + "[bogus]\nx = 1\n");
  EXPECT_NE(msg.find("bogus"), std::string::npos) << msg;
  msg = expect_input_error(R"([study]
objective = "analytic:sphere"
[variables.k7]
lower = 0.0
upper = 1.0
)");
  EXPECT_NE(msg.find("variables.k7"), std::string::npos) << msg;
  msg = expect_input_error(R"([study]
objective = "analytic:nope"
[variables.x1]
lower = 0.0
upper = 1.0
)");
  EXPECT_NE(msg.find("unknown objective"), std::string::npos) << msg;
  msg = expect_input_error(R"([study]
objective = "analytic:sphere"
[variables.x1]
lower = 2.0
upper = 1.0
)");
  EXPECT_NE(msg.find("variables.x1.lower = 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lower <= upper"), std::string::npos) << msg;
  // Rules infeasible over the box.
  msg = expect_input_error(q + "[constraints]\ndesign_rules = [\"x1 >= x2 + 6\"]\n");
  EXPECT_NE(msg.find("constraints.design_rules"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no design within the bounds"), std::string::npos) << msg;
  // Feasible box, infeasible start.
  msg = expect_input_error(q + "[constraints]\ndesign_rules = [\"x1 >= x2 + 1\"]\n");
  EXPECT_NE(msg.find("infeasible start"), std::string::npos) << msg;
  EXPECT_NE(msg.find("x1 >= x2 + 1"), std::string::npos) << msg;
  msg = expect_input_error(q + "[constraints]\ndesign_rules = [\"x1 >= \"]\n");
  EXPECT_NE(msg.find("design_rules[0]"), std::string::npos) << msg;
  // Start outside bounds.
  msg = expect_input_error(R"([study]
objective = "analytic:sphere"
[variables.x1]
lower = 0.0
upper = 1.0
start = 2.0
)");
  EXPECT_NE(msg.find("variables.x1.start = 2"), std::string::npos) << msg;
  // Sweep without levels.
  msg = expect_input_error("[study]\nobjective = \"analytic:sphere\"\n[sweep]\nmode = \"oat\"\n", "sweep");
  EXPECT_NE(msg.find("sweep.levels"), std::string::npos) << msg;
}

TEST(Study, SnapToManufacturingGrid) {
  auto s = study_from(R"([study]
objective = "analytic:sphere"
[variables.x1]
lower = 0.2
upper = 5.0
step = 0.5
[variables.x2]
lower = 0.0
upper = 9.0
integer = true
)");
  auto m = snap_point(s, {{"x1", 1.26}, {"x2", 3.49}});
  EXPECT_DOUBLE_EQ(m["x1"], 1.5);
  EXPECT_DOUBLE_EQ(m["x2"], 3.0);
  m = snap_point(s, {{"x1", 0.21}, {"x2", 8.9}});
  EXPECT_DOUBLE_EQ(m["x1"], 0.5);  // 0.0 would leave the box: next grid point inside
  EXPECT_DOUBLE_EQ(m["x2"], 9.0);
}

// ---------------------------------------------------------- algorithms ----
struct AlgCase {
  std::string name;
  std::string optimizer;  // [optimizer] lines
  double tol_x;
};

class Algorithms : public ::testing::TestWithParam<AlgCase> {};

TEST_P(Algorithms, FindConstrainedMinimumOfQuadratic) {
  // min (x1-3)^2 + (x2-3)^2 s.t. throughput 1.02 - 0.01 (x1+x2) >= 0.98 -> (2, 2), f = 2.
  const auto& c = GetParam();
  const Study s = study_from(with_optimizer(kQuadratic, c.optimizer));
  const RunResult r = run_mem(s);
  const auto& b = best_of(r);
  EXPECT_NEAR(b.x.at("x1"), 2.0, c.tol_x) << r.algorithm_used << " " << r.stop_reason;
  EXPECT_NEAR(b.x.at("x2"), 2.0, c.tol_x) << r.algorithm_used;
  EXPECT_NEAR(b.mean, 2.0, 4 * c.tol_x) << r.algorithm_used;
  EXPECT_GE(b.throughput_ratio, 0.98 - 1e-9) << "throughput constraint violated by " << r.algorithm_used;
  // Every candidate reported feasible honours the constraint.
  for (const auto& cand : r.candidates)
    if (cand.feasible) {
      EXPECT_GE(cand.throughput_ratio, 0.98 - 1e-9);
    }
  EXPECT_LE(static_cast<int>(r.candidates.size()), s.optimizer.max_evals + 1);
}

TEST_P(Algorithms, FindConstrainedMinimumOfRosenbrockWithDesignRule) {
  // Rosenbrock on [-1.5, 2]^2 with the design rule x1 <= 0.8: minimum at (0.8, 0.64), f = 0.04.
  const auto& c = GetParam();
  const std::string text = R"([study]
objective = "analytic:rosenbrock"
[variables.x1]
lower = -1.5
upper = 2.0
start = -1.0
[variables.x2]
lower = -1.5
upper = 2.0
start = 1.0
[constraints]
design_rules = ["x1 <= 0.8"]
)";
  const Study s = study_from(with_optimizer(text, c.optimizer));
  const RunResult r = run_mem(s);
  const auto& b = best_of(r);
  EXPECT_LE(b.x.at("x1"), 0.8 + 1e-9);
  EXPECT_NEAR(b.x.at("x1"), 0.8, 2 * c.tol_x) << r.algorithm_used << " " << r.stop_reason;
  EXPECT_NEAR(b.x.at("x2"), 0.64, 4 * c.tol_x) << r.algorithm_used;
  EXPECT_NEAR(b.mean, 0.04, 10 * c.tol_x) << r.algorithm_used;
}

INSTANTIATE_TEST_SUITE_P(
    Every, Algorithms,
    ::testing::Values(
        AlgCase{"COBYLA", "algorithm = \"LN_COBYLA\"\nmax_evals = 3000\nxtol_rel = 1e-7", 0.01},
        AlgCase{"BOBYQA_auglag", "algorithm = \"LN_BOBYQA\"\nmax_evals = 800\nxtol_rel = 1e-7", 0.01},
        AlgCase{"SBPLX_auglag", "algorithm = \"LN_SBPLX\"\nmax_evals = 1500\nxtol_rel = 1e-7", 0.01},
        AlgCase{"NELDERMEAD_auglag", "algorithm = \"LN_NELDERMEAD\"\nmax_evals = 1500\nxtol_rel = 1e-7", 0.01},
        AlgCase{"SBPLX_penalty", "algorithm = \"LN_SBPLX\"\nconstraint_handling = \"penalty\"\nmax_evals = 1500\nxtol_rel = 1e-7", 0.01},
        AlgCase{"DIRECT_L_auglag", "algorithm = \"GN_DIRECT_L\"\nmax_evals = 3000\nxtol_rel = 1e-5", 0.05},
        AlgCase{"DIRECT_L_penalty", "algorithm = \"GN_DIRECT_L\"\nconstraint_handling = \"penalty\"\nmax_evals = 3000", 0.05},
        AlgCase{"CRS2_LM_auglag", "algorithm = \"GN_CRS2_LM\"\nmax_evals = 3000\nxtol_rel = 1e-6", 0.05},
        AlgCase{"ISRES", "algorithm = \"GN_ISRES\"\nmax_evals = 3000\nxtol_rel = 1e-6", 0.05},
        AlgCase{"MLSL_LDS_auglag", "algorithm = \"G_MLSL_LDS\"\nlocal_algorithm = \"LN_COBYLA\"\nmax_evals = 3000\nxtol_rel = 1e-6", 0.05}),
    [](const auto& info) { return info.param.name; });

TEST(Noise, NoisyQuadraticStillFindsTheConstrainedMinimum) {
  for (const std::string alg : {"LN_COBYLA", "LN_BOBYQA", "GN_ISRES"}) {
    const std::string text = R"([study]
objective = "analytic:noisy-quadratic"
seed = 5
[objective]
noise = 0.02
[variables.x1]
lower = 0.0
upper = 5.0
start = 0.5
[variables.x2]
lower = 0.0
upper = 5.0
start = 0.5
[noise]
replicates = 2
reevaluate_top = 3
reevaluate_replicates = 4
[optimizer]
max_evals = 600
algorithm = ")" + alg + "\"\n";
    const Study s = study_from(text);
    const RunResult r = run_mem(s);
    const auto& b = best_of(r);
    // The true (noise-free) value at the chosen point is close to the optimum 2.
    const double x1 = b.x.at("x1"), x2 = b.x.at("x2");
    const double f_true = (x1 - 3) * (x1 - 3) + (x2 - 3) * (x2 - 3);
    EXPECT_LT(f_true, 2.15) << alg << " chose (" << x1 << ", " << x2 << "): " << r.stop_reason;
    EXPECT_GE(b.throughput_ratio, 0.98 - 1e-9) << alg;
    EXPECT_NEAR(r.sigma, 0.02, 0.02) << alg << ": noise estimate from the baseline replicates";
    EXPECT_GT(r.ftol_abs, 0.0) << alg << ": ftol_abs tied to the noise";
    EXPECT_GE(b.n_ok, 6) << alg << ": top candidates re-evaluated";
    EXPECT_GE(r.indistinguishable.size(), 1u);
    EXPECT_GT(b.std, 0.0);
  }
}

TEST(Noise, CommonRandomNumbersAndReplicates) {
  const Study s = study_from(R"([study]
objective = "analytic:noisy-quadratic"
[variables.x1]
lower = 0.0
upper = 5.0
[variables.x2]
lower = 0.0
upper = 5.0
)");
  auto ev = make_study_evaluator(s);
  const DesignPoint a{{{"x1", 1.0}, {"x2", 1.0}}}, b{{{"x1", 1.0}, {"x2", 1.5}}};
  // identical key -> identical result; other seed -> other noise
  EXPECT_EQ(ev->evaluate(a, 11, 0).objective, ev->evaluate(a, 11, 0).objective);
  EXPECT_NE(ev->evaluate(a, 11, 0).objective, ev->evaluate(a, 12, 1).objective);
  // CRN: the common part of the noise cancels in differences.
  double var_crn = 0, var_ind = 0;
  for (int k = 0; k < 400; ++k) {
    const double d_crn = ev->evaluate(a, 100 + k, 0).objective - ev->evaluate(b, 100 + k, 0).objective;
    const double d_ind = ev->evaluate(a, 100 + k, 0).objective - ev->evaluate(b, 5000 + k, 0).objective;
    var_crn += (d_crn - (8.0 - 6.25)) * (d_crn - (8.0 - 6.25));
    var_ind += (d_ind - (8.0 - 6.25)) * (d_ind - (8.0 - 6.25));
  }
  EXPECT_LT(var_crn, 0.75 * var_ind);
}

TEST(Grid, SnappedOptimisationPaysOncePerGridPoint) {
  const std::string text = R"([study]
objective = "analytic:constrained-quadratic"
[variables.x1]
lower = 0.0
upper = 5.0
start = 0.5
step = 0.5
[variables.x2]
lower = 0.0
upper = 5.0
start = 0.5
step = 0.5
[optimizer]
algorithm = "LN_COBYLA"
initial_step = 0.3
)";
  History h;  // via run_mem, memory only
  const RunResult r = run_mem(study_from(text));
  const auto& b = best_of(r);
  EXPECT_DOUBLE_EQ(b.x.at("x1"), 2.0);
  EXPECT_DOUBLE_EQ(b.x.at("x2"), 2.0);
  std::set<std::string> seen;
  for (const auto& c : r.candidates) {
    for (const auto& [n, v] : c.x) EXPECT_DOUBLE_EQ(std::round(v / 0.5) * 0.5, v) << n;
    std::string k;
    for (const auto& [n, v] : c.x) k += fmt::format("{}={};", n, v);
    EXPECT_TRUE(seen.insert(k).second) << "grid point evaluated twice: " << k;
  }
  EXPECT_EQ(r.stats.evaluated, static_cast<std::int64_t>(r.candidates.size()) + r.baseline_replicates);
  EXPECT_GE(r.nlopt_calls, static_cast<int>(r.candidates.size()));
}

TEST(Grid, IntegerVariable) {
  const RunResult r = run_mem(study_from(R"([study]
objective = "analytic:sphere"
[objective]
center = [2.4, -1.0]
[variables.x1]
lower = -5
upper = 5
integer = true
start = -4
[variables.x2]
lower = -3.0
upper = 3.0
start = 2.0
[optimizer]
algorithm = "LN_BOBYQA"
)"));
  const auto& b = best_of(r);
  EXPECT_DOUBLE_EQ(b.x.at("x1"), 2.0);
  EXPECT_NEAR(b.x.at("x2"), -1.0, 0.05);
}

// --------------------------------------------------------------- cache ----
TEST(Cache, IdenticalKeysIdenticalResultsAndFileRoundTrip) {
  const std::string dir = tmpdir("cache");
  fs::create_directories(dir);
  const std::string file = dir + "/history.jsonl";
  Task t1 = make_task("ev@v1", DesignPoint{{{"x1", 1.5}, {"x2", 2.0}}}, 7, 0);
  Task t2 = make_task("ev@v1", DesignPoint{{{"x2", 2.0}, {"x1", 1.5}}}, 7, 0);
  EXPECT_EQ(t1.key, t2.key);
  EXPECT_NE(t1.key, make_task("ev@v1", t1.c, 8, 1).key);            // seed/replicate
  EXPECT_NE(t1.key, make_task("ev@v2", t1.c, 7, 0).key);            // version / fidelity
  EXPECT_NE(t1.key, make_task("ev@v1", DesignPoint{}, 7, 0, true).key);  // baseline
  {
    History h(file);
    Record r;
    r.task = t1;
    r.eval.objective = 0.1 + 0.2;
    r.eval.throughput = 1.0 / 3.0;
    r.eval.ok = true;
    r.eval.extra = {{"zone2", 1e-9}};
    h.append(r);
  }
  History h2(file);
  ASSERT_NE(h2.find(t2.key), nullptr);
  EXPECT_EQ(h2.find(t2.key)->eval.objective, 0.1 + 0.2);  // bit-identical
  EXPECT_EQ(h2.find(t2.key)->eval.throughput, 1.0 / 3.0);
  EXPECT_EQ(h2.find(t2.key)->eval.extra["zone2"].get<double>(), 1e-9);
  // Torn last line (killed mid-write) is cut off, the record before kept.
  { std::ofstream(file, std::ios::app) << "{\"key\":\"abc\",\"x\":{"; }
  History h3(file);
  EXPECT_EQ(h3.repaired_lines(), 1);
  EXPECT_EQ(h3.records().size(), 1u);
  History h4(file);
  EXPECT_EQ(h4.repaired_lines(), 0);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------- CLI ----
namespace {
const char* kResumeStudy = R"([study]
name = "resume"
objective = "analytic:constrained-quadratic"
seed = 3
[variables.x1]
lower = 0.0
upper = 5.0
start = 0.5
[variables.x2]
lower = 0.0
upper = 5.0
start = 0.5
[constraints]
design_rules = ["x1 >= 0.5 * x2"]
[optimizer]
algorithm = "LN_COBYLA"
max_evals = 60
xtol_rel = 1e-6
)";

}  // namespace

TEST(Resume, KilledRunRestartedRepeatsNothingAndEndsAtTheSameAnswer) {
  const std::string base = tmpdir("resume");
  const std::string f = write_study(base, kResumeStudy);
  const std::string full = base + "/full", part = base + "/part", cut = base + "/cut";
  ASSERT_EQ(sh(cli() + " optimize " + f + " -o " + full + " -q --no-plots"), 0);
  const auto h_full = read_history(full);
  const auto s_full = read_json(full + "/summary.json");

  // (a) --max-evals k, then the full budget.
  ASSERT_EQ(sh(cli() + " optimize " + f + " -o " + part + " -q --no-plots --max-evals 12"), 0);
  const auto h_k = read_history(part);
  ASSERT_EQ(sh(cli() + " optimize " + f + " -o " + part + " -q --no-plots"), 0);
  const auto h_part = read_history(part);
  const auto s_part = read_json(part + "/summary.json");
  EXPECT_EQ(s_part["evaluations"]["history_loaded"].get<int>(), static_cast<int>(h_k.size()));
  EXPECT_EQ(s_part["evaluations"]["new"].get<int>(), static_cast<int>(h_full.size() - h_k.size()));
  EXPECT_EQ(h_part.size(), h_full.size());
  std::set<std::string> keys;
  for (const auto& j : h_part) EXPECT_TRUE(keys.insert(j["key"].get<std::string>()).second) << "repeated " << j["key"];
  EXPECT_EQ(s_part["best"]["x"], s_full["best"]["x"]);
  EXPECT_EQ(s_part["best"]["objective"], s_full["best"]["objective"]);

  // (b) a history truncated by a kill (last records lost, last line torn),
  // in a folder the killed run had claimed (its owner file).
  fs::create_directories(cut);
  fs::copy_file(full + "/.bionicwear.owner", cut + "/.bionicwear.owner");
  {
    std::ofstream out(cut + "/history.jsonl");
    for (std::size_t i = 0; i < 20; ++i) out << h_full[i].dump() << "\n";
    const std::string torn = h_full[20].dump();
    out << torn.substr(0, torn.size() / 2);
  }
  ASSERT_EQ(sh(cli() + " optimize " + f + " -o " + cut + " -q --no-plots"), 0);
  const auto s_cut = read_json(cut + "/summary.json");
  EXPECT_EQ(s_cut["evaluations"]["history_loaded"].get<int>(), 20);
  EXPECT_EQ(s_cut["evaluations"]["new"].get<int>(), static_cast<int>(h_full.size()) - 20);
  EXPECT_EQ(s_cut["best"]["x"], s_full["best"]["x"]);
  EXPECT_EQ(read_history(cut).size(), h_full.size());

  // (c) a finished run started again evaluates nothing.
  ASSERT_EQ(sh(cli() + " optimize " + f + " -o " + full + " -q --no-plots"), 0);
  EXPECT_EQ(read_json(full + "/summary.json")["evaluations"]["new"].get<int>(), 0);
  EXPECT_EQ(read_history(full).size(), h_full.size());
  for (const char* out : {"best.toml", "history.csv", "candidates.csv", "summary.json", "report.md"})
    EXPECT_TRUE(fs::exists(full + "/" + out)) << out;
  // best.toml = [best] + the resolved study; it loads again as a study.
  const Study again = load_study(full + "/best.toml", "optimize");
  EXPECT_EQ(again.optimizer.max_evals, 60);
  EXPECT_EQ(again.rules.size(), 1u);
  const toml::table bt = toml::parse_file(full + "/best.toml");
  EXPECT_NEAR(bt["best"]["x"]["x1"].value_or(0.0), s_full["best"]["x"]["x1"].get<double>(), 1e-12);
  fs::remove_all(base);
}

TEST(Cli, BadInputFailsBeforeAnyEvaluation) {
  const std::string base = tmpdir("badcli");
  const std::string f = write_study(base, std::string(kResumeStudy) + "[noise]\nreplicate = 3\n");
  EXPECT_EQ(sh(cli() + " optimize " + f + " -o " + base + "/out -q 2> " + base + "/err.txt"), 2);
  std::ifstream in(base + "/err.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("noise.replicate"), std::string::npos) << ss.str();
  EXPECT_FALSE(fs::exists(base + "/out/history.jsonl"));
  fs::remove_all(base);
}

namespace {
const char* kSweepStudy = R"([study]
name = "sweep"
objective = "analytic:noisy-quadratic"
seed = 9
[objective]
center = [4.0, 2.5, 50.0, 35.0]
weights = [1.0, 2.0, 0.01, 0.02]
throughput_coeffs = [0.0, -0.01, 0.0, 0.0]
noise = 0.05
fail_above = { a0 = 4.5 }
[constraints]
design_rules = ["a0 >= b0"]
[noise]
replicates = 2
[sweep]
mode = "oat"
base = { a0 = 3.0, b0 = 2.0, c0 = 40.0, d0 = 30.0 }
[sweep.levels]
a0 = [2.0, 3.0, 4.0, 5.0]
b0 = [1.5, 2.0, 2.5, 3.0]
c0 = [30.0, 40.0, 50.0, 60.0]
d0 = [25.0, 30.0, 35.0, 40.0]
)";

std::map<std::string, std::pair<bool, double>> history_values(const std::string& dir) {
  std::map<std::string, std::pair<bool, double>> m;
  for (const auto& j : read_history(dir)) {
    const auto& e = j["eval"];
    m[j["key"].get<std::string>()] = {e["ok"].get<bool>(), e["objective"].is_number() ? e["objective"].get<double>() : -1e300};
  }
  return m;
}
}  // namespace

TEST(Sweep, ThesisOatDeduplicatesAndRecordsFailures) {
  const std::string base = tmpdir("sweep");
  const std::string f = write_study(base, kSweepStudy);
  ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + base + "/one -q --no-plots"), 0);
  const auto s = read_json(base + "/one/summary.json");
  EXPECT_EQ(s["candidates"].get<int>(), 13);  // Table 6.9: 1 base + 4 x 3
  const auto h = read_history(base + "/one");
  EXPECT_EQ(h.size(), 2u + 13u * 2u);         // baseline + 13 points, 2 replicates each
  int failed = 0;
  for (const auto& j : h)
    if (!j["eval"]["ok"].get<bool>()) {
      ++failed;
      EXPECT_EQ(j["x"]["a0"].get<double>(), 5.0);
      EXPECT_EQ(j["attempts"].get<int>(), 2);  // re-queued once, then recorded
      EXPECT_NE(j["eval"]["error"].get<std::string>().find("simulated failure"), std::string::npos);
    }
  EXPECT_EQ(failed, 2);
  EXPECT_EQ(s["evaluations"]["failed"].get<int>(), 2);
  // True optimum of the stand-in on this grid: a0 = 4 or c0 = 50 (f = 2), within the noise.
  EXPECT_LT(s["best"]["objective"].get<double>(), 2.1);
  EXPECT_TRUE(s["best"]["feasible"].get<bool>());
  // max-evals caps the points; rerun completes the rest from the history.
  ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + base + "/cap -q --no-plots --max-evals 5"), 0);
  EXPECT_EQ(read_history(base + "/cap").size(), 2u + 5u * 2u);
  ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + base + "/cap -q --no-plots"), 0);
  EXPECT_EQ(history_values(base + "/cap"), history_values(base + "/one"));
  fs::remove_all(base);
}

TEST(Mpi, TwoRankSweepGivesTheSameHistoryAsOneRank) {
  const std::string mpiexec = BIONICWEAR_MPIEXEC;
  if (mpiexec.empty() || !fs::exists(mpiexec)) GTEST_SKIP() << "no mpiexec";
  const std::string base = tmpdir("mpi");
  const std::string f = write_study(base, kSweepStudy);
  ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + base + "/one -q --no-plots"), 0);
  ASSERT_EQ(sh(mpiexec + " --allow-run-as-root --oversubscribe -n 2 " + cli() + " sweep " + f + " -o " + base +
               "/two -q --no-plots > " + base + "/mpi.log 2>&1"),
            0);
  const auto one = history_values(base + "/one"), two = history_values(base + "/two");
  EXPECT_EQ(one.size(), 28u);
  EXPECT_EQ(one, two);
  const auto s2 = read_json(base + "/two/summary.json");
  EXPECT_EQ(s2["ranks"].get<int>(), 2);
  std::set<int> ranks;
  for (const auto& j : read_history(base + "/two")) ranks.insert(j["rank"].get<int>());
  EXPECT_EQ(ranks, (std::set<int>{0, 1})) << "both ranks evaluated";
  // Singleton MPI init (not launched by mpirun) works too.
  ASSERT_EQ(sh("BIONICWEAR_MPI=1 " + cli() + " sweep " + f + " -o " + base + "/single -q --no-plots"), 0);
  EXPECT_EQ(history_values(base + "/single"), one);
  fs::remove_all(base);
}

// ------------------------------------------------------------- plug-in ----
namespace {
/// A stand-in for a geometry-backed objective: a0 < b0 has no geometry
/// (throws), so it asks never to be evaluated there, and it exports STL.
class GeometryEvaluator final : public Evaluator {
 public:
  explicit GeometryEvaluator(double scale) : scale_(scale) {}
  Evaluation evaluate(const DesignPoint& c, std::uint64_t, int) override {
    const double a = c.x.at("a0"), b = c.x.at("b0");
    if (a < b - 1e-9) throw std::runtime_error("no geometry for a0 < b0");
    ++calls;
    Evaluation e;
    e.objective = scale_ * ((a - 1) * (a - 1) + (b - 3) * (b - 3));  // unconstrained min (1, 3): violates a0 >= b0
    e.throughput = 1.0;
    e.ok = true;
    e.extra = {{"zone2", 0.5 * e.objective}};
    return e;
  }
  Evaluation evaluate_baseline(std::uint64_t, int) override {
    Evaluation e;
    e.objective = 10 * scale_;
    e.throughput = 1.0;
    e.ok = true;
    return e;
  }
  std::string key() const override { return fmt::format("test:geometry@v1 scale={}", scale_); }
  bool needs_feasible_design() const override { return true; }
  std::vector<std::string> allowed_variables() const override { return {"a0", "b0"}; }
  DesignExport design_export() const override {
    return [](const DesignPoint& c, const fs::path& stl) {
      std::ofstream(stl) << fmt::format("solid a0={} b0={}\nendsolid\n", c.x.at("a0"), c.x.at("b0"));
    };
  }
  static inline int calls = 0;

 private:
  double scale_;
};
}  // namespace

TEST(PlugIn, RegisteredObjectiveWithDesignRulesAndStlExport) {
  register_objective({"test:geometry", "test stand-in for chute:abrasive", [](const ObjectiveConfig& cfg) {
                        const double scale = cfg.keys->number("scale", 1.0);
                        return std::unique_ptr<Evaluator>(std::make_unique<GeometryEvaluator>(scale));
                      }});
  const std::string text = R"([study]
objective = "test:geometry"
[objective]
scale = 2.0
[variables.a0]
lower = 0.5
upper = 5.0
start = 4.0
step = 0.5
[variables.b0]
lower = 0.5
upper = 5.0
start = 1.0
step = 0.5
[constraints]
design_rules = ["a0 >= b0"]
[optimizer]
algorithm = "LN_COBYLA"
max_evals = 200
)";
  // Unknown objective keys and variables are rejected by the plug-in path too.
  EXPECT_THROW(study_from(std::string(text) + "[objective]\n"), std::exception);  // duplicate table: TOML error
  auto msg = expect_input_error(std::string(text).replace(text.find("scale = 2.0"), 11, "scael = 2.0"));
  EXPECT_NE(msg.find("objective.scael"), std::string::npos) << msg;
  std::string bad_var = text;
  bad_var.replace(bad_var.find("[variables.b0]"), 14, "[variables.e0]");
  bad_var.replace(bad_var.find("a0 >= b0"), 8, "a0 >= e0");
  msg = expect_input_error(bad_var);
  EXPECT_NE(msg.find("variables.e0"), std::string::npos) << msg;

  const std::string dir = tmpdir("plugin");
  MpiSession mpi;
  OptimizeOptions ro;
  ro.out_dir = dir;
  ro.plots = false;
  const RunResult r = run_study(study_from(text), ro, mpi);
  const auto& b = best_of(r);
  EXPECT_DOUBLE_EQ(b.x.at("a0"), 2.0);  // constrained minimum on the grid: a0 = b0 = 2
  EXPECT_DOUBLE_EQ(b.x.at("b0"), 2.0);
  EXPECT_EQ(r.stats.failures, 0) << "a rule-breaking design reached the evaluator";
  for (const auto& c : r.candidates)
    if (c.n > 0) {
      EXPECT_GE(c.x.at("a0"), c.x.at("b0"));
    }
  EXPECT_TRUE(fs::exists(dir + "/best.stl"));
  std::ifstream stl(dir + "/best.stl");
  std::string first;
  std::getline(stl, first);
  EXPECT_EQ(first, "solid a0=2 b0=2");
  const auto h = read_history(dir);
  ASSERT_FALSE(h.empty());
  EXPECT_TRUE(h.back()["eval"].contains("extra"));
  // The summary compares the best with the start design (a0 4, b0 1).
  std::ifstream sj(dir + "/summary.json");
  const nlohmann::json sum = nlohmann::json::parse(sj);
  ASSERT_TRUE(sum.contains("start"));
  EXPECT_DOUBLE_EQ(sum["start"]["x"]["a0"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(sum["start"]["x"]["b0"].get<double>(), 1.0);
  const double f0 = sum["start"]["objective"], fb = sum["best"]["objective"];
  EXPECT_GT(f0, fb);
  EXPECT_NEAR(sum["best_vs_start_pct"].get<double>(), 100.0 * (f0 - fb) / f0, 1e-9);
  std::ifstream md(dir + "/report.md");
  const std::string report((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("Against the start design"), std::string::npos);
  // One replicate per candidate of a noiseless objective: no spread is
  // known, and the table says so ("–") instead of a sample std of 0.
  EXPECT_EQ(r.sigma, 0);
  EXPECT_NE(report.find(" | – | "), std::string::npos) << report;
  EXPECT_EQ(report.find(" | 0 | "), std::string::npos) << report;
  fs::remove_all(dir);
  // Other settings, continuous variables: never evaluated where a0 < b0 either.
  for (const std::string opt : {"algorithm = \"LN_COBYLA\"", "algorithm = \"LN_SBPLX\"\nconstraint_handling = \"penalty\"",
                                "algorithm = \"LN_BOBYQA\"", "algorithm = \"GN_DIRECT_L\"\nmax_evals = 600"}) {
    std::string t2 = text;
    t2.replace(t2.find("step = 0.5"), 10, "step = 0.0");
    t2.replace(t2.find("step = 0.5"), 10, "step = 0.0");
    t2 = t2.substr(0, t2.find("[optimizer]")) + "[optimizer]\n" + opt + "\nxtol_rel = 1e-6\n";
    const RunResult r2 = run_mem(study_from(t2));
    const auto& b2 = best_of(r2);
    EXPECT_NEAR(b2.x.at("a0"), 2.0, 0.02) << opt << " " << r2.algorithm_used << " " << r2.stop_reason;
    EXPECT_NEAR(b2.x.at("b0"), 2.0, 0.02) << opt;
    EXPECT_EQ(r2.stats.failures, 0) << opt;
  }
}

TEST(Cli, PlotsWithAndWithoutGnuplot) {
  const std::string base = tmpdir("plots");
  const std::string f = write_study(base, kSweepStudy);
  ASSERT_EQ(sh("BIONICWEAR_GNUPLOT=/nonexistent/gnuplot " + cli() + " sweep " + f + " -o " + base + "/nogp -q 2> " + base +
               "/err.txt"),
            0);
  EXPECT_TRUE(fs::exists(base + "/nogp/sweep.gp"));
  EXPECT_TRUE(fs::exists(base + "/nogp/sweep.dat"));
  EXPECT_FALSE(fs::exists(base + "/nogp/sweep.png"));
  const auto s = read_json(base + "/nogp/summary.json");
  bool warned = false;
  for (const auto& w : s["warnings"]) warned |= w.get<std::string>().find("gnuplot not found") != std::string::npos;
  EXPECT_TRUE(warned);
  if (fs::exists("/usr/bin/gnuplot")) {
    ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + base + "/gp -q"), 0);
    EXPECT_GT(fs::file_size(base + "/gp/sweep.png"), 1000u);
    EXPECT_GT(fs::file_size(base + "/gp/convergence.png"), 1000u);
    EXPECT_FALSE(fs::exists(base + "/gp/sweep.png.tmp"));
  }
  fs::remove_all(base);
}

TEST(Resume, SweepKilledWithSigkillResumesWithoutRepeats) {
  const std::string base = tmpdir("kill");
  const std::string f = write_study(base, R"([study]
objective = "analytic:sleep"
[objective]
duration_s = 0.05
baseline_duration_s = 0.0
[noise]
sigma = 0.0
[sweep]
mode = "factorial"
[sweep.levels]
x1 = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]
x2 = [0.0, 1.0]
)");
  const std::string dir = base + "/out";
  // 20 points x 50 ms; killed (SIGKILL, no clean-up) after ~0.4 s.
  sh("timeout -s KILL 0.4 " + cli() + " sweep " + f + " -o " + dir + " -q --no-plots > /dev/null 2>&1");
  const auto before = read_history(dir);
  EXPECT_LT(before.size(), 21u) << "the kill came too late to test anything";
  ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + dir + " -q --no-plots"), 0);
  const auto after = read_history(dir);
  EXPECT_EQ(after.size(), 21u);  // baseline + 20 points, each exactly once
  std::set<std::string> keys;
  for (const auto& j : after) EXPECT_TRUE(keys.insert(j["key"].get<std::string>()).second) << j["key"];
  const auto s = read_json(dir + "/summary.json");
  EXPECT_EQ(s["evaluations"]["new"].get<std::size_t>() + s["evaluations"]["history_loaded"].get<std::size_t>(), 21u);
  fs::remove_all(base);
}

// A model's design rules come first; a study rule with the same
// coefficients is dropped when equal, replaces the design's when tighter,
// and is an error when looser; other study rules are added.
TEST(Study, DesignRulesMergeWithTheStudysOwn) {
  const std::vector<std::string> names{"a0", "b0", "c0"};
  const std::vector<NamedRule> design{{"a0 >= b0 (particles can pass)", "a0 >= b0"}, {"c0 > 2 a0 (rows)", "c0 > 2*a0"}};
  auto study = [&](std::vector<std::string> texts) {
    std::vector<LinearRule> v;
    for (const auto& t : texts) v.push_back(parse_linear_rule(t, names, "k"));
    return v;
  };
  auto merged = merge_design_rules(design, study({"a0 >= b0", "c0 >= 2*a0 + 1", "b0 <= 3"}), names);
  ASSERT_EQ(merged.size(), 3u);
  EXPECT_EQ(merged[0].name, "a0 >= b0 (particles can pass)");  // restated: the design's, harmless
  EXPECT_EQ(merged[1].text, "c0 >= 2*a0 + 1");                 // tightened in place
  EXPECT_EQ(merged[2].text, "b0 <= 3");                        // added
  EXPECT_EQ(merged[0].coef, parse_linear_rule("a0 >= b0", names, "k").coef);
  try {
    (void)merge_design_rules(design, study({"b0 <= 3", "c0 >= 2*a0 - 1"}), names);
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("constraints.design_rules[1]"), std::string::npos) << m;
    EXPECT_NE(m.find("looser than the design rule \"c0 > 2*a0\""), std::string::npos) << m;
  }
}

TEST(Resume, RecordsOfOtherSettingsAreNotReusedAndTheRunSaysSo) {
  const std::string base = tmpdir("foreign");
  const std::string f = write_study(base, kSweepStudy);
  ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + base + "/out -q --no-plots"), 0);
  const auto first = read_history(base + "/out");
  ASSERT_FALSE(first.empty());
  EXPECT_TRUE(read_json(base + "/out/summary.json")["warnings"].empty());
  // The same study edited (another objective setting) and run on the same
  // folder: it resumes, but none of the history applies.
  std::string other = kSweepStudy;
  other.replace(other.find("noise = 0.05"), 12, "noise = 0.04");
  ASSERT_EQ(write_study(base, other), f);
  ASSERT_EQ(sh(cli() + " sweep " + f + " -o " + base + "/out --no-plots > /dev/null 2> " + base + "/err.txt"), 0);
  const auto j = read_json(base + "/out/summary.json");
  ASSERT_EQ(j["warnings"].size(), 1u) << j["warnings"].dump();
  const std::string w = j["warnings"][0].get<std::string>();
  EXPECT_NE(w.find(fmt::format("{} of its {} records", first.size(), first.size())), std::string::npos) << w;
  EXPECT_NE(w.find("not reused"), std::string::npos) << w;
  EXPECT_NE(read_text(base + "/err.txt").find("not reused"), std::string::npos) << "said when the run starts";
  EXPECT_EQ(j["evaluations"]["new"].get<std::size_t>(), first.size());
  EXPECT_EQ(read_history(base + "/out").size(), 2 * first.size());
  fs::remove_all(base);
}
