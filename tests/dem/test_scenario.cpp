// Scenario files and the simulate command: strict keys, outputs, restart.
#include <gtest/gtest.h>

#include "tests/common/tiny_scenario.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/scenario/scenario.hpp"
#include "util/error.hpp"

namespace fs = std::filesystem;
using namespace bionicwear::dem;

namespace {
const char* const kBase = bionicwear::testdata::kTinyScenario;

// The scenario folders, removed when the test program exits.
struct ScratchDirs {
  std::vector<fs::path> dirs;
  ~ScratchDirs() {
    std::error_code ec;
    for (const auto& d : dirs) fs::remove_all(d, ec);
  }
};
ScratchDirs& scratch_dirs() {
  static ScratchDirs s;
  return s;
}

fs::path write_scenario(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("bw_dem_" + name);
  fs::remove_all(dir);
  scratch_dirs().dirs.push_back(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "s.toml") << text;
  return dir;
}
int run(const std::string& args) { return std::system((std::string(BIONICWEAR_CLI) + " " + args + " > /dev/null 2>&1").c_str()); }
nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}
}  // namespace

TEST(Scenario, UnknownKeysAndBadValuesNameTheKey) {
  struct C { std::string edit, key; };
  for (const C& c : {C{"[simulation]\nduration = 0.03\nfoo = 1\n", "simulation.foo"},
                     C{"[simulation]\nduration = 0.03\nrelist_above = 1.5\n", "simulation.relist_above"},
                     C{"", ""}}) {
    if (c.key.empty()) continue;
    std::string text = kBase;
    text.replace(text.find("[simulation]\nduration = 0.03\n"), std::string("[simulation]\nduration = 0.03\n").size(), c.edit);
    const fs::path d = write_scenario("keys", text);
    try {
      load_scenario(d / "s.toml");
      FAIL() << "accepted " << c.key;
    } catch (const bionicwear::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.key), std::string::npos) << e.what();
    }
  }
  {
    std::string text = kBase;
    text.replace(text.find("velocity = [0.2, 0.0, 0.0]"), 26, "velocty = [0.2, 0.0, 0.0]");
    const fs::path d = write_scenario("keys2", text);
    try {
      load_scenario(d / "s.toml");
      FAIL();
    } catch (const bionicwear::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("walls[0].motion.velocty"), std::string::npos) << e.what();
    }
  }
  {
    std::string text = kBase;
    text.replace(text.find("dt_rayleigh_fraction = 0.5"), 26, "dt_rayleigh_fraction = 2.5");
    const fs::path d = write_scenario("keys3", text);
    EXPECT_THROW(load_scenario(d / "s.toml"), bionicwear::InputError);  // above 187 % t_R
  }
}

TEST(Scenario, SimulateWritesOutputsAndRestartEqualsUninterrupted) {
  const fs::path d = write_scenario("run", kBase);
  const std::string s = (d / "s.toml").string();
  ASSERT_EQ(run("simulate " + s + " -o " + (d / "full").string() + " --checkpoint-every 0.006 -q"), 0);
  for (const char* f : {"summary.json", "timeseries.csv", "zones.csv", "particles.pvd", "wall_floor.pvd", "wall_floor_final.vtp"})
    EXPECT_TRUE(fs::exists(d / "full" / f)) << f;
  // a run stopped (as if killed) after a checkpoint, then restarted
  ASSERT_EQ(run("simulate " + s + " -o " + (d / "part").string() + " --checkpoint-every 0.006 --stop-at 0.013 -q"), 0);
  ASSERT_TRUE(fs::exists(d / "part" / "checkpoint.bin"));
  ASSERT_EQ(run("simulate " + s + " --restart " + (d / "part").string() + " --checkpoint-every 0.006 -q"), 0);
  const auto a = read_json(d / "full" / "summary.json"), b = read_json(d / "part" / "summary.json");
  EXPECT_GT(a["particles_inserted"].get<double>(), 10);
  EXPECT_GT(a["zones"]["floor/bottom"]["archard_m3"].get<double>(), 0.0);
  EXPECT_EQ(a["zones"], b["zones"]);
  EXPECT_EQ(a["throughput"], b["throughput"]);
  EXPECT_EQ(a["particles_final"], b["particles_final"]);
  std::ifstream ta(d / "full" / "timeseries.csv"), tb(d / "part" / "timeseries.csv");
  std::string sa((std::istreambuf_iterator<char>(ta)), {}), sb((std::istreambuf_iterator<char>(tb)), {});
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(run("simulate " + s + " -o " + (d / "x").string() + " --checkpoint-every -1"), 2 << 8);
}

TEST(Scenario, ShippedExampleParses) {
  const Scenario sc = load_scenario(fs::path(BIONICWEAR_SOURCE_DIR) / "studies/scenarios/chute_demo.toml");
  EXPECT_EQ(sc.walls.size(), 1u);
  EXPECT_EQ(sc.walls[0].zone_names().size(), 3u);
  EXPECT_EQ(sc.sensors.size(), 1u);
}

TEST(Verify, CliJsonHasTheRequiredFields) {
  const fs::path d = write_scenario("verify", "");
  ASSERT_EQ(std::system((std::string(BIONICWEAR_CLI) + " verify --json > " + (d / "v.json").string()).c_str()), 0);
  std::ifstream in(d / "v.json");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j["case"] == "pin-on-disk") {
      EXPECT_TRUE(j.contains("wear_per_revolution_m3"));
      EXPECT_TRUE(j.contains("normal_force_N"));
    } else if (j["case"] == "impact") {
      for (const char* k : {"cutting_energy_J", "deformation_energy_J", "mean_normal_force_N", "mean_tangential_force_N", "contact_time_s"})
        EXPECT_TRUE(j.contains(k)) << k;
    } else {
      for (const char* k : {"restitution_measured", "contact_time_s", "contact_time_analytic_s", "peak_overlap_m", "peak_overlap_analytic_m"})
        EXPECT_TRUE(j.contains(k)) << k;
    }
    ++n;
  }
  EXPECT_EQ(n, 3);
  EXPECT_EQ(run("verify --set nope=1"), 2 << 8);
}
