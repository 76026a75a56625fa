#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_mesh_command(CLI::App& app) {
  auto* sub = app.add_subcommand("mesh", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("mesh"); });
}

}  // namespace bionicwear::cli
