#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

void add_bench_command(CLI::App& app) {
  auto* sub = app.add_subcommand("bench", "(not yet available)");
  sub->allow_extras();
  sub->callback([] { not_yet_available("bench"); });
}

}  // namespace bionicwear::cli
