#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_sweep_command(CLI::App& app) {
  auto* sub = app.add_subcommand("sweep", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("sweep"); });
}

}  // namespace bionicwear::cli
