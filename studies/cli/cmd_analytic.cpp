#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_analytic_command(CLI::App& app) {
  auto* sub = app.add_subcommand("analytic", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("analytic"); });
}

}  // namespace bionicwear::cli
