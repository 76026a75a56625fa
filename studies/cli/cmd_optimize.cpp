#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_optimize_command(CLI::App& app) {
  auto* sub = app.add_subcommand("optimize", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("optimize"); });
}

}  // namespace bionicwear::cli
