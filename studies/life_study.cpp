// `bionicwear life`: every design's chain of epochs on the DEM
// (studies/life.hpp), run side by side, then the summary, the report and
// its plots.

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>

#include <fmt/format.h>

#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/gnuplot.hpp"
#include "util/metadata.hpp"
#include "mesher/mesher.hpp"
#include "studies/case_pool.hpp"
#include "studies/life.hpp"

namespace bionicwear::studies {
namespace fs = std::filesystem;

namespace {

constexpr double kHour = 3600.0;

/// The rate of `r` at service time t (h), holding each epoch's rate over
/// its length; NaN past the chain's end.
double rate_at(const LifeResult& r, double t) {
  for (const auto& e : r.epochs)
    if (t >= e.service_hours - 1e-12 && t < e.service_hours + e.duration_hours) return e.wear_rate_m3_s;
  return std::nan("");
}

double chain_end(const LifeResult& r) {
  return r.epochs.empty() ? 0.0 : r.epochs.back().service_hours + r.epochs.back().duration_hours;
}

/// ∫ rate dt (m³) over [0, t1] h.
double wear_until(const LifeResult& r, double t1) {
  double w = 0;
  for (const auto& e : r.epochs) {
    const double a = e.service_hours, b = std::min(t1, e.service_hours + e.duration_hours);
    if (b > a) w += e.wear_rate_m3_s * (b - a) * kHour;
  }
  return w;
}

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

void write_pvd(const fs::path& dir, const LifeResult& r) {
  std::string x = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n";
  for (const auto& e : r.epochs)
    x += fmt::format("    <DataSet timestep=\"{:.6g}\" file=\"epoch_{:03d}/wall.vtp\"/>\n",
                     e.service_hours + e.duration_hours, e.epoch);
  x += "  </Collection>\n</VTKFile>\n";
  write_file_atomic(dir / "wear.pvd", x);
}

void write_plots(const fs::path& out, double liner_m, const std::vector<LifeResult>& results,
                 const nlohmann::json& summary, std::vector<std::string>& warnings) {
  // One series file per design: hours, rate, reduction, thinnest, texture min/mean.
  std::string gp = "set terminal pngcairo size 1000,620 font 'DejaVu Sans,12' noenhanced\nset grid\nset key outside right\n"
                   "set datafile separator ','\nset datafile missing 'nan'\n";
  std::string thick, red, tex;
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k];
    std::string csv = "service_hours,wear_rate_m3_s,reduction_percent,min_remaining_mm,texture_min_mm,texture_mean_mm\n";
    const auto& epochs = summary["designs"][r.name]["epochs"];
    for (std::size_t i = 0; i < r.epochs.size(); ++i) {
      const auto& e = r.epochs[i];
      const auto& j = epochs[i];
      auto f = [](const nlohmann::json& v, double scale) {
        return v.is_number() ? fmt::format("{:.6g}", v.get<double>() * scale) : std::string("nan");
      };
      // Each epoch as a step: its start and its end.
      for (double t : {e.service_hours, e.service_hours + e.duration_hours})
        csv += fmt::format("{:.6g},{:.6g},{},{:.6g},{},{}\n", t, e.wear_rate_m3_s, f(j["reduction_percent"], 1.0),
                           (t > e.service_hours ? e.min_remaining_m
                            : i > 0           ? r.epochs[i - 1].min_remaining_m
                                              : liner_m) *
                               1e3,
                           f(j["texture_height_min_m"], 1e3), f(j["texture_height_mean_m"], 1e3));
    }
    write_file_atomic(out / "plots" / (r.name + ".csv"), csv);
    const std::string file = "'plots/" + r.name + ".csv'";
    thick += fmt::format("{}{} using 1:4 with lines lw 2 title '{}'", thick.empty() ? "" : ", ", file, r.name);
    if (k > 0) {
      red += fmt::format("{}{} using 1:3 with lines lw 2 title '{}'", red.empty() ? "" : ", ", file, r.name);
      tex += fmt::format("{}{} using 1:5 with lines lw 2 title '{} min', {} using 1:6 with lines dt 2 lw 2 title '{} "
                         "mean'",
                         tex.empty() ? "" : ", ", file, r.name, file, r.name);
    }
  }
  gp += "set output 'thickness_vs_hours.png'\nset title 'Thinnest remaining liner'\nset xlabel 'service time (h)'\n"
        "set ylabel 'remaining thickness (mm)'\nset yrange [0:*]\nplot " + thick + "\n";
  if (!red.empty())
    gp += "set output 'reduction_vs_hours.png'\nset title 'Wear reduction against smooth at the same service time'\n"
          "set ylabel 'reduction (%)'\nset yrange [*:*]\nplot " + red + "\n";
  if (!tex.empty())
    gp += "set output 'texture_height_vs_hours.png'\nset title 'Texture elements: remaining height'\n"
          "set ylabel 'height (mm)'\nset yrange [0:*]\nplot " + tex + "\n";
  // Depth maps of the last epoch: binned depth, colour clipped at the 99th percentile.
  for (const auto& r : results) {
    if (r.epochs.empty()) continue;
    const fs::path csv = out / "designs" / r.name / fmt::format("epoch_{:03d}", r.epochs.back().epoch) / "depth_map.csv";
    std::vector<double> depths;
    {
      std::ifstream in(csv);
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) depths.push_back(std::stod(line.substr(line.rfind(',') + 1)));
    }
    std::sort(depths.begin(), depths.end());
    const double top = depths.empty() ? 1.0 : std::max(1e-6, depths[static_cast<std::size_t>(0.99 * (depths.size() - 1))]);
    gp += fmt::format("set output 'depth_map_{0}.png'\nset title '{0}: wear depth after {1:.0f} h (colour clipped at the "
                      "99th percentile, {2:.3g} mm)'\nset xlabel 's along the flow (mm)'\nset ylabel 'w across (mm)'\n"
                      "set cblabel 'depth (mm)'\nset cbrange [0:{2:.6g}]\nset xrange [*:*]\nset yrange [*:*]\nset autoscale xfix\n"
                      "set autoscale yfix\nset palette rgb 33,13,10\n"
                      "plot '{3}' skip 1 using 1:2:3 with image notitle\nunset cbrange\n",
                      r.name, chain_end(r), top, fs::relative(csv, out).string());
  }
  std::string warn;
  if (!run_gnuplot_script(out, "plots.gp", gp, &warn)) warnings.push_back(warn);
}

std::string report_md(const LifeSpec& s, const std::vector<LifeResult>& results, const nlohmann::json& summary) {
  std::string md = fmt::format("# Service life: {}\n\n", s.study.name);
  md += fmt::format("bionicwear {}, seed {}, fidelity {}, liner {:g} mm.  Each epoch measures the wear of the current "
                    "(worn) geometry over a DEM window, holds that rate while the deepest point loses at most {:g} of "
                    "the lowest standing texture element's height ({:g} mm on a smooth wall), and moves the liner's "
                    "surface inwards by the depth.  Rates are for the whole chute.\n\n",
                    model_version(), s.study.seeds.front(), to_string(s.study.fidelity), s.study.liner_thickness_m * 1e3,
                    s.life.max_depth_step_fraction, s.life.smooth_step_length_m * 1e3);
  md += "| design | texture material | epochs | life (h) | life ratio | wear reduction over the smooth life |\n"
        "|---|---|---|---|---|---|\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k];
    const auto& d = s.designs[k];
    const auto ratio = summary["life_ratio"].value(r.name, nlohmann::json(nullptr));
    const auto red = summary["reduction_over_life_percent"].value(r.name, nlohmann::json(nullptr));
    md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", r.name,
                      d.texture_material ? d.texture_material->name : std::string("plate"), r.epochs.size(),
                      r.life_hours ? fmt::format("{:.0f}", *r.life_hours) : "not reached",
                      k == 0 ? "1 (reference)" : ratio.is_number() ? fmt::format("{:.2f}", ratio.get<double>()) : "–",
                      k == 0 ? "–" : red.is_number() ? fmt::format("{:.1f} %", red.get<double>()) : "–");
  }
  md += "\nLife is the service time until the liner first wears through anywhere; the life ratio is bionic / smooth; "
        "the reduction over the smooth life compares the wear volume of the two up to the smooth liner's life (or the "
        "span both were simulated).\n\n![reduction](reduction_vs_hours.png)\n![thickness](thickness_vs_hours.png)\n"
        "![texture](texture_height_vs_hours.png)\n\n";
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k];
    md += fmt::format("## {}\n\n![depth map](depth_map_{}.png)\n\n", r.name, r.name);
    md += "| epoch | from (h) | for (h) | wear rate (m³/s) | reduction | texture min / mean (mm) | standing | max depth (mm) "
          "| thinnest (mm) | removed / booked |\n|---|---|---|---|---|---|---|---|---|---|\n";
    const auto& ej = summary["designs"][r.name]["epochs"];
    for (std::size_t i = 0; i < r.epochs.size(); ++i) {
      const auto& e = r.epochs[i];
      const auto& red = ej[i]["reduction_percent"];
      md += fmt::format("| {} | {:.1f} | {:.1f} | {:.3e} | {} | {} | {} | {:.3f} | {:.2f} | {:.4f}{} |\n", e.epoch,
                        e.service_hours, e.duration_hours, e.wear_rate_m3_s,
                        red.is_number() ? fmt::format("{:.1f} %", red.get<double>()) : "–",
                        e.texture_height_min_m ? fmt::format("{:.2f} / {:.2f}", *e.texture_height_min_m * 1e3,
                                                             *e.texture_height_mean_m * 1e3)
                                               : "–",
                        e.texture_height_min_m ? std::to_string(e.elements_standing) : "–", e.max_depth_m * 1e3,
                        e.min_remaining_m * 1e3, e.booked_volume_m3 > 0 ? e.removed_volume_m3 / e.booked_volume_m3 : 0.0,
                        e.worn_through ? " (worn through)" : "");
    }
    md += "\n";
  }
  md += "Files: `designs/NAME/epoch_KKK/` holds each epoch's worn liner (`worn.stl`, millimetres, closed and checked), "
        "the wall with its depth (`wall.vtp`; `designs/NAME/wear.pvd` plays the series in ParaView), the binned depth "
        "map (`depth_map.csv`) and the state a rerun continues from.  `removed / booked` is the volume the liner lost "
        "over the Archard (or impact) volume booked in the epoch: 1 within a few 0.1 %.\n";
  return md;
}

}  // namespace

mesher::WallMesh liner_solid(const design::DesignParams& params, double liner_m, const FidelitySettings& f) {
  design::DesignParams p = params;
  p.chute.thickness_m = liner_m;
  mesher::MeshOptions mo;
  mo.max_edge_m = f.max_edge_m;
  mo.chord_error_m = f.chord_error_m;
  mo.thesis_like_coarse = f.thesis_like_coarse;
  if (f.slice_width_m > 0) mo.slice_width_m = f.slice_width_m;
  else mo.solid_include_sides = true;  // the DEM wall of a full chute has its sides
  const design::Design dd = design::build_design(p);
  mesher::WallMesh solid = mesher::build_solid(dd, mo);
  const mesher::SolidCheck chk = mesher::check_solid(solid);
  if (!chk.ok()) throw SimulationError(fmt::format("{}: the liner solid failed its checks: {}", p.name, chk.problem));
  return solid;
}

mesher::WallMesh life_solid(const LifeSpec& s, const LifeDesign& d) {
  design::DesignParams p = d.params;
  p.chute.thickness_m = s.study.liner_thickness_m;
  return liner_solid(p, s.study.liner_thickness_m, resolve_fidelity(s.study, s.study.fidelity, p));
}

EpochModel dem_epoch_model(const design::DesignParams& p, const OperatingPoint& op, const FidelitySettings& fid,
                           std::uint64_t seed, double resettle_s, const WallMaterial& plate,
                           const std::optional<WallMaterial>& texture_material) {
  return [=](const mesher::WallMesh& wall, const std::vector<CaseParticle>* parts, int) {
    const WarmStart ws{&wall, parts, resettle_s};
    ChuteCaseResult r = run_chute_case(p, op, fid, seed, {}, {}, &ws);
    const bool abrasive = op.scenario == ChuteScenario::s3_loading;
    const auto tex = static_cast<mesher::ZoneId>(design::Zone::texture);
    EpochWear ew;
    ew.window_s = r.window_s;
    ew.scale_to_full = r.scale_to_full;
    ew.particles = std::move(r.final_particles);
    ew.tri_volume_m3.resize(r.tri_archard_m3.size());
    for (std::size_t j = 0; j < ew.tri_volume_m3.size(); ++j) {
      const WallMaterial& m = wall.zone[j] == tex && texture_material ? *texture_material : plate;
      ew.tri_volume_m3[j] = abrasive ? r.tri_archard_m3[j] * m.alpha_m2_n / op.alpha_m2_n
                                     : (r.tri_cutting_j[j] / m.eps_c_j_kg + r.tri_deformation_j[j] / m.eps_d_j_kg) /
                                           m.density_kg_m3;
    }
    ew.case_result = r.to_json();
    return ew;
  };
}

nlohmann::json life_summary(const LifeSpec& s, const std::vector<LifeResult>& results) {
  nlohmann::json designs = nlohmann::json::object(), ratio = nlohmann::json::object(),
                 over = nlohmann::json::object(), over_hours = nlohmann::json::object();
  const LifeResult& smooth = results.front();
  for (std::size_t k = 0; k < results.size(); ++k) {
    const auto& r = results[k];
    nlohmann::json epochs = nlohmann::json::array();
    for (const auto& e : r.epochs) {
      nlohmann::json j = e.to_json();
      if (k > 0) {
        const double rs = rate_at(smooth, e.service_hours);
        j["reduction_percent"] = num(100.0 * (1.0 - e.wear_rate_m3_s / rs));
      }
      epochs.push_back(j);
    }
    designs[r.name] = {{"life_hours", r.life_hours ? nlohmann::json(*r.life_hours) : nlohmann::json(nullptr)},
                       {"texture_material", s.designs[k].texture_material ? nlohmann::json(s.designs[k].texture_material->name)
                                                                          : nlohmann::json(nullptr)},
                       {"simulated_hours", chain_end(r)},
                       {"epochs", epochs}};
    if (k == 0) continue;
    ratio[r.name] = r.life_hours && smooth.life_hours ? nlohmann::json(*r.life_hours / *smooth.life_hours)
                                                      : nlohmann::json(nullptr);
    const double span = std::min(smooth.life_hours ? *smooth.life_hours : chain_end(smooth), chain_end(r));
    const double ws = wear_until(smooth, span), wb = wear_until(r, span);
    over[r.name] = span > 0 && ws > 0 ? num(100.0 * (1.0 - wb / ws)) : nlohmann::json(nullptr);
    over_hours[r.name] = span;
  }
  return {{"study", s.study.name},
          {"version", model_version()},
          {"model_version", model_version()},
          {"seed", s.study.seeds.front()},
          {"fidelity", to_string(s.study.fidelity)},
          {"designs", designs},
          {"life_ratio", ratio},
          {"reduction_over_life_percent", over},
          {"reduction_over_life_hours", over_hours},
          {"resolved", s.resolved},
          {"metadata", run_metadata()}};
}

nlohmann::json run_life_study(const LifeSpec& s, const fs::path& out, const LifeOptions& opts) {
  const int max_epochs = opts.max_epochs > 0 ? opts.max_epochs : s.life.max_epochs;
  const std::uint64_t seed = s.study.seeds.front();
  const std::size_t n = s.designs.size();
  const int jobs = study_jobs(opts.jobs, static_cast<int>(n));
  std::mutex log_mu;
  auto log = [&](const std::string& line) {
    if (opts.quiet) return;
    std::lock_guard<std::mutex> lock(log_mu);
    fmt::print(stderr, "life: {}\n", line);
  };
  std::vector<LifeResult> results(n);
  const std::exception_ptr error = run_case_pool(n, jobs, [&](std::size_t i, const ThreadShare&) {
    const LifeDesign& d = s.designs[i];
    design::DesignParams p = d.params;
    p.chute.thickness_m = s.study.liner_thickness_m;
    const EpochModel model = dem_epoch_model(p, s.study.op, resolve_fidelity(s.study, s.study.fidelity, p), seed,
                                             s.life.resettle_s, s.plate, d.texture_material);
    const mesher::WallMesh solid = life_solid(s, d);
    results[i] = run_life_chain(d, s.life, solid, s.study.liner_thickness_m, model, out, max_epochs, log);
    write_pvd(out / "designs" / d.name, results[i]);
  });
  if (error) std::rethrow_exception(error);
  nlohmann::json summary = life_summary(s, results);
  std::vector<std::string> warnings;
  write_plots(out, s.study.liner_thickness_m, results, summary, warnings);
  summary["warnings"] = warnings;
  write_file_atomic(out / "report.md", report_md(s, results, summary));
  write_file_atomic(out / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace bionicwear::studies
