#include "studies/chute_objective.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "util/error.hpp"
#include "util/metadata.hpp"
#include "mesher/mesher.hpp"
#include "mesher/stl_io.hpp"
#include "optimize/evaluator.hpp"
#include "optimize/robust.hpp"
#include "studies/chute_case.hpp"
#include "studies/life.hpp"
#include "studies/operating.hpp"

#include <unistd.h>

namespace bionicwear::studies {
namespace fs = std::filesystem;
namespace {

/// One operating point of a robust objective.
struct NamedPoint {
  std::string name;
  OperatingPoint op;
};

/// [[objective.operating]]: each entry a name and the keys of a study
/// file's [operating] table over the scenario's defaults; none: empty.
std::vector<NamedPoint> read_operating_points(TomlReader& k, ChuteScenario scenario) {
  std::vector<NamedPoint> out;
  const toml::node* n = k.get("operating");
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a || a->empty() || !a->is_array_of_tables())
    throw bad_value(k.path("operating"), toml_text(n),
                    "must be a non-empty array of tables: [[objective.operating]] name = \"...\" and operating keys");
  for (std::size_t i = 0; i < a->size(); ++i) {
    TomlReader pk((*a)[i].as_table(), k.file(), fmt::format("{}[{}]", k.path("operating"), i));
    NamedPoint p{pk.string("name", ""), scenario == ChuteScenario::s3_loading ? s3_operating_point() : s4_operating_point()};
    require(!p.name.empty(), pk.path("name"), "(missing)", "every operating point needs a name");
    for (const auto& q : out)
      if (q.name == p.name)
        throw bad_value(pk.path("name"), "'" + p.name + "'", "duplicate operating point name (names must be unique)");
    read_operating_point(pk, scenario, p.op);
    pk.finish();
    out.push_back(std::move(p));
  }
  return out;
}

/// A number of operating point `i` in an evaluation's extra (NaN if absent).
double point_number(const opt::Evaluation& e, std::size_t i, const char* field) {
  const auto it = e.extra.find("operating");
  if (it == e.extra.end() || !it->is_array() || i >= it->size()) return std::numeric_limits<double>::quiet_NaN();
  const auto& p = (*it)[i];
  const auto f = p.find(field);
  return f != p.end() && f->is_number() ? f->get<double>() : std::numeric_limits<double>::quiet_NaN();
}

class ChuteEvaluator : public opt::Evaluator {
 public:
  ChuteEvaluator(bool abrasive, const opt::ObjectiveConfig& cfg) : abrasive_(abrasive) {
    TomlReader& k = *cfg.keys;
    base_ = design::load_design_params(
        resolve_design(k, cfg.study_dir, "design", abrasive ? "abrasive_g2.toml" : "erosive_g2.toml"));
    smooth_ = design::load_design_params(
        resolve_design(k, cfg.study_dir, "smooth", abrasive ? "loading_smooth.toml" : "impact_smooth.toml"));
    const auto want = abrasive ? design::TextureModel::abrasive : design::TextureModel::erosive;
    if (base_.texture.model != want)
      throw bad_value(k.path("design"), design::to_string(base_.texture.model),
                      fmt::format("the base design of {} must have a {} texture", cfg.name, design::to_string(want)));
    op_ = abrasive ? s3_operating_point() : s4_operating_point();
    level_ = fidelity_from_string(k.path("fidelity"), k.string("fidelity", "fast"));
    metric_ = k.string("metric", "volume");
    if (metric_ != "volume" && metric_ != "rate" && metric_ != "life_hours" && metric_ != "life_wear_m3")
      throw bad_value(k.path("metric"), "'" + metric_ + "'", "one of volume, rate, life_hours, life_wear_m3");
    if (is_life()) read_life_keys(k);
    read_warm_keys(k, cfg.study_dir);
    fid_ = read_fidelity(k, op_.scenario, level_);
    read_robust_keys(k, cfg);
    for (const auto& v : cfg.variables) {
      const auto allowed = allowed_variables();
      if (std::find(allowed.begin(), allowed.end(), v) == allowed.end())
        throw bad_value("variables." + v, v, fmt::format("{} varies {}", cfg.name, fmt::join(allowed, ", ")));
    }
  }

  opt::Evaluation evaluate(const opt::DesignPoint& c, std::uint64_t seed, int) override {
    design::DesignParams p = base_;
    for (const auto& [name, value] : c.x) design::set_parameter(p, name, value);
    return run(p, seed, false);
  }
  opt::Evaluation evaluate_baseline(std::uint64_t seed, int) override { return run(smooth_, seed, true); }

  std::string key() const override {
    std::string k = fmt::format("chute:{}|{}|{}|{}|{}|{}|{}", abrasive_ ? "abrasive" : "erosive", to_string(level_),
                                metric_, fidelity_to_json(fid_.keys).dump(), fid_.slice_set,
                                design::design_to_toml(base_), kVersionForKey());
    if (is_life())
      k += fmt::format("|life {} {} {} {} {} {} {}", liner_m_, life_.max_depth_step_fraction,
                       life_.smooth_step_length_m, life_.standing_fraction, life_.resettle_s, life_.max_epochs,
                       life_.service_hours);
    if (!points_.empty()) {
      nlohmann::json pts = nlohmann::json::array();
      for (const auto& p : points_) pts.push_back({{"name", p.name}, {"operating", operating_point_to_json(p.op)}});
      k += fmt::format("|operating {} aggregate {}", pts.dump(), opt::to_string(agg_));
    }
    if (blockage_) k += fmt::format("|blockage tol {}", blockage_tol_);
    if (warm_ == Warm::smooth) k += fmt::format("|warm smooth resettle {} overlap {}", resettle_s_, kWarmOverlapFraction);
    if (warm_ == Warm::design)
      k += fmt::format("|warm design {} resettle {} overlap {}", design::design_to_toml(warm_src_), resettle_s_,
                       kWarmOverlapFraction);
    return k;
  }
  bool has_blockage() const override { return !is_life(); }
  /// Robust objectives: the ratio at each point against the smooth chute's
  /// mean there (over the baseline replicates), aggregated (worst: the least).
  std::optional<double> throughput_ratio(const opt::Evaluation& e,
                                         const std::vector<opt::Evaluation>& baseline) const override {
    if (points_.empty()) return std::nullopt;
    std::vector<double> ratios;
    for (std::size_t i = 0; i < points_.size(); ++i) {
      double ref = 0;
      for (const auto& b : baseline) ref += point_number(b, i, "throughput_kg_s");
      ref /= static_cast<double>(baseline.size());
      ratios.push_back(point_number(e, i, "throughput_kg_s") / ref);
    }
    return opt::aggregate_values(ratios, agg_, true);
  }
  bool needs_feasible_design() const override { return true; }
  /// The base design's texture rules over the study's variables: the
  /// design states them, the study only adds its own.
  std::vector<opt::NamedRule> design_rules(const std::vector<std::string>& variables) const override {
    std::vector<opt::NamedRule> out;
    for (const auto& r : design::texture_rules(base_.texture, variables)) out.push_back({r.name, r.expression});
    return out;
  }
  /// Objectives for pagmo:nsga2 besides "wear" and "throughput_ratio":
  /// hold-up (window mean mass in the chute, kg, full width) and the speed
  /// at the exit of the curved zone (m/s), read from the case's numbers.
  std::vector<std::string> objective_names() const override { return {"holdup", "exit_speed"}; }
  double named_objective(const opt::Evaluation& e, const std::string& name) const override {
    return directed_objective(e, name, false);
  }
  double directed_objective(const opt::Evaluation& e, const std::string& name, bool maximise) const override {
    if (e.extra.contains("operating")) {  // robust: aggregated over the points
      const char* field = name == "holdup" ? "holdup_kg" : name == "exit_speed" ? "exit_speed_m_s" : nullptr;
      if (!field) return opt::Evaluator::named_objective(e, name);
      std::vector<double> v;
      for (std::size_t i = 0; i < e.extra["operating"].size(); ++i) v.push_back(point_number(e, i, field));
      return opt::aggregate_values(v, agg_, maximise);
    }
    auto num = [&](const char* k) {
      const auto it = e.extra.find(k);
      return it != e.extra.end() && it->is_number() ? it->get<double>() : std::numeric_limits<double>::quiet_NaN();
    };
    if (name == "holdup") return num("holdup_kg") * num("scale_to_full");
    if (name == "exit_speed") return num("curved_speed_out_m_s");
    return opt::Evaluator::named_objective(e, name);
  }
  std::vector<std::string> allowed_variables() const override {
    if (abrasive_) return {"a0", "b0", "c0", "d0"};
    return {"e0", "f0", "g0", "h0", "i0", "j0"};
  }
  opt::DesignExport design_export() const override {
    const design::DesignParams base = base_;
    return [base](const opt::DesignPoint& c, const fs::path& stl) {
      design::DesignParams p = base;
      for (const auto& [name, value] : c.x) design::set_parameter(p, name, value);
      const design::Design d = design::build_design(p);
      const mesher::WallMesh solid = mesher::build_solid(d);
      const mesher::SolidCheck chk = mesher::check_solid(solid);
      if (!chk.ok()) throw std::runtime_error("liner solid failed the CGAL checks: " + chk.problem);
      mesher::write_stl(solid, stl, true, mesher::LengthUnit::mm);  // a liner for CAD: millimetres
    };
  }

 private:
  enum class Warm { none, smooth, design };
  /// A warm start's source: the particles, their slice's width, what they are.
  struct SourceState {
    std::vector<CaseParticle> particles;
    double slice_width_m = 0;
    std::string source;
  };

  static std::string kVersionForKey() { return model_version(); }

  /// The design file of [objective] `key` (relative to the study file),
  /// or the shipped `fallback` when the key is absent.
  static fs::path resolve_design(TomlReader& k, const fs::path& study_dir, const std::string& key,
                                 const std::string& fallback) {
    const std::string v = k.string(key, "");
    if (v.empty()) return fs::path(BIONICWEAR_DESIGNS_DIR) / fallback;
    fs::path p(v);
    if (p.is_relative()) p = study_dir / p;
    if (!fs::exists(p)) throw bad_value(k.path(key), "'" + v + "'", "design file not found (" + p.string() + ")");
    return p;
  }

  bool is_life() const { return metric_ == "life_hours" || metric_ == "life_wear_m3"; }

  /// [[objective.operating]], aggregate and the study's blockage switch.
  void read_robust_keys(TomlReader& k, const opt::ObjectiveConfig& cfg) {
    points_ = read_operating_points(k, op_.scenario);
    const std::string agg = k.string("aggregate", "");
    if (!agg.empty()) {
      agg_ = opt::aggregate_from_string(k.path("aggregate"), agg);
      if (points_.empty())
        throw bad_value(k.path("aggregate"), "'" + agg + "'",
                        "aggregates over [[objective.operating]] points, and the study declares none");
    }
    if (!points_.empty() && is_life())
      throw bad_value(k.path("operating"), fmt::format("{} points", points_.size()),
                      fmt::format("metric {} runs one operating point (the scenario's)", metric_));
    blockage_ = cfg.blockage;
    blockage_tol_ = cfg.blockage_tol;
  }

  double wear_of(const ChuteCaseResult& r) const {
    double v = abrasive_ ? r.archard_m3 : r.impact_mass_kg / op_.steel_density;
    v *= r.scale_to_full;
    if (metric_ == "rate") v /= r.window_s;
    return v;
  }
  BlockageCheck blocked(const ChuteCaseResult& r, const OperatingPoint& op) const {
    return blockage_check(r, op.feed_kg_s / r.scale_to_full, blockage_tol_);
  }

  /// The service-life keys of [objective] (docs/life.md): a life metric
  /// runs each candidate's whole life (epochs of worn geometry).
  void read_life_keys(TomlReader& k) {
    liner_m_ = k.number("liner_thickness_mm", 6.0) * 1e-3;
    life_.max_depth_step_fraction = k.number("max_depth_step_fraction", life_.max_depth_step_fraction);
    life_.smooth_step_length_m = k.number("smooth_step_length_mm", 4.0) * 1e-3;
    life_.standing_fraction = k.number("standing_fraction", 0.25);
    life_.resettle_s = k.number("resettle_s", life_.resettle_s);
    life_.max_epochs = static_cast<int>(k.integer("max_epochs", 40));
    const double hours = k.number("service_hours", 0.0);
    require(liner_m_ > 0, k.path("liner_thickness_mm"), liner_m_ * 1e3, "must be > 0 (mm)");
    require(life_.max_depth_step_fraction > 0 && life_.max_depth_step_fraction <= 1, k.path("max_depth_step_fraction"),
            life_.max_depth_step_fraction, "must lie in (0, 1]");
    require(life_.smooth_step_length_m > 0, k.path("smooth_step_length_mm"), life_.smooth_step_length_m * 1e3,
            "must be > 0 (mm)");
    require(life_.standing_fraction > 0 && life_.standing_fraction < 1, k.path("standing_fraction"),
            life_.standing_fraction, "must lie in (0, 1)");
    require(life_.max_epochs >= 1, k.path("max_epochs"), life_.max_epochs, "must be >= 1");
    if (metric_ == "life_wear_m3") {
      require(hours > 0, k.path("service_hours"), hours, "life_wear_m3 needs the service time (h, > 0)");
      life_.service_hours = hours;
    }
  }

  /// A candidate's whole life in a scratch folder: life_hours is maximised
  /// (the objective is minus it), life_wear_m3 is the wear volume over
  /// service_hours (a design that wears through first fails).
  opt::Evaluation run_life(const design::DesignParams& params, std::uint64_t seed, const FidelitySettings& f) {
    design::DesignParams p = params;
    p.chute.thickness_m = liner_m_;
    const WallMaterial plate{"plate", op_.alpha_m2_n, op_.eps_c_j_kg, op_.eps_d_j_kg, op_.steel_density};
    const fs::path tmp = fs::temp_directory_path() /
                         fmt::format("bionicwear_life_{}_{}", ::getpid(), std::hash<std::string>{}(
                                                                            design::design_to_toml(p) + std::to_string(seed)));
    fs::remove_all(tmp);
    opt::Evaluation e;
    try {
      const LifeResult r = run_life_chain({p.name.empty() ? "design" : p.name, p, std::nullopt}, life_,
                                          liner_solid(p, liner_m_, f), liner_m_,
                                          dem_epoch_model(p, op_, f, seed, life_.resettle_s, plate, std::nullopt), tmp,
                                          life_.max_epochs);
      double wear = 0;
      for (const auto& ep : r.epochs) wear += ep.wear_rate_m3_s * ep.duration_hours * 3600;
      e.extra = {{"life_hours", r.life_hours ? nlohmann::json(*r.life_hours) : nlohmann::json(nullptr)},
                 {"epochs", r.epochs.size()},
                 {"life_wear_m3", wear}};
      if (!r.epochs.empty()) e.extra["first_epoch"] = r.epochs.front().case_result;
      if (metric_ == "life_hours") {
        e.ok = r.life_hours.has_value();
        if (e.ok) {
          e.objective = -*r.life_hours;
          e.objectives["life_hours"] = *r.life_hours;
        } else {
          e.error = fmt::format("no wear-through within {} epochs", life_.max_epochs);
        }
      } else {
        e.ok = !r.life_hours.has_value() || *r.life_hours >= life_.service_hours;
        e.objective = wear;
        e.objectives["life_wear_m3"] = wear;
        if (!e.ok) e.error = fmt::format("worn through at {:.0f} h, before the service time", *r.life_hours);
      }
      const double outlet = r.epochs.empty() ? 0.0 : r.epochs.front().case_result.value("outlet_rate_kg_s", 0.0);
      e.throughput = outlet * (r.epochs.empty() ? 1.0 : r.epochs.front().case_result.value("scale_to_full", 1.0));
    } catch (...) {
      fs::remove_all(tmp);
      throw;
    }
    fs::remove_all(tmp);
    return e;
  }

  /// The texture period that sizes a design's slice (the base design's for
  /// the smooth chute).
  double period_of(const design::DesignParams& p) const {
    if (p.texture.model == design::TextureModel::abrasive) return p.texture.abrasive.d0_m;
    if (p.texture.model == design::TextureModel::erosive) return p.texture.erosive.f0_m;
    return abrasive_ ? base_.texture.abrasive.d0_m : base_.texture.erosive.f0_m;
  }

  /// warm_start = "smooth": a candidate starts from the smooth chute's
  /// stream at the end of its window (same seed and operating point), laid
  /// onto the candidate's slice and wall, re-settles for resettle_s and is
  /// measured over window_length_s; the smooth baselines themselves run
  /// cold, and leave their state for the candidates.  warm_start =
  /// "design": the same from a textured design's stream (`warm_design`,
  /// default the base design), run cold once per seed and operating point
  /// on each rank that needs it: a texture near the candidates' holds
  /// nearly their hold-up, which the smooth stream does not.
  void read_warm_keys(TomlReader& k, const fs::path& study_dir) {
    const std::string w = k.string("warm_start", "none");
    if (w != "none" && w != "smooth" && w != "design")
      throw bad_value(k.path("warm_start"), "'" + w + "'",
                      "one of none (every case fills the chute from empty), smooth (candidates start from the "
                      "smooth chute's steady stream), design (from a textured design's steady stream, warm_design)");
    warm_ = w == "smooth" ? Warm::smooth : w == "design" ? Warm::design : Warm::none;
    if (warm_ != Warm::none && is_life())
      throw bad_value(k.path("warm_start"), "'" + w + "'",
                      "a life metric warm-starts its own epochs; warm_start is for one-window metrics");
    if (warm_ != Warm::design && k.get("warm_design"))
      throw bad_value(k.path("warm_design"), toml_text(k.get("warm_design")),
                      "is read with warm_start = \"design\" only");
    if (warm_ == Warm::none) return;
    resettle_s_ = k.number("resettle_s", resettle_s_);
    require(resettle_s_ >= 0, k.path("resettle_s"), resettle_s_, "must be >= 0 (s)");
    if (warm_ != Warm::design) return;
    warm_src_ = k.get("warm_design") ? design::load_design_params(resolve_design(k, study_dir, "warm_design", ""))
                                     : base_;
    if (warm_src_.chute.kind != base_.chute.kind)
      throw bad_value(k.path("warm_design"), "'" + warm_src_.name + "'",
                      fmt::format("must be a {} chute, as the base design", design::to_string(base_.chute.kind)));
  }

  /// The state a warm-started candidate of operating point `point` starts
  /// from: the smooth baseline's (kept when this rank ran it) or the warm
  /// design's, run cold here when this rank has not run it yet.
  const SourceState& source_state(const OperatingPoint& op, std::size_t point, std::uint64_t seed) {
    const auto key = std::make_pair(seed, point);
    auto it = source_states_.find(key);
    if (it != source_states_.end()) return it->second;
    const design::DesignParams& src = warm_ == Warm::design ? warm_src_ : smooth_;
    const FidelitySettings fs = fid_.for_design(period_of(src));
    const std::string what = warm_ == Warm::design ? fmt::format("design {}'s stream", src.name.empty() ? "(unnamed)" : src.name)
                                                   : std::string("the smooth chute's stream");
    ChuteCaseResult r;
    try {
      r = run_chute_case(src, op, fs, seed);
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("the warm start's source ({}, seed {}) failed: {}", what, seed, e.what()));
    }
    return source_states_
        .emplace(key, SourceState{std::move(r.final_particles), fs.slice_width_m,
                                  fmt::format("{} at the end of its window (seed {})", what, seed)})
        .first->second;
  }

  /// One case of design p at operating point `point` (its index; 0 without
  /// [[objective.operating]]), cold or warm-started.
  ChuteCaseResult case_of(const design::DesignParams& p, const OperatingPoint& op, std::size_t point,
                          const FidelitySettings& f, std::uint64_t seed, bool baseline) {
    if (warm_ == Warm::none) return run_chute_case(p, op, f, seed);
    if (baseline) {
      ChuteCaseResult r = run_chute_case(p, op, f, seed);
      if (warm_ == Warm::smooth)
        source_states_[std::make_pair(seed, point)] = {
            std::move(r.final_particles), f.slice_width_m,
            fmt::format("the smooth chute's stream at the end of its window (seed {})", seed)};
      return r;
    }
    const SourceState& s = source_state(op, point, seed);
    WarmStart w;
    w.particles = &s.particles;
    w.resettle_s = resettle_s_;
    w.max_overlap_fraction = kWarmOverlapFraction;
    w.slice_width_m = s.slice_width_m;
    w.source = s.source;
    return run_chute_case(p, op, f, seed, {}, {}, &w);
  }

  opt::Evaluation run(const design::DesignParams& p, std::uint64_t seed, bool baseline) {
    const FidelitySettings f = fid_.for_design(period_of(p));
    if (is_life()) return run_life(p, seed, f);
    if (!points_.empty()) return run_points(p, seed, f, baseline);
    const ChuteCaseResult r = case_of(p, op_, 0, f, seed, baseline);
    opt::Evaluation e;
    const double v = wear_of(r);
    e.objective = v;
    e.throughput = r.outlet_rate_kg_s * r.scale_to_full;
    e.ok = std::isfinite(v) && v >= 0;
    if (!e.ok) e.error = "non-finite wear";
    e.extra = r.to_json();
    if (blockage_) {
      const BlockageCheck b = blocked(r, op_);
      e.constraints["blockage"] = b.g;
      if (b.reason) e.extra["constraint_reasons"]["blockage"] = *b.reason;
    }
    return e;
  }

  /// A robust objective: one case per operating point (same seed), wear
  /// aggregated, throughput (kg/s) the first point's, per-point numbers in
  /// extra.operating, the blockage constraint the worst point's.
  opt::Evaluation run_points(const design::DesignParams& p, std::uint64_t seed, const FidelitySettings& f,
                             bool baseline) {
    opt::Evaluation e;
    nlohmann::json pts = nlohmann::json::array();
    std::vector<double> wear;
    std::vector<std::string> why;
    double g = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < points_.size(); ++i) {
      const NamedPoint& pt = points_[i];
      const ChuteCaseResult r = case_of(p, pt.op, i, f, seed, baseline);
      const BlockageCheck b = blocked(r, pt.op);
      wear.push_back(wear_of(r));
      g = std::max(g, b.g);
      if (b.reason) why.push_back(pt.name + ": " + *b.reason);
      pts.push_back({{"name", pt.name},
                     {"feed_kg_s", pt.op.feed_kg_s},
                     {"wear", wear.back()},
                     {"throughput_kg_s", r.outlet_rate_kg_s * r.scale_to_full},
                     {"outlet_fraction", r.outlet_rate_kg_s * r.scale_to_full / pt.op.feed_kg_s},
                     {"holdup_kg", r.holdup_kg * r.scale_to_full},
                     {"exit_speed_m_s", r.curved_speed_out_m_s},
                     {"steady", r.steady},
                     {"blockage", b.reason ? nlohmann::json(*b.reason) : nlohmann::json(nullptr)},
                     {"case", r.to_json()}});
    }
    e.objective = opt::aggregate_values(wear, agg_, false);
    e.throughput = pts.front()["throughput_kg_s"].get<double>();
    e.ok = std::all_of(wear.begin(), wear.end(), [](double v) { return std::isfinite(v) && v >= 0; });
    if (!e.ok) e.error = "non-finite wear";
    e.extra = {{"operating", pts}, {"aggregate", opt::to_string(agg_)}};
    if (blockage_) {
      e.constraints["blockage"] = g;
      if (!why.empty()) e.extra["constraint_reasons"]["blockage"] = fmt::format("{}", fmt::join(why, "; "));
    }
    return e;
  }

  bool abrasive_;
  design::DesignParams base_, smooth_;
  OperatingPoint op_;
  Fidelity level_ = Fidelity::fast;
  std::string metric_;
  FidelitySpec fid_;
  std::vector<NamedPoint> points_;        ///< [[objective.operating]] (empty: the scenario's point)
  opt::Aggregate agg_ = opt::Aggregate::mean;
  bool blockage_ = false;
  double blockage_tol_ = 0.02;
  LifeSettings life_;
  double liner_m_ = 6e-3;
  /// Warm starts: the source stream's state per (seed, operating point).
  static constexpr double kWarmOverlapFraction = 0.05;  ///< wall overlaps above 5 % of r are removed
  Warm warm_ = Warm::none;
  design::DesignParams warm_src_;  ///< warm_start = "design": the source design
  double resettle_s_ = 0.05;
  std::map<std::pair<std::uint64_t, std::size_t>, SourceState> source_states_;
};

}  // namespace

void register_chute_objectives() {
  opt::register_objective({"chute:abrasive",
                           "DEM Archard wear of the S3 loading chute with a semi-ellipsoid texture (a0-d0)",
                           [](const opt::ObjectiveConfig& c) { return std::make_unique<ChuteEvaluator>(true, c); }});
  opt::register_objective({"chute:erosive",
                           "DEM impact wear of the S4 impact chute with a spike-ridge texture (e0-j0)",
                           [](const opt::ObjectiveConfig& c) { return std::make_unique<ChuteEvaluator>(false, c); }});
}

double holdup_growth(const ChuteCaseResult& r) {
  const auto& s = r.series;
  if (s.size() < 3) return 0.0;
  const double t_end = s.back().t, t0 = s.front().t;
  const double from = t_end - 0.25 * (t_end - t0);
  std::size_t first = s.size();
  while (first > 0 && s[first - 1].t >= from) --first;
  first = std::min(first, s.size() - 3);  // at least three samples
  const double n = static_cast<double>(s.size() - first);
  double mt = 0, mp = 0;
  for (std::size_t i = first; i < s.size(); ++i) {
    mt += s[i].t;
    mp += static_cast<double>(s[i].particles);
  }
  mt /= n;
  mp /= n;
  double stt = 0, stp = 0;
  for (std::size_t i = first; i < s.size(); ++i) {
    stt += (s[i].t - mt) * (s[i].t - mt);
    stp += (s[i].t - mt) * (static_cast<double>(s[i].particles) - mp);
  }
  if (stt <= 0 || mp <= 0) return 0.0;
  return stp / stt * (t_end - s[first].t) / mp;
}

BlockageCheck blockage_check(const ChuteCaseResult& r, double feed_kg_s, double tol) {
  BlockageCheck b;
  const double fraction = feed_kg_s > 0 ? r.outlet_rate_kg_s / feed_kg_s : 0.0;
  b.g = (1.0 - tol) - fraction;
  std::vector<std::string> why;
  if (!std::isfinite(fraction) || b.g > 0)
    why.push_back(fmt::format("outlet {:.4g} kg/s is {:.1f} % of the feed {:.4g} kg/s (below {:.1f} %)",
                              r.outlet_rate_kg_s, 100.0 * fraction, feed_kg_s, 100.0 * (1.0 - tol)));
  if (!std::isfinite(fraction)) b.g = 1.0;
  if (!r.steady) {
    const double growth = holdup_growth(r);
    b.g = std::max(b.g, growth - tol);
    if (growth > tol)
      why.push_back(fmt::format("not steady by the end of the cap and the hold-up still grows ({:+.1f} % over the "
                                "last quarter of the run, above {:.1f} %)",
                                100.0 * growth, 100.0 * tol));
  }
  if (!why.empty()) b.reason = fmt::format("{}", fmt::join(why, "; "));
  return b;
}

std::optional<std::string> blockage_reason(const ChuteCaseResult& r, double feed_kg_s, double tol) {
  return blockage_check(r, feed_kg_s, tol).reason;
}

}  // namespace bionicwear::studies
