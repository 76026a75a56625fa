#pragma once
// Chute wear studies: smooth vs bionic designs under a thesis scenario
// (S3 loading chute / S4 impact chute), at a fidelity level, with seed
// replicates; one-factor sensitivity tables; fidelity-ladder validation.
// Read from a TOML study file (schema in docs/studies.md); every unknown
// key is an InputError naming it.  Outputs (summary.json, CSV, PNG/SVG
// plots, VTK, STL, report.md) are written atomically into one folder; a
// case whose result is already there with the same configuration is
// read back, not rerun.
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "studies/chute_case.hpp"

namespace bionicwear::studies {

enum class StudyKind { compare, sensitivity, validation };

struct StudyDesign {
  std::string name;                ///< design name (file stem)
  std::filesystem::path path;
  design::DesignParams params;
};

struct StudySpec {
  std::string name;
  StudyKind kind = StudyKind::compare;
  ChuteScenario scenario = ChuteScenario::s3_loading;
  StudyDesign smooth;
  std::vector<StudyDesign> designs;      ///< bionic designs
  std::vector<std::uint64_t> seeds{1};
  Fidelity fidelity = Fidelity::fast;
  std::vector<Fidelity> fidelities;      ///< validation: levels to compare
  std::string parameter;                 ///< sensitivity: x axis ("a0", ...), may be empty
  double liner_thickness_m = 0.020;
  std::vector<double> lambdas;           ///< S4: eps_c/eps_d values to report
  OperatingPoint op;
  std::map<Fidelity, FidelitySpec> fidelity_overrides;  ///< keys per level (resolved per design)
  bool write_stl = true;
  bool write_vtk = true;
  nlohmann::json resolved;               ///< the resolved configuration (for provenance)
};

/// Parses a study file; relative design paths are resolved against the
/// file's folder.  `fidelity_override` (CLI --fidelity) replaces
/// [study].fidelity.
StudySpec load_chute_study(const std::filesystem::path& path, const std::optional<Fidelity>& fidelity_override = {});
/// `extra_sections`: further top-level tables the caller reads itself
/// (the life study's [life] and [materials]).
StudySpec study_from_toml_text(const std::string& text, const std::filesystem::path& base_dir,
                               const std::string& source,
                               const std::optional<Fidelity>& fidelity_override = {},
                               const std::vector<std::string>& extra_sections = {});

/// Settings for one level (defaults + the study's overrides), sized for
/// the design's texture period.
FidelitySettings resolve_fidelity(const StudySpec& s, Fidelity level, const design::DesignParams& d);

struct StudyOptions {
  bool progress = false;   ///< force the progress line (default: only on a TTY)
  bool quiet = false;
  /// Cases run side by side (each with its share of the OpenMP threads);
  /// 0: one per core, capped by the number of cases.
  int jobs = 1;
  /// Cases without the progress line (a log file, or side by side) print a
  /// line with their simulated time every this many wall seconds (0: never).
  double log_every_s = 60;
};

/// The number of cases a study runs side by side for a requested `jobs`
/// (0: one per core) and `cases` cases.
int study_jobs(int requested, int cases);

/// Runs the study into `out_dir`; returns summary.json's content.
nlohmann::json run_chute_study(const StudySpec& spec, const std::filesystem::path& out_dir, const StudyOptions& opts = {});

/// The thesis's reported reduction (%) for a design name, if it reports one
/// (SPEC §3: abrasive_g2 30.7, abrasive_a0_g1 43, ...).
std::optional<double> thesis_reduction_percent(const std::string& design_name);

}  // namespace bionicwear::studies
