#pragma once
// One function per subcommand, each in its own cmd_<name>.cpp.  A command
// registers itself on `app` and sets a callback; callbacks throw
// InputError for bad input (main prints it on one line, exit 2) and may
// throw CommandExit to leave with a given code.
#include <CLI/CLI.hpp>

namespace bionicwear::cli {

struct CommandExit {
  int code;
};

void add_analytic_command(CLI::App& app);
void add_mesh_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_verify_command(CLI::App& app);
void add_study_command(CLI::App& app);
void add_optimize_command(CLI::App& app);
void add_sweep_command(CLI::App& app);
void add_bench_command(CLI::App& app);
void add_life_command(CLI::App& app);

/// For subcommands owned by a later issue: prints "NAME: not yet available"
/// and exits 3.
[[noreturn]] void not_yet_available(const char* name);

}  // namespace bionicwear::cli
