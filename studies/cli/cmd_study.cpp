#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_study_command(CLI::App& app) {
  auto* sub = app.add_subcommand("study", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("study"); });
}

}  // namespace bionicwear::cli
