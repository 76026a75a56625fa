// Golden results: short runs of every DEM path (verify's cases, the drum
// bench, chute cases cold and warm-started, S3 and S4, a scenario file)
// compared bit for bit with the values this model gives.  A change that
// moves any of them changes the physics or the order of floating-point
// operations: it must say so, rerun the studies it invalidates and update
// the values here (run with BIONICWEAR_GOLDEN_PRINT=1 to print them).
#include <bit>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "../common/tiny_scenario.hpp"
#include "dem/cases/bench.hpp"
#include "dem/cases/verify.hpp"
#include "dem/scenario/scenario.hpp"
#include "design/design.hpp"
#include "studies/chute_case.hpp"

namespace fs = std::filesystem;
using namespace bionicwear;

namespace {

const fs::path kStudies = fs::path(BIONICWEAR_SOURCE_DIR) / "studies";

// The values of this model (BIONICWEAR_GOLDEN_PRINT=1 prints them in this form).
const std::map<std::string, double> kGoldenValues = {
    {"pin_on_disk.wear_per_revolution_m3", 0x1.3cb7a1e6b12b6p-38},  // 4.5008237373928897e-12
    {"pin_on_disk.normal_force_n", 0x1.401a1f46a6823p+2},  // 5.0015943708367869
    {"impact.cutting_energy_j", 0x1.7df9c4e3a46bcp-13},  // 0.00018214018847522394
    {"impact.deformation_energy_j", 0x1.ed352680f92acp-13},  // 0.0002351797193390811
    {"impact.mean_tangential_force_n", 0x1.e358b6ac4f112p+3},  // 15.104579292813046
    {"rebound.restitution_measured", 0x1.9947b62ca0963p-2},  // 0.39968762061484692
    {"rebound.peak_overlap_m", 0x1.9ca30c394ecp-19},  // 3.0743845199888119e-06
    {"threads1.drum.contacts_per_particle", 0x1.600d1b71758e2p-2},  // 0.34379999999999999
    {"threads1.drum.neighbors_per_particle", 0x1.889374bc6a7fp+1},  // 3.0670000000000002
    {"threads1.drum.wall_contacts_per_particle", 0x1.7f2e48e8a71dep-4},  // 0.093549999999999994
    {"threads1.drum.wear_m3", 0x1.02549efc7510cp-43},  // 1.1472181024543228e-13
    {"threads2.drum.contacts_per_particle", 0x1.600d1b71758e2p-2},  // 0.34379999999999999
    {"threads2.drum.neighbors_per_particle", 0x1.889374bc6a7fp+1},  // 3.0670000000000002
    {"threads2.drum.wall_contacts_per_particle", 0x1.7f2e48e8a71dep-4},  // 0.093549999999999994
    {"threads2.drum.wear_m3", 0x1.02549efc7510cp-43},  // 1.1472181024543228e-13
    {"loading_smooth.toml.s3.cold.archard_m3", 0x1.9f2bd419f5429p-42},  // 3.6874610490445062e-13
    {"loading_smooth.toml.s3.cold.max_depth_rate_m_s", 0x1.e5f97802f018p-29},  // 3.535929772477524e-09
    {"loading_smooth.toml.s3.cold.holdup_kg", 0x1.ac37bcd62aad3p-3},  // 0.20909068611702838
    {"loading_smooth.toml.s3.warm.archard_m3", 0x1.e7f731d297c33p-44},  // 1.0835012975340384e-13
    {"abrasive_g2.toml.s3.cold.archard_m3", 0x1.6ed1311c4688p-42},  // 3.2579908159392797e-13
    {"abrasive_g2.toml.s3.cold.max_depth_rate_m_s", 0x1.e832d4b96a4f1p-29},  // 3.552112018332209e-09
    {"abrasive_g2.toml.s3.cold.holdup_kg", 0x1.ac37bcd62aad2p-3},  // 0.20909068611702836
    {"abrasive_g2.toml.s3.warm.archard_m3", 0x1.7aeea3a5c971ap-44},  // 8.4139847214955904e-14
    {"s4.impact_mass_kg", 0x1.43bab502a3184p-25},  // 3.7687053496251238e-08
    {"s4.cutting_j", 0x1.e9751abb825e1p-2},  // 0.47798578042474388
    {"scenario.particles_final", 0x1.24p+7},  // 146
};
const std::map<std::string, std::uint64_t> kGoldenHashes = {
    {"loading_smooth.toml.s3.cold.state", 0x9cd0d6fa0caad154ull},
    {"loading_smooth.toml.s3.cold.wear", 0xd1fc5e8352a707c7ull},
    {"loading_smooth.toml.s3.warm.state", 0x15169051459475adull},
    {"abrasive_g2.toml.s3.cold.state", 0xb793aeab023911ecull},
    {"abrasive_g2.toml.s3.cold.wear", 0x358e2956ab32b616ull},
    {"abrasive_g2.toml.s3.warm.state", 0xa95d8b10a0fc12b3ull},
    {"s4.state", 0x6d1fe9cb178d32d0ull},
    {"s4.wear", 0x9e914c9dab807b5cull},
    {"scenario.timeseries", 0x948f6940a1fa8395ull},
};

bool printing() { return std::getenv("BIONICWEAR_GOLDEN_PRINT") != nullptr; }

/// FNV-1a 64 over the bytes of a sequence of doubles.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(double v) {
    const auto u = std::bit_cast<std::uint64_t>(v);
    for (int b = 0; b < 8; ++b) {
      h ^= (u >> (8 * b)) & 0xffu;
      h *= 1099511628211ull;
    }
  }
  void add(const std::vector<double>& v) {
    for (double x : v) add(x);
  }
};

/// Compares a double bit for bit (or prints it in hex when capturing).
void expect_bits(const std::string& key, double got) {
  const char* what = key.c_str();
  if (printing()) {
    std::printf("GOLDEN {\"%s\", %a},  // %.17g\n", what, got, got);
    return;
  }
  ASSERT_TRUE(kGoldenValues.count(key)) << key;
  const double want = kGoldenValues.at(key);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(got), std::bit_cast<std::uint64_t>(want))
      << what << ": got " << std::hexfloat << got << " want " << want << std::defaultfloat << " (" << got << " vs "
      << want << ")";
}
void expect_hash(const std::string& key, std::uint64_t got) {
  const char* what = key.c_str();
  if (printing()) {
    std::printf("GOLDEN {\"%s\", 0x%016llxull},\n", what, static_cast<unsigned long long>(got));
    return;
  }
  ASSERT_TRUE(kGoldenHashes.count(key)) << key;
  const std::uint64_t want = kGoldenHashes.at(key);
  EXPECT_EQ(got, want) << what << std::hex << ": got 0x" << got << " want 0x" << want;
}

std::uint64_t state_hash(const studies::ChuteCaseResult& r) {
  Fnv f;
  for (const auto& p : r.final_particles) {
    for (int k = 0; k < 3; ++k) f.add(p.x[k]);
    for (int k = 0; k < 3; ++k) f.add(p.v[k]);
    for (int k = 0; k < 3; ++k) f.add(p.w[k]);
    f.add(p.r);
  }
  return f.h;
}
std::uint64_t wear_hash(const studies::ChuteCaseResult& r) {
  Fnv f;
  f.add(r.tri_wear_m3);
  f.add(r.tri_archard_m3);
  f.add(r.tri_cutting_j);
  f.add(r.tri_deformation_j);
  return f.h;
}

studies::FidelitySettings short_case(studies::ChuteScenario s, double period_m, double end_s) {
  studies::FidelitySettings f = studies::default_fidelity(s, studies::Fidelity::fast, period_m);
  f.sim_time_s = end_s;
  f.window_begin_s = end_s / 2;
  f.window_end_s = end_s;
  f.steady_auto = false;
  return f;
}

}  // namespace

TEST(Golden, VerifyCases) {
  const std::string tag;
  const auto pod = dem::run_pin_on_disk(dem::pin_on_disk_defaults());
  expect_bits(tag + "pin_on_disk.wear_per_revolution_m3", pod.wear_per_revolution_m3);
  expect_bits(tag + "pin_on_disk.normal_force_n", pod.normal_force_n);
  const auto imp = dem::run_impact(dem::impact_defaults());
  expect_bits(tag + "impact.cutting_energy_j", imp.cutting_energy_j);
  expect_bits(tag + "impact.deformation_energy_j", imp.deformation_energy_j);
  expect_bits(tag + "impact.mean_tangential_force_n", imp.mean_tangential_force_n);
  const auto reb = dem::run_hertz_rebound(dem::hertz_rebound_defaults());
  expect_bits(tag + "rebound.restitution_measured", reb.restitution_measured);
  expect_bits(tag + "rebound.peak_overlap_m", reb.peak_overlap_m);
}

TEST(Golden, DrumBenchOneAndTwoThreads) {
  for (int threads : {1, 2}) {
    dem::BenchOptions o;
    o.particles = 2000;
    o.settle_steps = 12000;
    o.steps = 1000;
    o.threads = threads;
    const dem::BenchResult r = dem::run_drum_bench(o);
    SCOPED_TRACE(threads);
    const std::string tag = "threads" + std::to_string(threads) + ".";
    expect_bits(tag + "drum.contacts_per_particle", r.contacts_per_particle);
    expect_bits(tag + "drum.neighbors_per_particle", r.neighbors_per_particle);
    expect_bits(tag + "drum.wall_contacts_per_particle", r.wall_contacts_per_particle);
    expect_bits(tag + "drum.wear_m3", r.wear_m3);
  }
}

TEST(Golden, S3CasesColdAndWarm) {
  const studies::OperatingPoint op = studies::s3_operating_point();
  for (const char* file : {"loading_smooth.toml", "abrasive_g2.toml"}) {
    SCOPED_TRACE(file);
    const std::string tag = std::string(file) + ".";
    const design::DesignParams p = design::load_design_params(kStudies / "designs" / file);
    const studies::FidelitySettings f = short_case(studies::ChuteScenario::s3_loading, 0.030, 0.08);
    const studies::ChuteCaseResult cold = studies::run_chute_case(p, op, f, 5);
    expect_bits(tag + "s3.cold.archard_m3", cold.archard_m3);
    expect_bits(tag + "s3.cold.max_depth_rate_m_s", cold.max_depth_rate_m_s);
    expect_bits(tag + "s3.cold.holdup_kg", cold.holdup_kg);
    expect_hash(tag + "s3.cold.state", state_hash(cold));
    expect_hash(tag + "s3.cold.wear", wear_hash(cold));
    // Continue on the same wall from where the cold run stopped.
    studies::FidelitySettings fw = f;
    fw.window_length_s = 0.01;
    studies::WarmStart warm;
    warm.wall = &cold.mesh;
    warm.particles = &cold.final_particles;
    warm.resettle_s = 0.01;
    const studies::ChuteCaseResult w = studies::run_chute_case(p, op, fw, 5, {}, {}, &warm);
    expect_bits(tag + "s3.warm.archard_m3", w.archard_m3);
    expect_hash(tag + "s3.warm.state", state_hash(w));
  }
}

TEST(Golden, S4Case) {
  const std::string tag;
  const studies::OperatingPoint op = studies::s4_operating_point();
  const design::DesignParams p = design::load_design_params(kStudies / "designs" / "impact_smooth.toml");
  const studies::FidelitySettings f = short_case(studies::ChuteScenario::s4_impact, 0.030, 0.06);
  const studies::ChuteCaseResult r = studies::run_chute_case(p, op, f, 2);
  expect_bits(tag + "s4.impact_mass_kg", r.impact_mass_kg);
  expect_bits(tag + "s4.cutting_j", r.cutting_j);
  expect_hash(tag + "s4.state", state_hash(r));
  expect_hash(tag + "s4.wear", wear_hash(r));
}

TEST(Golden, ScenarioFile) {
  const std::string tag;
  const fs::path d = fs::temp_directory_path() / ("bw_golden_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  std::ofstream(d / "s.toml") << testdata::kTinyScenario;
  const dem::Scenario sc = dem::load_scenario(d / "s.toml");
  dem::RunOptions o;
  o.out_dir = d / "out";
  o.progress = false;
  const nlohmann::json s = dem::run_scenario(sc, o);
  std::ifstream ts(d / "out" / "timeseries.csv");
  const std::string series((std::istreambuf_iterator<char>(ts)), {});
  Fnv f;
  for (char c : series) f.add(static_cast<double>(c));
  expect_hash(tag + "scenario.timeseries", f.h);
  expect_bits(tag + "scenario.particles_final", s["particles_final"].get<double>());
  fs::remove_all(d);
}
