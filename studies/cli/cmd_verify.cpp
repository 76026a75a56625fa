#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_verify_command(CLI::App& app) {
  auto* sub = app.add_subcommand("verify", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("verify"); });
}

}  // namespace bionicwear::cli
