#pragma once
// The speed benchmark: an iron-ore rotating drum (see docs/benchmarks.md).
#include <cstdint>
#include <string>

namespace bionicwear::dem {

struct BenchOptions {
  int particles = 20000;
  int64_t steps = 5000;         ///< timed block
  int64_t settle_steps = 10000; ///< before the drum starts rotating
  int threads = 0;              ///< 0 = OpenMP default
  uint64_t seed = 1;
  bool progress = false;
};

struct BenchResult {
  int particles = 0;
  int64_t steps = 0;
  int threads = 0;
  double seconds = 0;      ///< wall-clock time of the timed block
  double cpu_seconds = 0;  ///< CPU time (all threads) of the timed block
  double particle_steps_per_s = 0;
  double neighbors_per_particle = 0;  ///< half-list pairs within r_i + r_j + skin, per particle
  double contacts_per_particle = 0;   ///< particle-particle contacts x 2 / N
  double wall_contacts_per_particle = 0;
  double bytes_per_particle = 0;
  double setup_seconds = 0;
  int64_t rebuilds = 0;        ///< pair-list rebuilds in the timed block
  int64_t wall_refreshes = 0;  ///< wall-candidate refreshes in the timed block
  double wear_m3 = 0;
};

BenchResult run_drum_bench(const BenchOptions& o);

}  // namespace bionicwear::dem
