#pragma once
// The one DEM runner behind every driver (simulate's scenario files, the
// chute case, the drum bench, the verification cases): it builds the System
// from materials, contact pairs, walls and parameters, owns the particle
// factories, the sinks and the plane sensors, and runs the chunked time
// loop: a driver says how many steps the next chunk has and hooks in after
// each one (outputs, steady-state tests, wear windows, checkpoints).
//
// Each chunk, in this order: the factories fed at chunk start, the chunk's
// steps, the factories fed on their step cadence, the sinks, the driver's
// after-chunk hook, the progress callback.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "dem/core/system.hpp"
#include "dem/engine/factory.hpp"

namespace bionicwear::dem {

/// A plane sensor counting the mass that crosses it along `normal`.
struct PlaneSensor {
  std::string name;
  Vec3 point, normal;
};

/// What a System is built from, in the order it is built: materials (with
/// their contact pairs) and parameters, the seed of System::rng() (none:
/// its default), walls, room for `reserve` particles, particles, sensors.
struct SystemSetup {
  MaterialTable materials;
  SimParams params;
  std::optional<uint64_t> seed;
  std::vector<Wall> walls;
  size_t reserve = 0;
  std::vector<ParticleInit> particles;
  std::vector<PlaneSensor> sensors;
};

/// One rule of the runner's sinks: particles that meet any rule are removed.
struct SinkRule {
  enum class Kind {
    inside_box,    ///< lo <= x <= hi on every axis
    outside_box,   ///< not inside [lo, hi]
    beyond_plane,  ///< dot(x - point, normal) > offset
    below,         ///< x.z < height
  };
  Kind kind = Kind::outside_box;
  Vec3 lo, hi;
  Vec3 point, normal;
  double offset = 0;
  double height = 0;
  bool removes(const Vec3& x) const;
};

/// When a factory feeds.
struct FeedSchedule {
  enum class When {
    /// Before every chunk, up to the chunk's end time (Budget::catch_up).
    chunk_start,
    /// After a chunk that ends on a multiple of `every_steps` with the time
    /// in [start_s, stop_s), for an interval of every_steps x dt; also before
    /// the first step of a run from step 0 when start_s <= 0 < stop_s.
    cadence,
  };
  When when = When::cadence;
  int64_t every_steps = 1;
  double start_s = 0, stop_s = 1e300;
};

/// Counts of one run of the loop (this process: a restart starts them at 0).
struct RunCounters {
  int64_t chunks = 0;
  int64_t steps = 0;
  double particle_steps = 0;   ///< sum over chunks of particles x steps
  size_t max_particles = 0;    ///< after any chunk
  int64_t removed = 0;         ///< by the sinks
  int64_t feed_shortfalls = 0; ///< catch-up calls that could not place what they owed
};

class Runner;

/// A driver's part of the loop.
struct LoopHooks {
  /// Steps of the next chunk; <= 0 ends the loop.
  std::function<int64_t(const System&)> next_chunk;
  /// After each chunk's factories and sinks.
  std::function<void(Runner&)> after_chunk;
  /// Last in each chunk.
  std::function<void(const Runner&)> progress;
};

class Runner {
 public:
  explicit Runner(SystemSetup setup);
  Runner(const Runner&) = delete;
  Runner& operator=(const Runner&) = delete;

  System& system() { return sys_; }
  const System& system() const { return sys_; }

  /// Returns the factory's index.
  size_t add_factory(FactorySetup setup, FeedSchedule schedule);
  ParticleFactory& factory(size_t k) { return factories_[k].factory; }
  const ParticleFactory& factory(size_t k) const { return factories_[k].factory; }
  size_t factory_count() const { return factories_.size(); }

  /// Sinks are applied after chunks that end on a multiple of every_steps.
  void set_sinks(std::vector<SinkRule> rules, int64_t every_steps);

  const RunCounters& counters() const { return counters_; }

  /// Runs chunks until hooks.next_chunk says stop.
  void run(const LoopHooks& hooks);

 private:
  struct Fed {
    ParticleFactory factory;
    FeedSchedule schedule;
  };
  void feed_before(int64_t steps);
  void feed_after();
  void apply_sinks();

  System sys_;
  std::vector<Fed> factories_;
  std::vector<SinkRule> sinks_;
  int64_t sink_every_ = 1;
  RunCounters counters_;
};

/// Fixed chunks of `steps` until `total` steps are done (the last one
/// shorter): a next_chunk for LoopHooks.
std::function<int64_t(const System&)> fixed_chunks(int64_t steps, int64_t total);

/// Sum of a per-triangle field.
double sum_of(const std::vector<double>& v);

}  // namespace bionicwear::dem
