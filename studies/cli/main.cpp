// bionicwear command-line interface.  Each subcommand lives in
// studies/cli/cmd_<name>.cpp.
#include <cstdio>
#include <exception>

#include <fmt/format.h>

#include "design/util/error.hpp"
#include "design/util/metadata.hpp"
#include "studies/chute_objective.hpp"
#include "studies/cli/commands.hpp"

namespace bionicwear::cli {
void not_yet_available(const char* name) {
  fmt::print(stderr, "bionicwear {}: not yet available in this version\n", name);
  throw CommandExit{3};
}
}  // namespace bionicwear::cli

int main(int argc, char** argv) {
  using namespace bionicwear;
  set_command_line(argc, argv);
  studies::register_chute_objectives();
  CLI::App app{"bionicwear — bionic surface design optimiser for bulk-solids handling chutes"};
  app.set_version_flag("--version", version_string());
  app.require_subcommand(1);
  cli::add_analytic_command(app);
  cli::add_mesh_command(app);
  cli::add_simulate_command(app);
  cli::add_verify_command(app);
  cli::add_study_command(app);
  cli::add_optimize_command(app);
  cli::add_sweep_command(app);
  cli::add_bench_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const cli::CommandExit& e) {
    return e.code;
  } catch (const InputError& e) {
    fmt::print(stderr, "bionicwear: error: {}\n", e.what());
    return 2;
  } catch (const SimulationError& e) {
    fmt::print(stderr, "bionicwear: simulation failed: {}\n", e.what());
    return 4;
  } catch (const std::exception& e) {
    fmt::print(stderr, "bionicwear: error: {}\n", e.what());
    return 1;
  }
  return 0;
}
