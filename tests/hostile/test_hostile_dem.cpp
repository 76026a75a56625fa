// Hostile input and faults for `simulate` (scenario keys, options, output
// folders, checkpoints), `bench`, `analytic` and `verify` (issue 23): each
// bad input exits 2 naming the key, the value and the rule, and writes
// nothing; a damaged or foreign checkpoint is refused, never crashes, and
// leaves the folder's previous results as they were.
#include <sys/stat.h>

#include <cstring>
#include <functional>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <zlib.h>

#include "hostile.hpp"
#include "tests/common/tiny_scenario.hpp"

namespace {

namespace fs = std::filesystem;

// A tiny scenario (tests/dem/test_scenario.cpp's, 0.03 s, ~150 particles,
// well under a second).
const char* const kTiny = bionicwear::testdata::kTinyScenario;

/// kTiny with `from` replaced by `to` (which must occur exactly once).
std::string tiny(const std::string& from = "", const std::string& to = "") {
  std::string s = kTiny;
  if (from.empty()) return s;
  const auto at = s.find(from);
  if (at == std::string::npos || s.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "tiny(): '" << from << "' not found once";
    return s;
  }
  return s.replace(at, from.size(), to);
}

/// kTiny with two replacements.
std::string tiny2(const std::string& a, const std::string& b, const std::string& c, const std::string& d) {
  std::string s = tiny(a, b);
  const auto at = s.find(c);
  if (at == std::string::npos) {
    ADD_FAILURE() << "tiny2(): '" << c << "' not found";
    return s;
  }
  return s.replace(at, c.size(), d);
}

/// A case that simulates the scenario `text` into a new folder `out`.
hostile::Case sim(const std::string& name, const std::string& text, std::vector<std::string> needles,
                  const std::string& extra = "", int code = 2) {
  return hostile::Case{name, {{"s.toml", text}}, "simulate s.toml -o out -q " + extra, code, std::move(needles)};
}
hostile::Case cli(const std::string& name, const std::string& args, std::vector<std::string> needles) {
  return hostile::Case{name, {}, args, 2, std::move(needles)};
}

const std::string kSim = "[simulation]\nduration = 0.03\ndt_rayleigh_fraction = 0.5\nseed = 3\n";
std::string simulation(const std::string& lines) { return tiny(kSim, "[simulation]\nduration = 0.03\n" + lines); }

std::vector<hostile::Case> cases() {
  std::vector<hostile::Case> c;
  // --- scenario keys: silently accepted nonsense -------------------------
  c.push_back(sim("skin_negative", simulation("skin = -1\n"), {"simulation.skin", "-1", "must be > 0"}));
  c.push_back(sim("skin_huge", simulation("skin = 5.0\n"), {"simulation.skin", "5", "10 x the largest radius"}));
  c.push_back(sim("wall_skin_zero", simulation("wall_skin = 0.0\n"), {"simulation.wall_skin", "0", "must be > 0"}));
  c.push_back(sim("threads_negative", simulation("threads = -1\n"), {"simulation.threads", "-1", "[0, 256]"}));
  c.push_back(sim("threads_huge", simulation("threads = 10000\n"), {"simulation.threads", "10000", "[0, 256]"}));
  c.push_back(sim("seed_negative", simulation("seed = -1\n"), {"simulation.seed", "-1", ">= 0"}));
  c.push_back(sim("max_speed_negative", simulation("max_speed = -1.0\n"), {"simulation.max_speed", "-1", "> 0"}));
  c.push_back(sim("overlap_fraction_2", simulation("max_overlap_fraction = 2.0\n"),
                  {"simulation.max_overlap_fraction", "2", "(0, 1]"}));
  c.push_back(sim("merge_angle_200", simulation("merge_angle_deg = 200.0\n"), {"simulation.merge_angle_deg", "200", "[0, 90]"}));
  c.push_back(sim("factory_stops_before_start", tiny("stop = 0.01\n", "start = 0.01\nstop = 0.005\n"),
                  {"factories[0].stop", "0.005", "stops before it starts"}));
  c.push_back(sim("factory_starts_after_end", tiny("stop = 0.01\n", "start = 0.5\nstop = 1.0\n"),
                  {"factories[0].start", "0.5", "never insert"}));
  c.push_back(sim("count_rate_undeliverable", tiny("count_rate = 20000.0", "count_rate = 2e7"),
                  {"factories[0].count_rate", "20000000", "cannot deliver"}));
  c.push_back(sim("count_rate_below_one", tiny("count_rate = 20000.0", "count_rate = 10.0"),
                  {"factories[0].count_rate", "10", "less than one particle"}));
  c.push_back(sim("mass_rate_zero", tiny("count_rate = 20000.0", "mass_rate = 0.0"), {"factories[0].mass_rate", "0", "> 0"}));
  c.push_back(sim("factory_interval_negative", tiny("interval = 0.002", "interval = -0.002"),
                  {"factories[0].interval", "-0.002", ">= 0"}));
  c.push_back(sim("plane_u_parallel_v", tiny("v = [0.0, 0.08, 0.0]", "v = [0.16, 0.0, 0.0]"),
                  {"walls[0].plane.v", "0.16", "parallel to u"}));
  c.push_back(sim("plane_u_zero", tiny("u = [0.08, 0.0, 0.0]", "u = [0.0, 0.0, 0.0]"), {"walls[0].plane.u", "non-zero"}));
  {
    const std::string plane = "plane = { origin = [-0.04, -0.04, 0.0], u = [0.08, 0.0, 0.0], v = [0.0, 0.08, 0.0] }";
    c.push_back(sim("plane_mesh_too_fine", tiny("mesh_size = 0.005", "mesh_size = 1e-7"),
                    {"walls[0].mesh_size", "1e-07", "4e7 triangles"}));
    c.push_back(sim("cylinder_segments_wrap",
                    tiny(plane, "cylinder = { base = [0.0, 0.0, -0.05], axis = [0.0, 0.0, 1.0], radius = 0.05, "
                                "length = 0.1, segments = 4294967299 }"),
                    {"walls[0].cylinder.segments", "4294967299", "[3, 1e6]"}));
    c.push_back(sim("box_inverted", tiny(plane, "box = { min = [0.05, -0.05, -0.05], max = [-0.05, 0.05, 0.05] }"),
                    {"walls[0].box.max", "must exceed box.min"}));
  }
  c.push_back(sim("unknown_key", simulation("dt_rayleigh_fraction = 0.5\nfoo = 1\n"), {"simulation.foo", "unknown key"}));
  // --- no empty success, bounds before work ------------------------------
  c.push_back(sim("dt_1e-300", simulation("dt = 1e-300\n"), {"simulation.dt", "1e-300", "above the limit of 1e+09 steps"}));
  c.push_back(sim("radius_1e9", tiny("radii = [0.002, 0.003]", "radii = [1e9]"),
                  {"simulation.dt_rayleigh_fraction", "factories[0].radii = 1000000000", "0 steps"}));
  // decidable only by running (the factory's one insertion at t = 0 owes
  // 0.8 particles, its next one falls after its stop): exit 4, not an
  // empty success
  c.push_back(sim("factory_delivers_nothing",
                  tiny2("count_rate = 20000.0", "count_rate = 80.0", "interval = 0.002\nstop = 0.01",
                        "interval = 0.01\nstop = 0.005"),
                  {"no factory placed a particle"}, "", 4));
  c.push_back(sim("duration_above_step_limit", tiny("duration = 0.03", "duration = 1e5"),
                  {"simulation.dt_rayleigh_fraction", "steps", "above the limit of 1e+09"}));
  c.push_back(sim("particles_above_limit", tiny2("duration = 0.03", "duration = 1000.0", "stop = 0.01\n", "stop = 1000.0\n"),
                  {"factories[0].count_rate", "particles", "limit of 1e+07"}));
  c.push_back(sim("output_rows_above_limit", tiny2("every = 0.005", "every = 1e-9", "duration = 0.03", "duration = 1000.0"),
                  {"output.every", "1e-09", "rows"}));
  c.push_back(sim("vtk_frames_above_limit", tiny2("vtk_every = 0.01", "vtk_every = 1e-9", "duration = 0.03", "duration = 10.0"),
                  {"output.vtk_every", "1e-09", "VTK frames"}));
  // --- messages that blamed the wrong thing --------------------------------
  c.push_back(sim("dt_fraction_zero", tiny("dt_rayleigh_fraction = 0.5", "dt_rayleigh_fraction = 0.0"),
                  {"simulation.dt_rayleigh_fraction = 0", "> 0"}));
  c.push_back(sim("dt_fraction_above_stable", tiny("dt_rayleigh_fraction = 0.5", "dt_rayleigh_fraction = 2.5"),
                  {"simulation.dt_rayleigh_fraction = 2.5", "stable limit"}));
  c.push_back(sim("dt_subnormal", simulation("dt = 1e-320\n"), {"simulation.dt", "subnormal"}));
  c.push_back(sim("radius_subnormal", tiny("radii = [0.002, 0.003]", "radii = [0.002, 1e-320]"),
                  {"factories[0].radii", "subnormal"}));
  c.push_back(hostile::Case{"scenario_is_a_folder", {{"sdir/x.txt", "x"}}, "simulate sdir -o out", 2,
                            {"scenario = sdir", "is a folder"}});
  c.push_back(cli("scenario_missing", "simulate nope.toml -o out", {"scenario = nope.toml", "no such file"}));
  {
    std::string t = tiny("plane = { origin = [-0.04, -0.04, 0.0], u = [0.08, 0.0, 0.0], v = [0.0, 0.08, 0.0] }",
                         "stl = \"floor\"");
    c.push_back(hostile::Case{"stl_is_a_folder", {{"s.toml", t}, {"floor/x.txt", "x"}}, "simulate s.toml -o out", 2,
                              {"walls[0].stl", "is a folder"}});
    c.push_back(hostile::Case{"stl_missing", {{"s.toml", t}}, "simulate s.toml -o out", 2, {"walls[0].stl", "no such file"}});
  }
  // --- simulate options and output folders --------------------------------
  c.push_back(sim("stop_at_negative", kTiny, {"--stop-at", "-1", "> 0"}, "--stop-at -1"));
  c.push_back(sim("stop_at_nan", kTiny, {"--stop-at", "nan", "finite"}, "--stop-at nan"));
  c.push_back(sim("stop_at_below_dt", kTiny, {"--stop-at", "1e-12", "one step"}, "--stop-at 1e-12"));
  c.push_back(sim("checkpoint_every_nan", kTiny, {"--checkpoint-every", "nan", "finite"}, "--checkpoint-every nan"));
  c.push_back(sim("checkpoint_every_inf", kTiny, {"--checkpoint-every", "inf", "finite"}, "--checkpoint-every inf"));
  c.push_back(sim("checkpoint_every_negative", kTiny, {"--checkpoint-every", "-1"}, "--checkpoint-every -1"));
  c.push_back(sim("checkpoint_every_below_dt", kTiny, {"--checkpoint-every", "1e-12", "one step"}, "--checkpoint-every 1e-12"));
  c.push_back(hostile::Case{"output_missing", {{"s.toml", kTiny}}, "simulate s.toml -q", 2, {"-o", "required"}});
  c.push_back(hostile::Case{"output_is_a_file", {{"s.toml", kTiny}, {"out", "a file"}}, "simulate s.toml -o out -q", 2,
                            {"-o = out", "not a folder"}});
  c.push_back(hostile::Case{"output_holds_foreign_files",
                            {{"s.toml", kTiny}, {"out/.bionicwear.lock", ""}, {"out/old.vtp", "old"}},
                            "simulate s.toml -o out -q", 2, {"-o = out", "--force"}});
  c.push_back(hostile::Case{"output_holds_another_scenario",
                            {{"s.toml", kTiny}, {"out/.bionicwear.lock", ""}, {"out/.bionicwear.owner", "simulate other 0123\n"},
                             {"out/vtk/particles_000000.vtp", "old"}},
                            "simulate s.toml -o out -q", 2, {"-o = out", "simulate other 0123"}});
  c.push_back(hostile::Case{"restart_without_checkpoint", {{"s.toml", kTiny}, {"r/.bionicwear.lock", ""}},
                            "simulate s.toml --restart r -q", 2, {"--restart", "no checkpoint.bin"}});
  c.push_back(hostile::Case{"restart_checkpoint_is_a_folder",
                            {{"s.toml", kTiny}, {"r/.bionicwear.lock", ""}, {"r/checkpoint.bin/x", "x"}},
                            "simulate s.toml --restart r -q", 2, {"--restart", "not a regular file"}});
  c.push_back(hostile::Case{"restart_force_same_folder", {{"s.toml", kTiny}, {"r/.bionicwear.lock", ""}},
                            "simulate s.toml --restart r --force -q", 2, {"--force", "--restart"}});
  c.push_back(hostile::Case{"restart_garbage_checkpoint",
                            {{"s.toml", kTiny}, {"r/.bionicwear.lock", ""}, {"r/checkpoint.bin", std::string(64, 'x')}},
                            "simulate s.toml --restart r -q", 2, {"--restart", "bad magic"}});
  // --- bench ---------------------------------------------------------------
  c.push_back(cli("bench_threads_negative", "bench --threads -3", {"--threads", "-3", "[0, 256]"}));
  c.push_back(cli("bench_threads_huge", "bench --threads 10000", {"--threads", "10000", "[0, 256]"}));
  c.push_back(cli("bench_particles_zero", "bench --particles 0", {"--particles", "0", "> 0"}));
  c.push_back(cli("bench_particles_too_many", "bench --particles 1000000", {"--particles", "1000000", "drum holds"}));
  c.push_back(cli("bench_steps_zero", "bench --steps 0", {"--steps", "0"}));
  c.push_back(cli("bench_steps_huge", "bench --steps 1000000000000", {"--steps", "1000000000000"}));
  c.push_back(cli("bench_settle_negative", "bench --settle-steps -1", {"--settle-steps", "-1"}));
  // --- analytic ------------------------------------------------------------
  c.push_back(cli("analytic_v0_overflow", "analytic roberts-chute v0=1e200", {"v0", "1e+200", "overflows"}));
  c.push_back(cli("analytic_mu_e_overflow", "analytic roberts-chute mu_e=1000", {"mu_e", "1000", "overflows"}));
  c.push_back(cli("analytic_subnormal", "analytic roberts-chute R1=1e-320", {"R1", "1e-320", "subnormal"}));
  c.push_back(cli("analytic_out_of_range", "analytic roberts-chute R1=1e400", {"R1", "1e400", "range of a double"}));
  c.push_back(cli("analytic_nan", "analytic roberts-chute R1=nan", {"R1", "nan", "not a finite number"}));
  c.push_back(cli("analytic_not_a_number", "analytic roberts-chute R1=abc", {"R1", "abc", "not a finite number"}));
  c.push_back(cli("analytic_unknown_model", "analytic nope", {"model", "nope", "unknown model"}));
  c.push_back(cli("analytic_curved_v0_overflow", "analytic curved-chute-wear v0=1e300 theta_m_deg=40 kappa1=1e-3",
                  {"v0", "overflows"}));
  // --- verify --------------------------------------------------------------
  c.push_back(cli("verify_dt_tiny", "verify --case impact --set dt_s=1e-300", {"dt_s", "1e-300", "limit of 1e+08 steps"}));
  c.push_back(cli("verify_dt_tiny_pin", "verify --case pin-on-disk --set dt_s=1e-12", {"dt_s", "1e-12", "limit"}));
  c.push_back(cli("verify_radius_subnormal", "verify --case impact --set radius_m=1e-320", {"radius_m", "subnormal"}));
  c.push_back(cli("verify_unknown_key", "verify --set nope=1", {"nope", "unknown --set key"}));
  c.push_back(cli("verify_poisson", "verify --case hertz-rebound --set poisson=0.7", {"poisson", "0.7", "(-1, 0.5)"}));
  return c;
}

class HostileDem : public ::testing::TestWithParam<hostile::Case> {};
TEST_P(HostileDem, RefusedNamingTheCulpritAndWritesNothing) { hostile::check(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Table, HostileDem, ::testing::ValuesIn(cases()), hostile::case_name);

TEST(HostileDemTable, HasAtLeastFortyCases) { EXPECT_GE(cases().size(), 40u); }

// --- FIFOs: never read from or written onto -------------------------------
TEST(HostileDemFifo, ScenarioAndOutputFifosAreRefused) {
  const fs::path dir = hostile::scratch("fifo");
  std::ofstream(dir / "s.toml") << kTiny;
  ASSERT_EQ(::mkfifo((dir / "pipe").c_str(), 0644), 0);
  const auto before = hostile::snapshot(dir);
  {
    const hostile::Run r = hostile::run_in(dir, "simulate pipe -o out -q", 20);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("scenario = pipe"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  }
  {
    const hostile::Run r = hostile::run_in(dir, "simulate s.toml -o pipe -q", 20);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("-o = pipe"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
  }
  EXPECT_EQ(hostile::snapshot(dir), before);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "pipe").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  fs::remove_all(dir);
}

// --- checkpoints -----------------------------------------------------------
uint32_t crc(const std::string& s, size_t from, size_t n) {
  return static_cast<uint32_t>(crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(s.data() + from), n));
}
/// Rewrites both CRCs of a checkpoint (header layout: dem/scenario/run.cpp).
void reseal(std::string& ck) {
  const uint32_t p = crc(ck, 40, ck.size() - 40);
  std::memcpy(ck.data() + 32, &p, 4);
  const uint32_t h = crc(ck, 0, 36);
  std::memcpy(ck.data() + 36, &h, 4);
}

class HostileDemCheckpoint : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = new fs::path(hostile::scratch("ckbase"));
    std::ofstream(*base_ / "s.toml") << kTiny;
    const hostile::Run r =
        hostile::run_in(*base_, "simulate s.toml -o part --checkpoint-every 0.006 --stop-at 0.013 -q", 60);
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_TRUE(fs::exists(*base_ / "part" / "checkpoint.bin"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*base_);
    delete base_;
  }
  /// A copy of the stopped run with its checkpoint replaced by edit(bytes),
  /// the scenario by `scenario`; restarts it and checks exit 2, the
  /// message and that the folder is as it was.
  static void refused(const std::string& name, const std::function<void(std::string&)>& edit,
                      const std::vector<std::string>& needles, const std::string& scenario = kTiny) {
    SCOPED_TRACE(name);
    const fs::path dir = hostile::scratch(name);
    fs::copy(*base_ / "part", dir / "part", fs::copy_options::recursive);
    std::ofstream(dir / "s.toml") << scenario;
    std::string ck = hostile::read_file(dir / "part" / "checkpoint.bin");
    edit(ck);
    std::ofstream(dir / "part" / "checkpoint.bin", std::ios::binary | std::ios::trunc) << ck;
    const auto before = hostile::snapshot(dir);
    const hostile::Run r = hostile::run_in(dir, "simulate s.toml --restart part -q", 60);
    EXPECT_EQ(r.code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("--restart = part/checkpoint.bin"), std::string::npos) << r.err;
    for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "lacks \"" << n << "\": " << r.err;
    EXPECT_EQ(hostile::snapshot(dir), before) << "the refused restart changed the folder";
    fs::remove_all(dir);
  }
  static fs::path* base_;
};
fs::path* HostileDemCheckpoint::base_ = nullptr;

TEST_F(HostileDemCheckpoint, IntactCheckpointRestarts) {
  const fs::path dir = hostile::scratch("ckok");
  fs::copy(*base_ / "part", dir / "part", fs::copy_options::recursive);
  std::ofstream(dir / "s.toml") << kTiny;
  const hostile::Run r = hostile::run_in(dir, "simulate s.toml --restart part -q", 60);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "part" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "part" / "checkpoint.bin"));
  fs::remove_all(dir);
}

TEST_F(HostileDemCheckpoint, FlippedBitInTheHeader) {
  refused("ck_magic", [](std::string& c) { c[0] ^= 0x01; }, {"bad magic"});
  refused("ck_hash_bit", [](std::string& c) { c[17] ^= 0x10; }, {"corrupt checkpoint header", "CRC-32"});
  refused("ck_size_bit", [](std::string& c) { c[25] ^= 0x02; }, {"corrupt checkpoint header"});
  refused("ck_crc_bit", [](std::string& c) { c[33] ^= 0x80; }, {"corrupt checkpoint header"});
}

TEST_F(HostileDemCheckpoint, FlippedBitInThePayload) {
  refused("ck_payload_first", [](std::string& c) { c[40] ^= 0x01; }, {"corrupt checkpoint payload", "CRC-32"});
  refused("ck_payload_middle", [](std::string& c) { c[c.size() / 2] ^= 0x20; }, {"corrupt checkpoint payload"});
  refused("ck_payload_last", [](std::string& c) { c.back() ^= 0x04; }, {"corrupt checkpoint payload"});
}

TEST_F(HostileDemCheckpoint, TruncatedCheckpoint) {
  refused("ck_half", [](std::string& c) { c.resize(c.size() / 2); }, {"truncated checkpoint"});
  refused("ck_short", [](std::string& c) { c.resize(10); }, {"truncated checkpoint", "header"});
  refused("ck_empty", [](std::string& c) { c.clear(); }, {"truncated checkpoint"});
  refused("ck_trailing", [](std::string& c) { c += "junk"; }, {"corrupt checkpoint"});
}

TEST_F(HostileDemCheckpoint, OtherFormatVersion) {
  refused("ck_version", [](std::string& c) {
    const uint32_t v = 99;
    std::memcpy(c.data() + 8, &v, 4);
    reseal(c);
  }, {"format version 99"});
}

TEST_F(HostileDemCheckpoint, CountsAreBoundedBeforeAllocating) {
  // a sealed (CRC-valid) checkpoint whose first count (time-series rows,
  // after the 8-byte state magic) claims 2^60 entries
  refused("ck_huge_count", [](std::string& c) {
    const uint64_t n = uint64_t(1) << 60;
    std::memcpy(c.data() + 48, &n, 8);
    reseal(c);
  }, {"corrupt row count"});
  // a sealed checkpoint whose state magic is wrong
  refused("ck_state_magic", [](std::string& c) {
    c[40] ^= 0x01;
    reseal(c);
  }, {"not a bionicwear simulate checkpoint"});
}

TEST_F(HostileDemCheckpoint, ChangedScenarioIsRefused) {
  refused("ck_friction", [](std::string&) {}, {"scenario changed since the checkpoint"},
          tiny("friction = 0.46", "friction = 0.9"));
  refused("ck_duration", [](std::string&) {}, {"scenario changed since the checkpoint"},
          tiny("duration = 0.03", "duration = 0.02"));
}

// --- output folders: one run each -------------------------------------------
TEST(HostileDemOutput, RerunRefusedThenForceClearsThePreviousFrames) {
  const fs::path dir = hostile::scratch("rerun");
  std::ofstream(dir / "s.toml") << kTiny;
  ASSERT_EQ(hostile::run_in(dir, "simulate s.toml -o out -q").code, 0);
  std::ofstream(dir / "out" / "vtk" / "particles_999999.vtp") << "a frame of an earlier run";
  const auto before = hostile::snapshot(dir);
  const hostile::Run again = hostile::run_in(dir, "simulate s.toml -o out -q");
  EXPECT_EQ(again.code, 2) << again.err;
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(hostile::snapshot(dir), before);
  const hostile::Run forced = hostile::run_in(dir, "simulate s.toml -o out -q --force");
  EXPECT_EQ(forced.code, 0) << forced.err;
  EXPECT_FALSE(fs::exists(dir / "out" / "vtk" / "particles_999999.vtp"));
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  EXPECT_EQ(hostile::read_file(dir / "out" / ".bionicwear.owner").rfind("simulate s ", 0), 0u);
  fs::remove_all(dir);
}

}  // namespace
