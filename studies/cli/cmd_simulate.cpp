// bionicwear simulate SCENARIO.toml -o DIR: runs a DEM scenario
// (schema: docs/dem.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "dem/scenario/scenario.hpp"
#include "util/error.hpp"
#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_simulate_command(CLI::App& app) {
  struct Opts {
    std::string scenario, out, restart;
    double checkpoint_every = 0;
    std::optional<double> stop_at;
    bool quiet = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  auto* sub = app.add_subcommand("simulate", "Run a DEM scenario (TOML, docs/dem.md) and write wear, forces, flow, VTK");
  sub->add_option("scenario", o->scenario, "scenario file (.toml)")->required();
  sub->add_option("-o,--output", o->out, "output folder (default: the --restart folder)");
  sub->add_option("--checkpoint-every", o->checkpoint_every, "write DIR/checkpoint.bin every this many simulated seconds");
  sub->add_option("--restart", o->restart, "continue the run whose checkpoint.bin is in this folder");
  sub->add_option("--stop-at", o->stop_at, "stop after this simulated time, leaving a checkpoint (as if killed)");
  sub->add_flag("-q,--quiet", o->quiet, "no progress line");
  sub->add_flag("--force", o->force, "clear an output folder that holds another run (or this one's finished results)");
  sub->callback([o] {
    if (o->out.empty() && o->restart.empty()) throw bad_value("-o", "(missing)", "an output folder is required");
    if (!(o->checkpoint_every >= 0) || !std::isfinite(o->checkpoint_every))
      throw bad_value("--checkpoint-every", o->checkpoint_every,
                      "must be a finite number >= 0 (simulated seconds; 0 = no checkpoints)");
    if (o->stop_at && !(std::isfinite(*o->stop_at) && *o->stop_at > 0))
      throw bad_value("--stop-at", *o->stop_at, "must be a finite simulated time > 0 (s)");
    const dem::Scenario sc = dem::load_scenario(o->scenario);
    dem::RunOptions ro;
    ro.out_dir = o->out.empty() ? o->restart : o->out;
    ro.restart_dir = o->restart;
    ro.checkpoint_every = o->checkpoint_every;
    ro.stop_at = o->stop_at;
    ro.progress = !o->quiet;
    if (o->force && !o->restart.empty()) {
      std::error_code ec;
      if (std::filesystem::equivalent(ro.out_dir, ro.restart_dir, ec))
        throw bad_value("--force", "true", "would clear the folder --restart continues from (rule: --force only "
                                           "with a new -o folder when restarting)");
    }
    // The output folder holds one run: this scenario (name and hash); a
    // restart resumes it, --force clears a folder that holds anything else.
    OutputClaim claim;
    claim.command = "simulate";
    claim.identity = sc.file.stem().string() + " " + dem::scenario_hash(sc);
    claim.force = o->force;
    claim.resume = !o->restart.empty();
    claim.option = o->out.empty() ? "--restart" : "-o";
    ro.claim = claim;
    const auto s = dem::run_scenario(sc, ro);
    if (s.contains("stopped_at_s")) {
      fmt::print("stopped at t = {} s; restart with --restart {}\n", s["stopped_at_s"].get<double>(), ro.out_dir.string());
      return;
    }
    fmt::print("simulated {:.4g} s in {:.1f} s ({:.3g} particle-steps/s), {} particles at the end\n",
               s["simulated_time_s"].get<double>(), s["run_time_s"].get<double>(), s["particle_steps_per_s"].get<double>(),
               s["particles_final"].get<size_t>());
    for (const auto& [zone, z] : s["zones"].items())
      fmt::print("  {:<24} archard {:.4e} m3   E_c {:.4e} J   E_d {:.4e} J   impact {:.4e} kg\n", zone,
                 z["archard_m3"].get<double>(), z["cutting_energy_J"].get<double>(), z["deformation_energy_J"].get<double>(),
                 z["impact_mass_kg"].get<double>());
    for (const auto& [name, t] : s["throughput"].items())
      fmt::print("  sensor {:<17} {:.4g} kg passed, {:.4g} kg/s (second half)\n", name, t["mass_kg"].get<double>(),
                 t["rate_second_half_kg_s"].get<double>());
    fmt::print("results in {}\n", ro.out_dir.string());
  });
}

}  // namespace bionicwear::cli
