#pragma once
// Service life: a design judged over its liner's life, with the geometry
// worn by its own wear (`bionicwear life`, docs/studies.md "Service life").
//
// Per design, epochs of:
//   DEM window at steady flow (epoch 0 fills the chute; later epochs warm-
//   start from the last epoch's particles on the worn wall, re-settle,
//   measure) → per-triangle wear with each region's own material → depth
//   rate, smoothed over `smoothing_radius` → epoch length from the depth-step
//   rule → the liner's top vertices moved inwards by their depth (the DEM
//   wall is the top of the closed liner solid: one mesh, the same triangles
//   every epoch) → the next window;
// until the liner wears through anywhere, or the set service time.
//
// Depth-step rule: the largest depth change in one epoch is at most
// `max_depth_step_fraction` of the smallest texture element height still
// standing (an element counts as gone below `standing_fraction` of its
// height), or of `smooth_step_length` once none stands / on a smooth wall.
// Within an epoch the depth rate is held, so a point wears through at
// remaining / rate; the epoch ends there if that comes first.
//
// Every finished epoch is on disk (geometry, accumulated depth, particles,
// results); a killed run continues from the last finished epoch and ends
// with the same results.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mesher/wall_mesh.hpp"
#include "studies/chute_case.hpp"
#include "studies/study.hpp"

namespace bionicwear::studies {

/// A wall material a region may carry (thesis ch. 8, rec. 5): the wear it
/// books is the DEM's energies and Archard sums with these coefficients.
struct WallMaterial {
  std::string name;
  double alpha_m2_n = 3.0e-13;
  double eps_c_j_kg = 1.3e7, eps_d_j_kg = 2.8e7;
  double density_kg_m3 = 7932;
};

struct LifeSettings {
  double max_depth_step_fraction = 0.25;  ///< (0, 1]
  double smooth_step_length_m = 1e-3;     ///< the depth-step length on a smooth wall
  double service_hours = 0;               ///< stop at this service time (0: at wear-through only)
  int max_epochs = 60;
  double resettle_s = 0.05;               ///< warm start: settle on the new wall before the window
  double standing_fraction = 0.1;         ///< an element below this share of its height is worn away
  double smoothing_radius_m = 0;          ///< depth-rate smoothing; 0: 1.5 x the mean edge
};

struct LifeDesign {
  std::string name;
  design::DesignParams params;
  std::optional<WallMaterial> texture_material;  ///< the elements' own material
};

struct LifeSpec {
  StudySpec study;            ///< [study], [operating], [fidelity] as in `study`
  LifeSettings life;
  WallMaterial plate;         ///< the plate's material (the operating point's steel and coefficients)
  std::vector<LifeDesign> designs;  ///< the smooth reference first
  nlohmann::json resolved;
};

/// Reads a life study file (a compare study plus [life] and [materials]);
/// every rule broken is an InputError naming the key, the value and the rule.
LifeSpec load_life_study(const std::filesystem::path& path, const std::optional<Fidelity>& fidelity_override = {});
LifeSpec life_from_toml_text(const std::string& text, const std::filesystem::path& base_dir, const std::string& source,
                             const std::optional<Fidelity>& fidelity_override = {});

/// What one epoch's DEM window measured.
struct EpochWear {
  std::vector<double> tri_volume_m3;  ///< per wall triangle over the window, each region's own material
  double window_s = 0;
  double scale_to_full = 1;           ///< slice -> whole chute
  std::vector<CaseParticle> particles;  ///< the state at the end (the next epoch starts from it)
  nlohmann::json case_result;         ///< the chute case's scalar results
};
/// Evaluates one epoch on `wall` (from `particles` when given).
using EpochModel =
    std::function<EpochWear(const mesher::WallMesh& wall, const std::vector<CaseParticle>* particles, int epoch)>;

/// One epoch of a design's life.
struct EpochRecord {
  int epoch = 0;
  double service_hours = 0;     ///< at the epoch's start
  double duration_hours = 0;    ///< the epoch's length
  double wear_rate_m3_s = 0;    ///< whole chute, at this epoch's geometry
  double max_depth_rate_m_s = 0;
  std::optional<double> texture_height_min_m, texture_height_mean_m;  ///< null: no texture
  int elements_standing = 0;
  double step_reference_m = 0;  ///< the height the depth-step rule used (lowest standing element, or the smooth length)
  double max_depth_m = 0;       ///< accumulated, after the epoch
  double min_remaining_m = 0;   ///< thinnest remaining liner after the epoch
  double removed_volume_m3 = 0; ///< from the solid (slice), this epoch
  double booked_volume_m3 = 0;  ///< Σ A d booked (slice), this epoch
  /// Factor on the vertex drops that makes the liner lose the booked volume
  /// (the least-drop rule loses a little at concave edges; 1 = none needed).
  double volume_correction = 1;
  bool worn_through = false;
  std::string stl;              ///< the worn liner after the epoch (relative to the output folder)
  nlohmann::json case_result;
  nlohmann::json to_json() const;
  static EpochRecord from_json(const nlohmann::json& j);
};

struct LifeResult {
  std::string name;
  std::vector<EpochRecord> epochs;
  std::optional<double> life_hours;  ///< first wear-through (null: not reached)
  bool has_texture = false;
};

struct LifeOptions {
  int max_epochs = 0;     ///< 0: the study's life.max_epochs
  bool quiet = false;
  int jobs = 0;           ///< designs side by side; 0: one per core
};

/// The life loop of one design over `model`: writes its epochs under
/// out/designs/NAME/ and resumes from the last finished one.  `liner_m` is
/// the plate thickness (wear-through when the accumulated depth exceeds it
/// plus the local texture height).
LifeResult run_life_chain(const LifeDesign& d, const LifeSettings& life, const mesher::WallMesh& solid, double liner_m,
                          const EpochModel& model, const std::filesystem::path& out, int max_epochs,
                          const std::function<void(const std::string&)>& log = {});

/// The closed liner solid a design's life runs on (the DEM wall is its
/// top): the design with a plate `liner_m` thick, meshed as the case `f`
/// meshes its wall (slice or full width with sides).  Checked.
mesher::WallMesh liner_solid(const design::DesignParams& p, double liner_m, const FidelitySettings& f);
mesher::WallMesh life_solid(const LifeSpec& s, const LifeDesign& d);

/// The DEM as an EpochModel: chute cases of `p` on the given wall (warm
/// after the first epoch), each region's wear booked with its material.
EpochModel dem_epoch_model(const design::DesignParams& p, const OperatingPoint& op, const FidelitySettings& fid,
                           std::uint64_t seed, double resettle_s, const WallMaterial& plate,
                           const std::optional<WallMaterial>& texture_material);

/// Runs every design of `s` and writes summary.json, report.md and plots.
nlohmann::json run_life_study(const LifeSpec& s, const std::filesystem::path& out, const LifeOptions& opts);

/// The top-level summary from the designs' results (smooth first).
nlohmann::json life_summary(const LifeSpec& s, const std::vector<LifeResult>& results);

}  // namespace bionicwear::studies
