// bionicwear bench: the rotating-drum DEM speed benchmark
// (docs/benchmarks.md).
#include <cstdio>
#include <memory>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dem/cases/bench.hpp"
#include "util/metadata.hpp"
#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_bench_command(CLI::App& app) {
  auto o = std::make_shared<dem::BenchOptions>();
  auto json = std::make_shared<bool>(false);
  auto* sub = app.add_subcommand("bench", "DEM speed benchmark: iron-ore rotating drum (particle-steps/s)");
  sub->add_option("--threads", o->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)");
  sub->add_option("--steps", o->steps, "timed steps (default 5000)");
  sub->add_option("--particles", o->particles, "number of spheres (default 20000)");
  sub->add_option("--settle-steps", o->settle_steps, "steps before the drum starts rotating (default 10000)");
  sub->add_option("--seed", o->seed, "insertion seed");
  sub->add_flag("--json", *json, "print one JSON object");
  sub->callback([o, json] {
    const dem::BenchResult r = dem::run_drum_bench(*o);
    nlohmann::json j = {{"particle_steps_per_s", r.particle_steps_per_s},
                        {"particles", r.particles},
                        {"steps", r.steps},
                        {"threads", r.threads},
                        {"seconds", r.seconds},
                        {"cpu_seconds", r.cpu_seconds},
                        {"particle_steps_per_cpu_s", r.particles * static_cast<double>(r.steps) / r.cpu_seconds},
                        {"neighbors_per_particle", r.neighbors_per_particle},
                        {"contacts_per_particle", r.contacts_per_particle},
                        {"wall_contacts_per_particle", r.wall_contacts_per_particle},
                        {"bytes_per_particle", r.bytes_per_particle},
                        {"rebuilds", r.rebuilds},
                        {"wall_refreshes", r.wall_refreshes},
                        {"setup_seconds", r.setup_seconds},
                        {"wear_m3", r.wear_m3},
                        {"metadata", run_metadata()}};
    if (*json) {
      std::printf("%s\n", j.dump().c_str());
      return;
    }
    fmt::print("rotating drum: {} particles, {} steps, {} thread(s)\n", r.particles, r.steps, r.threads);
    fmt::print("  particle_steps_per_s   {:.4g}\n", r.particle_steps_per_s);
    fmt::print("  timed block            {:.3f} s wall, {:.3f} s CPU (setup: fill + settle {:.1f} s)\n", r.seconds,
               r.cpu_seconds, r.setup_seconds);
    fmt::print("  per CPU second         {:.4g} particle-steps (wall rate x threads if the cores were free)\n",
               r.particles * static_cast<double>(r.steps) / r.cpu_seconds);
    fmt::print("  neighbours/particle    {:.2f} (half list, 0.8 mm skin)\n", r.neighbors_per_particle);
    fmt::print("  contacts/particle      {:.2f} particle-particle, {:.3f} wall\n", r.contacts_per_particle,
               r.wall_contacts_per_particle);
    fmt::print("  memory                 {:.0f} bytes/particle\n", r.bytes_per_particle);
    fmt::print("  list rebuilds          {} pair lists, {} wall-candidate refreshes\n", r.rebuilds, r.wall_refreshes);
  });
}

}  // namespace bionicwear::cli
