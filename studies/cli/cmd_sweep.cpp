// `bionicwear sweep STUDY.toml -o DIR`: full factorial or one factor at a
// time; the runner is shared with `optimize` (cmd_optimize.cpp).
#include <memory>

#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

struct OptimizeArgs;
void add_study_run_options(CLI::App* sub, OptimizeArgs& a);
void run_study_command(const std::string& command, const OptimizeArgs& a);
std::shared_ptr<OptimizeArgs> make_optimize_args();

void add_sweep_command(CLI::App& app) {
  auto* sub = app.add_subcommand("sweep", "grid sweep (full factorial / one factor at a time) over a study's levels");
  auto args = make_optimize_args();
  add_study_run_options(sub, *args);
  sub->callback([args] { run_study_command("sweep", *args); });
}

}  // namespace bionicwear::cli
