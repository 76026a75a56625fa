// bionicwear life FILE.toml -o DIR [--fidelity fast|slice|full] [--max-epochs N] [--jobs N]
#include <fmt/format.h>

#include "util/error.hpp"
#include "util/output_dir.hpp"
#include "studies/cli/commands.hpp"
#include "studies/life.hpp"

namespace bionicwear::cli {

void add_life_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "life", "Service life: each design worn by its own wear, epoch after epoch, to wear-through (docs/studies.md)");
  struct Opts {
    std::string file, out, fidelity;
    int max_epochs = 0, jobs = 0;
    bool quiet = false, force = false;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("file", o->file, "life study TOML file (e.g. studies/s3_life.toml)")->required();
  sub->add_option("-o,--out", o->out, "output folder (a killed run continues from its last finished epoch)")
      ->required();
  sub->add_option("--fidelity", o->fidelity, "full | slice | fast (overrides the study file)");
  sub->add_option("--max-epochs", o->max_epochs, "stop after this many epochs per design (the summary stays valid)");
  sub->add_option("-j,--jobs", o->jobs, "designs run side by side (default 0: one per core)");
  sub->add_flag("-q,--quiet", o->quiet, "no per-epoch log lines");
  sub->add_flag("--force", o->force, "clear an output folder that holds another study's results");
  sub->callback([o] {
    require(o->jobs >= 0, "--jobs", o->jobs, "must be >= 0 (0: one design per core)");
    require(o->max_epochs >= 0, "--max-epochs", o->max_epochs, "must be >= 1 (0: the study's life.max_epochs)");
    std::optional<studies::Fidelity> f;
    if (!o->fidelity.empty()) f = studies::fidelity_from_string("--fidelity", o->fidelity);
    const studies::LifeSpec spec = studies::load_life_study(o->file, f);
    const OutputDir out(o->out, {"life", fmt::format("{} ({})", spec.study.name, studies::to_string(spec.study.fidelity)),
                                 o->force, true});
    const auto s = studies::run_life_study(spec, o->out, {o->max_epochs, o->quiet, o->jobs});
    for (const auto& [name, d] : s["designs"].items()) {
      const auto& life = d["life_hours"];
      fmt::print("{}: {} epochs, life {}", name, d["epochs"].size(),
                 life.is_number() ? fmt::format("{:.0f} h", life.get<double>()) : std::string("not reached"));
      if (s["life_ratio"].contains(name) && s["life_ratio"][name].is_number())
        fmt::print(", life ratio {:.2f}", s["life_ratio"][name].get<double>());
      if (s["reduction_over_life_percent"].contains(name) && s["reduction_over_life_percent"][name].is_number())
        fmt::print(", {:.1f} % less wear over the smooth life", s["reduction_over_life_percent"][name].get<double>());
      fmt::print("\n");
    }
    fmt::print("report: {}/report.md\n", o->out);
  });
}

}  // namespace bionicwear::cli
