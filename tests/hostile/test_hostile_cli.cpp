// The hostile-input suite for `mesh`, `study`, `optimize`, `sweep` and the
// command line itself: each case is refused with exit 2, names its culprit
// (key, value or path) and leaves its folder exactly as it was.
#include <string>
#include <vector>

#include "hostile.hpp"

namespace {

using hostile::Case;
using hostile::source;

const std::string kSmooth = source("studies/designs/loading_smooth.toml");
const std::string kG2 = source("studies/designs/abrasive_g2.toml");
const std::string kImpact = source("studies/designs/impact_smooth.toml");
const std::string kQuadratic = source("studies/opt/quadratic_cobyla.toml");

std::string g2_with(const std::string& texture_lines, const std::string& mesh_lines = "") {
  return "name = \"g2x\"\n[chute]\nkind = \"loading\"\n[texture]\nmodel = \"abrasive\"\n" + texture_lines +
         "\nregion = \"arc\"\n[mesh]\n" + mesh_lines + "\n";
}

std::string study(const std::string& designs, const std::string& extra = "", const std::string& smooth = kSmooth) {
  return "[study]\nname = \"hostile\"\nscenario = \"s3\"\nsmooth = \"" + smooth + "\"\ndesigns = [" + designs +
         "]\n" + extra + "\n";
}

const std::string kOptOwner = "optimize constrained quadratic (COBYLA) objective=analytic:constrained-quadratic\n";
const std::string kGoodKey =
    R"({"v":1,"key":"k1","index":0,"kind":"candidate","x":{"x1":1.0,"x2":1.0},"seed":1,"replicate":0,"rank":0,"attempts":1,"eval":)";

std::string sweep(const std::string& levels, const std::string& extra = "") {
  return "[study]\nname = \"sw\"\nobjective = \"analytic:sphere\"\n" + extra + "\n[sweep]\n" + levels + "\n";
}

/// A life study of the smooth chute and one design, with extra [life] lines.
std::string life(const std::string& life_lines, const std::string& study_lines = "",
                 const std::string& design = "designs/abrasive_g2.toml", bool materials = true,
                 const std::string& alpha = "1e-13") {
  return "[study]\nname = \"l\"\nscenario = \"s3\"\nsmooth = \"" + source("studies/designs/loading_smooth.toml") +
         "\"\ndesigns = [\"" + source("studies/" + design) + "\"]\n" + study_lines + "\n[life]\n" + life_lines + "\n" +
         (materials ? "[materials.hardfacing]\nalpha_m2_N = " + alpha + "\n" : "");
}

std::vector<Case> cases() {
  const std::string q = "'" + kQuadratic + "'";
  return {
      // -- the command line: every error is exit 2
      {"unknown_subcommand", {}, "frobnicate", 2, {"frobnicate"}},
      {"mesh_without_output", {}, "mesh '" + kSmooth + "'", 2, {"--output"}},
      {"mesh_edge_not_a_number", {}, "mesh '" + kSmooth + "' -o a.stl --max-edge abc", 2, {"--max-edge"}},
      {"optimize_without_out", {}, "optimize " + q, 2, {"--out"}},
      {"unknown_flag", {}, "study x.toml -o o --frobnicate", 2, {"--frobnicate"}},
      {"number_subnormal", {}, "analytic roberts-chute v0=1e-320", 2, {"v0", "1e-320", "smallest normal"}},
      {"number_overflow", {}, "analytic roberts-chute v0=1e400", 2, {"v0", "1e400", "range of a double"}},
      {"number_with_unit", {}, "analytic roberts-chute v0=5m/s", 2, {"v0", "not a finite number"}},
      // -- mesh: outputs
      {"mesh_onto_fifo", {{"fifo:pipe.stl", ""}}, "mesh '" + kSmooth + "' -o pipe.stl", 2, {"pipe.stl", "FIFO"}},
      {"mesh_onto_device", {{"chr:null.stl", ""}}, "mesh '" + kSmooth + "' -o null.stl", 2,
       {"null.stl", "character device"}},
      {"mesh_preview_onto_device", {{"chr:null.png", ""}}, "mesh '" + kSmooth + "' -o a.stl --preview null.png", 2,
       {"--preview", "character device"}},
      {"verify_sensitivity_into_other_folder",
       {{"out/.bionicwear.owner", "study other (s3)\n"}, {"out/report.md", "x"}}, "verify --sensitivity s1 -o out", 2,
       {"study other", "--force"}},
      {"mesh_onto_folder", {{"dir.stl/", ""}}, "mesh '" + kSmooth + "' -o dir.stl", 2, {"dir.stl", "folder"}},
      {"mesh_preview_onto_fifo", {{"fifo:p.png", ""}}, "mesh '" + kSmooth + "' -o a.stl --preview p.png", 2,
       {"--preview", "FIFO"}},
      {"mesh_bumps_onto_folder", {{"b.csv/", ""}}, "mesh '" + kG2 + "' -o a.stl --bumps b.csv", 2,
       {"--bumps", "folder"}},
      {"mesh_unknown_extension", {}, "mesh '" + kSmooth + "' -o a.xyz", 2, {"a.xyz", "extension"}},
      {"mesh_unknown_format", {}, "mesh '" + kSmooth + "' -o a.stl --format ply", 2, {"--format", "ply"}},
      {"mesh_unknown_units", {}, "mesh '" + kSmooth + "' -o a.stl --units cm", 2, {"--units", "cm"}},
      {"mesh_vtp_in_mm", {}, "mesh '" + kSmooth + "' -o a.vtp --units mm", 2, {"--units", "VTP"}},
      // -- mesh: sizes bounded before allocating
      {"mesh_tiny_edge", {}, "mesh '" + kSmooth + "' -o a.stl --max-edge 1e-6", 2, {"max_edge", "triangles"}},
      {"mesh_tiny_chord", {}, "mesh '" + kG2 + "' -o a.stl --chord-error 1e-9", 2, {"chord_error", "triangles"}},
      {"mesh_design_tiny_edge", {{"d.toml", g2_with("a0 = 3\nb0 = 2\nc0 = 40\nd0 = 30", "max_edge_mm = 1e-9")}},
       "mesh d.toml -o a.stl", 2, {"triangles"}},
      {"mesh_negative_edge", {}, "mesh '" + kSmooth + "' -o a.stl --max-edge -1", 2, {"--max-edge", "-1"}},
      {"mesh_nan_edge", {}, "mesh '" + kSmooth + "' -o a.stl --max-edge nan", 2, {"--max-edge"}},
      {"mesh_negative_slice", {}, "mesh '" + kSmooth + "' -o a.stl --slice-width -5", 2, {"--slice-width"}},
      // -- mesh: design files
      {"design_empty", {{"d.toml", ""}}, "mesh d.toml -o a.stl", 2, {"d.toml", "empty"}},
      {"design_is_folder", {{"d.toml/", ""}}, "mesh d.toml -o a.stl", 2, {"d.toml", "folder"}},
      {"design_missing", {}, "mesh nothere.toml -o a.stl", 2, {"nothere.toml"}},
      {"design_a0_below_b0", {{"d.toml", g2_with("a0 = 1.5\nb0 = 2\nc0 = 40\nd0 = 30")}}, "mesh d.toml -o a.stl", 2,
       {"a0", "b0"}},
      {"design_not_toml", {{"d.toml", "[chute\nkind = 1"}}, "mesh d.toml -o a.stl", 2, {"d.toml"}},
      {"design_unknown_key", {{"d.toml", g2_with("a0 = 3\nb0 = 2\nc0 = 40\nd0 = 30\nzz = 1")}}, "mesh d.toml -o a.stl",
       2, {"zz"}},
      // -- study: validated up front, before any case runs
      {"study_is_folder", {{"s.toml/", ""}}, "study s.toml -o out", 2, {"s.toml", "folder"}},
      {"study_missing", {}, "study nothere.toml -o out", 2, {"nothere.toml"}},
      {"study_design_breaks_rule", {{"bad.toml", g2_with("a0 = 1.5\nb0 = 2\nc0 = 40\nd0 = 30")}, {"s.toml", study("\"bad.toml\"")}},
       "study s.toml -o out --quiet", 2, {"study.designs[0]", "a0"}},
      {"study_design_wrong_chute", {{"s.toml", study("\"" + kImpact + "\"")}}, "study s.toml -o out", 2,
       {"study.designs[0]", "impact"}},
      {"study_smooth_wrong_chute", {{"s.toml", study("\"" + kG2 + "\"", "", kImpact)}}, "study s.toml -o out", 2,
       {"study.smooth", "impact"}},
      {"study_onto_fifo", {{"s.toml", study("\"" + kG2 + "\"")}, {"fifo:out", ""}}, "study s.toml -o out", 2,
       {"out", "FIFO"}},
      {"study_onto_file", {{"s.toml", study("\"" + kG2 + "\"")}, {"out", "x"}}, "study s.toml -o out", 2,
       {"out", "a file"}},
      {"study_folder_of_another_study",
       {{"s.toml", study("\"" + kG2 + "\"")}, {"out/.bionicwear.owner", "study other (s3)\n"}, {"out/summary.json", "{}"}},
       "study s.toml -o out", 2, {"study other", "--force"}},
      {"study_folder_of_foreign_files", {{"s.toml", study("\"" + kG2 + "\"")}, {"out/notes.txt", "mine"}},
       "study s.toml -o out", 2, {"--force"}},
      {"study_negative_jobs", {{"s.toml", study("\"" + kG2 + "\"")}}, "study s.toml -o out --jobs -1", 2, {"--jobs"}},
      {"study_negative_log_every", {{"s.toml", study("\"" + kG2 + "\"")}}, "study s.toml -o out --log-every -1", 2,
       {"--log-every"}},
      {"study_bad_fidelity", {{"s.toml", study("\"" + kG2 + "\"")}}, "study s.toml -o out --fidelity best", 2,
       {"--fidelity", "best"}},
      {"study_unknown_section", {{"s.toml", study("\"" + kG2 + "\"", "[oops]\nx = 1")}}, "study s.toml -o out", 2,
       {"oops"}},
      {"study_negative_seed", {{"s.toml", study("\"" + kG2 + "\"", "seeds = [-1]")}}, "study s.toml -o out", 2,
       {"study.seeds", "-1"}},
      {"study_zero_liner", {{"s.toml", study("\"" + kG2 + "\"", "liner_thickness_mm = 0")}}, "study s.toml -o out", 2,
       {"study.liner_thickness_mm"}},
      {"study_zero_feed", {{"s.toml", study("\"" + kG2 + "\"", "[operating]\nfeed_kg_s = 0")}}, "study s.toml -o out",
       2, {"operating.feed_kg_s"}},
      {"study_no_designs", {{"s.toml", study("")}}, "study s.toml -o out", 2, {"study.designs"}},
      // -- optimize
      {"optimize_zero_evals", {}, "optimize " + q + " -o out --max-evals 0", 2, {"--max-evals", "0"}},
      {"optimize_negative_evals", {}, "optimize " + q + " -o out --max-evals -1", 2, {"--max-evals", "-1"}},
      {"optimize_negative_retries", {}, "optimize " + q + " -o out --retries -1", 2, {"--retries"}},
      {"optimize_onto_fifo", {{"fifo:out", ""}}, "optimize " + q + " -o out", 2, {"out", "FIFO"}},
      {"optimize_under_a_file", {{"f", "x"}}, "optimize " + q + " -o f/out", 2, {"f/out"}},
      {"optimize_folder_of_another_study",
       {{"out/.bionicwear.owner", "optimize other objective=analytic:sphere\n"}, {"out/history.jsonl", ""}},
       "optimize " + q + " -o out", 2, {"optimize other", "--force"}},
      {"optimize_corrupt_history", {{"out/.bionicwear.owner", kOptOwner}, {"out/history.jsonl", "not json\n{}\n"}},
       "optimize " + q + " -o out", 2, {"history.jsonl:1", "corrupt"}},
      {"optimize_mistyped_history",
       {{"out/.bionicwear.owner", kOptOwner}, {"out/history.jsonl", R"({"key":"k","x":"oops","eval":{}})" "\n"}},
       "optimize " + q + " -o out", 2, {"history.jsonl:1", "mistyped"}},
      {"optimize_history_null_objective",
       {{"out/.bionicwear.owner", kOptOwner},
        {"out/history.jsonl", kGoodKey + R"({"objective":null,"ok":true,"throughput":1.0}})" "\n"}},
       "optimize " + q + " -o out", 2, {"history.jsonl:1", "finite objective"}},
      {"optimize_bounds_reversed",
       {{"s.toml", "[study]\nobjective = \"analytic:sphere\"\n[variables.x1]\nlower = 2\nupper = 1\n"}},
       "optimize s.toml -o out", 2, {"variables.x1.lower"}},
      {"optimize_unknown_algorithm",
       {{"s.toml", "[study]\nobjective = \"analytic:sphere\"\n[variables.x1]\nlower = 0\nupper = 1\n[optimizer]\n"
                   "algorithm = \"LN_MAGIC\"\n"}},
       "optimize s.toml -o out", 2, {"LN_MAGIC"}},
      {"optimize_no_objective", {{"s.toml", "[study]\nname = \"x\"\n[variables.x1]\nlower = 0\nupper = 1\n"}},
       "optimize s.toml -o out", 2, {"study.objective"}},
      {"optimize_negative_seed",
       {{"s.toml", "[study]\nobjective = \"analytic:sphere\"\nseed = -1\n[variables.x1]\nlower = 0\nupper = 1\n"}},
       "optimize s.toml -o out", 2, {"study.seed", "-1"}},
      // -- sweep
      {"sweep_level_outside_bounds",
       {{"s.toml", sweep("[sweep.levels]\nx1 = [0.5, 7.0]", "[variables.x1]\nlower = 0\nupper = 5")}},
       "sweep s.toml -o out", 2, {"sweep.levels.x1[1]", "7", "bounds"}},
      {"sweep_base_outside_bounds",
       {{"s.toml", sweep("[sweep.base]\nx1 = 9.0\n[sweep.levels]\nx1 = [1.0]", "[variables.x1]\nlower = 0\nupper = 5")}},
       "sweep s.toml -o out", 2, {"sweep.base.x1", "9"}},
      {"sweep_grid_too_large",
       {{"s.toml", sweep("mode = \"factorial\"\n[sweep.levels]\nx1 = [" + [] {
                           std::string v;
                           for (int i = 0; i < 400; ++i) v += (i ? "," : "") + std::to_string(i);
                           return v;
                         }() + "]\nx2 = [" + [] {
                           std::string v;
                           for (int i = 0; i < 400; ++i) v += (i ? "," : "") + std::to_string(i);
                           return v;
                         }() + "]")}},
       "sweep s.toml -o out", 2, {"sweep.levels", "160000", "at most"}},
      {"sweep_without_levels", {{"s.toml", sweep("mode = \"oat\"")}}, "sweep s.toml -o out", 2, {"sweep.levels"}},
      {"sweep_bad_mode", {{"s.toml", sweep("mode = \"random\"\n[sweep.levels]\nx1 = [1.0]")}}, "sweep s.toml -o out",
       2, {"sweep.mode", "random"}},
      {"sweep_oat_without_base", {{"s.toml", sweep("mode = \"oat\"\n[sweep.levels]\nx1 = [1.0, 2.0]")}},
       "sweep s.toml -o out", 2, {"sweep.base.x1"}},
      {"sweep_empty_levels", {{"s.toml", sweep("mode = \"factorial\"\n[sweep.levels]\nx1 = []")}},
       "sweep s.toml -o out", 2, {"sweep.levels.x1"}},
      // -- life
      {"life_fraction_zero", {{"s.toml", life("max_depth_step_fraction = 0")}}, "life s.toml -o out", 2,
       {"life.max_depth_step_fraction", "(0, 1]"}},
      {"life_fraction_above_one", {{"s.toml", life("max_depth_step_fraction = 1.5")}}, "life s.toml -o out", 2,
       {"life.max_depth_step_fraction", "1.5"}},
      {"life_liner_zero", {{"s.toml", life("", "liner_thickness_mm = 0")}}, "life s.toml -o out", 2,
       {"study.liner_thickness_mm"}},
      {"life_liner_below_texture", {{"s.toml", life("", "liner_thickness_mm = 1.5")}}, "life s.toml -o out", 2,
       {"study.liner_thickness_mm", "1.5", "texture height"}},
      {"life_unknown_texture_material", {{"s.toml", life("", "", "designs/abrasive_g2_hardfaced.toml", false)}},
       "life s.toml -o out", 2, {"texture.material", "hardfacing", "unknown material"}},
      {"life_service_time_zero", {{"s.toml", life("service_hours = 0")}}, "life s.toml -o out", 2,
       {"life.service_hours", "must be > 0"}},
      {"life_service_time_negative", {{"s.toml", life("service_hours = -5")}}, "life s.toml -o out", 2,
       {"life.service_hours"}},
      {"life_unknown_key", {{"s.toml", life("epochs = 3")}}, "life s.toml -o out", 2, {"life.epochs"}},
      {"life_negative_max_epochs", {{"s.toml", life("")}}, "life s.toml -o out --max-epochs -1", 2, {"--max-epochs"}},
      {"life_bad_material_alpha", {{"s.toml", life("", "", "designs/abrasive_g2_hardfaced.toml", true, "-1")}},
       "life s.toml -o out", 2, {"materials.hardfacing.alpha_m2_N"}},
  };
}

class HostileCli : public ::testing::TestWithParam<Case> {};

TEST_P(HostileCli, RefusedNamedAndNothingWritten) { hostile::check(GetParam()); }

INSTANTIATE_TEST_SUITE_P(Cases, HostileCli, ::testing::ValuesIn(cases()), hostile::case_name);

}  // namespace
