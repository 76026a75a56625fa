// `bionicwear analytic` through the CLI binary (BIONICWEAR_CLI) and the
// registry behind it: JSON output, defaults, and loud bad-input errors.
#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "util/error.hpp"
#include "analytic/registry.hpp"

namespace ana = bionicwear::analytic;
using bionicwear::InputError;

namespace {

struct CliRun {
  int code;
  std::string out;  // stdout
  std::string err;  // stderr
};

CliRun run_cli(const std::string& args) {
  static int counter = 0;
  const std::string err_file =
      ::testing::TempDir() + "ana_cli_err_" + std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string cmd = std::string(BIONICWEAR_CLI) + " analytic " + args + " 2>" + err_file;
  CliRun r{-1, {}, {}};
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (FILE* f = fopen(err_file.c_str(), "r")) {
    while ((n = fread(buf.data(), 1, buf.size(), f)) > 0) r.err.append(buf.data(), n);
    fclose(f);
    std::remove(err_file.c_str());
  }
  return r;
}

void expect_error(const std::string& args, const std::string& needle) {
  const CliRun r = run_cli(args);
  EXPECT_EQ(r.code, 2) << args << "\nstdout: " << r.out << "\nstderr: " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\nstderr: " << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace

TEST(AnalyticCli, RobertsChuteDefaultsGiveThesisZoneTwo) {
  const CliRun r = run_cli("roberts-chute");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("model"), "roberts-chute");
  EXPECT_DOUBLE_EQ(j.at("inputs").at("R1").get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j.at("inputs").at("theta0_deg").get<double>(), 28.36);
  EXPECT_DOUBLE_EQ(j.at("inputs").at("alpha").get<double>(), 3.0e-13);
  EXPECT_NEAR(j.at("outputs").at("wear_rate_m3_s").get<double>(), 1.68e-10, 0.01 * 1.68e-10);
  EXPECT_NEAR(j.at("outputs").at("gamma").get<double>(), -4.68, 0.03 * 4.68);
}

TEST(AnalyticCli, OverridesAreResolvedAndEchoed) {
  const CliRun r = run_cli("roberts-chute R1=2.5 q_b=13.89");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j.at("inputs").at("R1").get<double>(), 2.5);
  EXPECT_DOUBLE_EQ(j.at("inputs").at("q_b").get<double>(), 13.89);
  EXPECT_DOUBLE_EQ(j.at("inputs").at("mu_e").get<double>(), 0.47);  // default kept
  // The wear rate is linear in q_b.
  const CliRun half = run_cli("roberts-chute R1=2.5 q_b=27.78");
  const auto j2 = nlohmann::json::parse(half.out);
  EXPECT_NEAR(2.0 * j.at("outputs").at("wear_rate_m3_s").get<double>(),
              j2.at("outputs").at("wear_rate_m3_s").get<double>(), 1e-22);
}

TEST(AnalyticCli, ListShowsEveryModelWithParameters) {
  const CliRun r = run_cli("list");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const auto& m : ana::models()) {
    EXPECT_NE(r.out.find(m.name), std::string::npos) << m.name;
  }
  EXPECT_NE(r.out.find("theta_start_deg"), std::string::npos);
  EXPECT_NE(r.out.find("m^2/N"), std::string::npos);

  const CliRun js = run_cli("list --json");
  ASSERT_EQ(js.code, 0) << js.err;
  const auto j = nlohmann::json::parse(js.out);
  ASSERT_TRUE(j.is_array());
  EXPECT_EQ(j.size(), ana::models().size());
  for (const auto& m : j) {
    EXPECT_TRUE(m.contains("name"));
    EXPECT_TRUE(m.contains("equations"));
    for (const auto& p : m.at("parameters")) {
      EXPECT_TRUE(p.contains("unit")) << p.dump();
      EXPECT_TRUE(p.contains("default")) << p.dump();
      EXPECT_TRUE(p.contains("domain")) << p.dump();
    }
  }
}

TEST(AnalyticCli, EveryModelRunsOnItsDefaultsOrNamesTheMissingParameter) {
  for (const auto& m : ana::models()) {
    bool complete = true;
    for (const auto& p : m.parameters) complete = complete && p.default_value.has_value();
    if (complete) {
      const auto j = ana::run_model(m.name, {});
      EXPECT_FALSE(j.at("outputs").empty()) << m.name;
    } else {
      try {
        ana::run_model(m.name, {});
        ADD_FAILURE() << m.name << ": expected a missing-parameter error";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("(missing)"), std::string::npos) << e.what();
      }
    }
  }
}

TEST(AnalyticCli, BadInputExitsTwoWithKeyValueRule) {
  expect_error("no-such-model", "model = no-such-model: unknown model");
  expect_error("", "model = (missing)");
  expect_error("roberts-chute foo=1", "foo = 1: unknown parameter of model roberts-chute");
  expect_error("roberts-chute R1=abc", "R1 = 'abc': not a finite number");
  expect_error("roberts-chute R1=-2", "R1 = -2: must lie in (0, inf)");
  expect_error("roberts-chute q_b=-1", "q_b = -1: must lie in [0, inf)");
  expect_error("roberts-chute theta_end_deg=95", "theta_end_deg = 95: must lie in [0, 90]");
  expect_error("roberts-chute theta_end_deg=30", "theta_end_deg = 30: must be > theta_start_deg");
  expect_error("roberts-chute mu_e=3", "v^2 of Eq. 6.2 turns negative");
  expect_error("roberts-chute theta_start_deg=20", "theta_start_deg = 20: must be >= theta0_deg (28.36)");
  expect_error("impact-chute-trajectory x0=0", "x0 = 0: the stream is still rising");
  expect_error("impact-chute-trajectory e=1.01", "e = 1.01: must lie in (0, 1]");
  expect_error("sphere-indentation reading=4", "reading = 4: must lie in {1, 2, 3}");
  expect_error("brittle-sliding exponent_set=1.5", "exponent_set = 1.5");
  expect_error("flash-temperature v_s=0.5", "disk Peclet number");
  expect_error("neilson-gilchrist k0=0.5 eps_c=1e9 eps_d=1e9", "k0 = 0.5");
  expect_error("pin-on-disk r_p=-1", "r_p = -1: must lie in (0, inf)");
  expect_error("roberts-chute R1", "R1");  // token without '='
  expect_error("roberts-chute R1=1 R1=2", "R1");  // given twice
  expect_error("hertz-impact e=1.5", "e = 1.5: must lie in (0, 1]");
  expect_error("hertz-impact e=0", "e = 0: must lie in (0, 1]");
  expect_error("hertz-impact r_p=-0.002", "r_p = -0.002");
  expect_error("curved-chute-wear theta_m_deg=60 kappa1=1e-3", "v0 = (missing)");
  expect_error("list --yaml", "--yaml");
}

TEST(AnalyticRegistry, LibraryErrorsNameParameterValueAndRule) {
  try {
    ana::run_model("roberts-chute", {{"v0", "-1"}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("v0 = -1: must lie in [0, inf)", 0), 0u) << e.what();
  }
  EXPECT_THROW(ana::find_model("nope"), InputError);
  EXPECT_THROW(ana::evaluate_output("roberts-chute", {{"R1", 0.0}}, "gamma"), InputError);
  EXPECT_THROW(ana::evaluate_output("roberts-chute", {}, "no_such_output"), InputError);
  // Names are unique and kebab-case.
  for (const auto& m : ana::models()) {
    for (char c : m.name) EXPECT_TRUE((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-') << m.name;
    int count = 0;
    for (const auto& o : ana::models()) count += o.name == m.name;
    EXPECT_EQ(count, 1) << m.name;
    for (const auto& p : m.parameters)
      if (p.default_value) {
        EXPECT_TRUE(p.domain.contains(*p.default_value)) << m.name << "." << p.name;
      }
  }
}
