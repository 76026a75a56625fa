#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_simulate_command(CLI::App& app) {
  auto* sub = app.add_subcommand("simulate", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("simulate"); });
}

}  // namespace bionicwear::cli
