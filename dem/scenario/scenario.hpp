#pragma once
// Scenario files (TOML, schema in docs/dem.md) and the runner behind
// `bionicwear simulate`: materials, contact model, walls (STL or
// primitives) with rigid motions, particle factories, sinks, plane sensors,
// periodic boundary, time step, output cadence, checkpoint/restart.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dem/core/system.hpp"
#include "util/output_dir.hpp"

namespace bionicwear::dem {

struct FactorySpec {
  std::string name;
  int material = 0;
  Vec3 box_min, box_max, velocity, body_force;
  double mass_rate = 0;   ///< kg/s (or 0)
  double count_rate = 0;  ///< 1/s (or 0)
  double start = 0, stop = 1e300;
  std::vector<double> radii, mass_fractions;
  int64_t every_steps = 1;  ///< insertion interval
};

struct SinkSpec {
  Vec3 box_min, box_max;
  bool delete_outside = true;
};

struct SensorSpec {
  std::string name;
  Vec3 point, normal;
};

struct Scenario {
  std::filesystem::path file;
  nlohmann::json resolved;  ///< the full configuration with defaults filled in
  MaterialTable materials;
  SimParams params;
  std::vector<Wall> walls;
  std::vector<ParticleInit> particles;
  std::vector<FactorySpec> factories;
  std::vector<SinkSpec> sinks;
  std::vector<SensorSpec> sensors;
  double duration = 0;
  double rayleigh_step = 0;
  uint64_t seed = 1;
  int64_t output_every = 0;  ///< steps between CSV rows
  int64_t vtk_every = 0;     ///< steps between VTK frames (0 = none)
  int64_t sink_every = 100;
  int threads = 0;
};

/// Parses and validates a scenario file.  Throws InputError naming the key
/// (e.g. "walls[1].motion.omega") on unknown keys and bad values.
Scenario load_scenario(const std::filesystem::path& file);

struct RunOptions {
  std::filesystem::path out_dir;
  double checkpoint_every = 0;  ///< simulated seconds, 0 = none
  std::filesystem::path restart_dir;
  std::optional<double> stop_at;  ///< stop (as if killed) after this simulated time; none = run to the end
  bool progress = true;
  /// When set, out_dir is claimed by these rules (OutputDir) once every
  /// input (scenario, options, checkpoint) has been checked, and held
  /// locked for the run.
  std::optional<OutputClaim> claim;
};

/// FNV-1a 64 (hex) of the resolved scenario: what a checkpoint and an
/// output folder are tied to.
std::string scenario_hash(const Scenario& sc);

/// Runs a scenario and writes summary.json, timeseries.csv, zones.csv,
/// VTK frames and .pvd collections under out_dir.  Returns the summary.
nlohmann::json run_scenario(const Scenario& sc, const RunOptions& opt);

}  // namespace bionicwear::dem
