// bionicwear study FILE [--fidelity full|slice|fast] -o DIR
#include <cmath>

#include <fmt/format.h>

#include "util/error.hpp"
#include "util/output_dir.hpp"
#include "studies/cli/commands.hpp"
#include "studies/study.hpp"

namespace bionicwear::cli {

void add_study_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "study", "Run a chute wear study (smooth vs bionic, sensitivity, fidelity validation); see docs/studies.md");
  struct Opts {
    std::string file, out, fidelity;
    bool progress = false, quiet = false, force = false;
    int jobs = 0;
    double log_every = 60;
  };
  auto o = std::make_shared<Opts>();
  sub->add_option("file", o->file, "study TOML file (e.g. studies/s3_base.toml)")->required();
  sub->add_option("-o,--out", o->out, "output folder")->required();
  sub->add_option("--fidelity", o->fidelity, "full | slice | fast (overrides the study file)");
  sub->add_flag("--progress", o->progress, "show the progress line even when stderr is not a TTY");
  sub->add_flag("--quiet", o->quiet, "no per-case log lines");
  sub->add_flag("--force", o->force, "clear an output folder that holds another study's results");
  sub->add_option("-j,--jobs", o->jobs,
                  "cases run side by side, each with its share of the OpenMP threads (default 0: one per core)");
  sub->add_option("--log-every", o->log_every,
                  "without the progress line (a log, or cases side by side): a line per running case every "
                  "this many wall seconds (0: none)");
  sub->callback([o] {
    std::optional<studies::Fidelity> f;
    if (!o->fidelity.empty()) f = studies::fidelity_from_string("--fidelity", o->fidelity);
    require(o->jobs >= 0, "--jobs", o->jobs, "must be >= 0 (0: one case per core)");
    require(o->log_every >= 0, "--log-every", o->log_every,
            "must be >= 0 (wall seconds between a case's log lines; 0: none)");
    const studies::StudySpec spec = studies::load_chute_study(o->file, f);
    // The folder resumes this study (finished cases are kept) and refuses another's.
    const OutputDir out(o->out, {"study", fmt::format("{} ({})", spec.name, spec.resolved.value("scenario", "")),
                                 o->force, true});
    const auto summary = studies::run_chute_study(spec, o->out, {o->progress, o->quiet, o->jobs, o->log_every});
    auto num = [](const nlohmann::json& j) { return j.is_number() ? j.get<double>() : std::nan(""); };
    if (summary.contains("reduction_percent"))
      fmt::print("{}: {} fidelity, wear reduction {:.1f} % (bionic {} vs smooth {}), throughput ratio {:.3f}; "
                 "report: {}/report.md\n",
                 spec.name, summary["fidelity"].get<std::string>(), num(summary["reduction_percent"]),
                 summary["bionic"]["name"].get<std::string>(), summary["smooth"]["name"].get<std::string>(),
                 num(summary["throughput_ratio"]), o->out);
    else
      fmt::print("{}: done; report: {}/report.md\n", spec.name, o->out);
  });
}

}  // namespace bionicwear::cli
