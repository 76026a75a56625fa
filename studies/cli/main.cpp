// bionicwear command-line interface.  Each subcommand lives in
// studies/cli/cmd_<name>.cpp.
#include <cstdio>
#include <exception>
#include <string>

#include <fmt/format.h>

#include "util/error.hpp"
#include "util/metadata.hpp"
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
  cli::add_life_command(app);
  try {
    if (argc > 1 && argv[1][0] != '-') {
      std::string known;
      bool found = false;
      for (const auto* sub : app.get_subcommands({})) {
        known += (known.empty() ? "" : ", ") + sub->get_name();
        found |= sub->get_name() == argv[1];
      }
      if (!found) throw InputError(fmt::format("'{}' is not a command (rule: one of {}; see --help)", argv[1], known));
    }
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version leave with 0; every command-line error is bad
    // input: one line on stderr, exit 2 (whatever CLI11's own code for it).
    if (e.get_exit_code() == 0) return app.exit(e);
    fmt::print(stderr, "bionicwear: error: {} (see --help)\n", e.what());
    return 2;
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
