#pragma once
// One chute wear evaluation: a design (chute + texture) under an operating
// point (SPEC §3 S3 / S4) at a fidelity level (DESIGN.md "fidelity
// ladder"), run in the DEM wear core.  This is the objective behind the
// studies (studies/study.hpp) and the optimiser's "chute:*" evaluators.
//
// Scenario reconstruction (the thesis's Figs. 2.17b, 2.19, 2.20 are not in
// the text; see docs/studies.md):
//  * S3 loading chute (abrasive): the ore stream falls almost vertically
//    (inlet (0.2, -5.33) m/s) onto the arc where its tangent is 28.36 deg
//    from vertical, from a factory box 0.1 m high just above that point,
//    across the chute (or slice) width; it slides along the arc of R1 and
//    leaves along the straight outlet.  Wear = Archard sliding wear (Eq.
//    5.7) with alpha = 3.0e-13 m^2/N.
//  * S4 impact hood (erosive): the stream comes along (4.92, -1.40), i.e.
//    15.9 deg below horizontal — the reading of the thesis's (4.92, 1.40)
//    that puts the impact on the concave face of the hood at beta = 8.71
//    deg (tangent 24.6 deg below horizontal), inside the default impact
//    zone — at 6.28 m/s, the speed of the head-pulley trajectory (Eq.
//    2.49) that gives the thesis's 37 N (Eq. 7.2); docs/studies.md.  The factory box sits 0.1 m before the impact point along the
//    stream.  Wear = E_c/eps_c + E_d/eps_d (Eq. 5.18-5.19) as a mass.
//
// Fidelity: `full` = thesis scale (whole chute width with side walls, thesis
// times and steps); `slice` = a periodic strip across the width holding
// whole texture periods, bottom only, feed scaled by width; `fast` = slice
// with reduced particle stiffness (shear moduli x stiffness_scale, time step
// scaled by stiffness_scale^(-2/5) like the Hertz contact time) and shorter
// windows.
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "design/design.hpp"
#include "mesher/wall_mesh.hpp"
#include "studies/fidelity.hpp"
#include "studies/operating.hpp"

namespace bionicwear::studies {

struct ZoneTotals {
  std::string name;
  double archard_m3 = 0;       ///< sliding wear volume over the window
  double cutting_j = 0, deformation_j = 0;
  double impact_mass_kg = 0;   ///< E_c/eps_c + E_d/eps_d over the window
  double area_m2 = 0;
  double normal_force_n = 0, tangential_force_n = 0;  ///< window-mean wall force on the zone (slice)
};

struct SeriesPoint {
  double t = 0;
  double archard_m3 = 0;       ///< cumulative, whole bottom
  double cutting_j = 0, deformation_j = 0;
  double outlet_kg = 0;        ///< cumulative mass through the outlet plane
  double fn_n = 0, ft_n = 0;   ///< instantaneous total wall normal / tangential force
  std::size_t particles = 0;
};

/// One reduced-step rerun of a case that blew up.
struct StepRetry {
  double dt_s;        ///< the step it blew up at
  std::string error;  ///< what the DEM reported
};

/// One particle of a case's state (metres, m/s, rad/s): what a warm start
/// continues from.
struct CaseParticle {
  std::array<double, 3> x{}, v{}, w{};
  double r = 0;
};

/// A case on a given wall (the life study's worn walls), optionally
/// continuing from a stored particle state (a warm start: the particles
/// where the last window left them).  Warm, the stream keeps flowing: the
/// factory feeds from t = 0 as usual, the particles settle on the new wall
/// for `resettle_s`, then the window of `FidelitySettings::window_length_s`
/// is measured (no steady-state search: the stream is steady already).
/// Without particles the case fills from empty as usual, on this wall.
/// A state from another design (the optimiser's evaluations start from the
/// smooth chute's stream, studies/warm_start.hpp) is laid onto this case's
/// slice width and wall first: `max_overlap_fraction` >= 0 removes the
/// particles the wall overlaps by more than that fraction of their radius
/// (or holds inside a texture element), `slice_width_m` > 0 names the slice
/// the state was simulated in.
struct WarmStart {
  const mesher::WallMesh* wall = nullptr;            ///< the wall (null: the design's own)
  const std::vector<CaseParticle>* particles = nullptr;  ///< null: fill from empty
  double resettle_s = 0.05;
  double max_overlap_fraction = -1;  ///< < 0: keep every particle (a worn wall moved by microns)
  double slice_width_m = 0;          ///< the state's slice (0: this case's width)
  std::string source = "previous epoch's particle state";  ///< what the state is, for the results
};

struct ChuteCaseResult {
  std::vector<ZoneTotals> zones;        ///< by zone (impact, curved, outlet, sides, texture -> by s)
  double window_s = 0;
  double window_begin_s = 0;            ///< the window actually used
  bool steady = true;                   ///< false: the steady test never passed before the cap
  double holdup_kg = 0;                 ///< window mean of the mass in the system (slice)
  /// Window mean stream speed along the bottom at the start / end of the
  /// curved-sliding zone (S3 zone 2; 0 without one): the entry speed for
  /// Roberts' model (docs/studies.md, "Zone 2 against Roberts").
  double curved_speed_in_m_s = 0, curved_speed_out_m_s = 0;
  double archard_m3 = 0;                ///< window, whole bottom
  double impact_mass_kg = 0;            ///< window, whole bottom
  double cutting_j = 0, deformation_j = 0;
  double outlet_rate_kg_s = 0;          ///< window mean
  double feed_rate_kg_s = 0;            ///< inserted mass rate (scaled to the slice)
  int feed_shortfalls = 0;              ///< feed intervals where the factory box was too crowded
  double mean_fn_n = 0, mean_ft_n = 0;  ///< window mean of total wall forces
  double max_depth_rate_m_s = 0;        ///< max wear-depth rate (binned along s), the liner's critical spot
  double scale_to_full = 1;             ///< full width / slice width (multiply rates by this)
  std::vector<SeriesPoint> series;
  mesher::WallMesh mesh;                ///< the wall
  std::vector<double> tri_wear_m3;      ///< per triangle, window (abrasive: Archard; erosive: impact volume)
  /// Per triangle over the window: Archard volume (m³), cutting and
  /// deformation energy (J): what a region's own material turns into wear.
  std::vector<double> tri_archard_m3, tri_cutting_j, tri_deformation_j;
  std::size_t max_particles = 0;
  /// Window means, sampled at every chunk end, of the DEM's per-step work:
  /// particles, pair-list entries and touching pairs, wall candidates
  /// (particle, triangle) and wall contacts (docs/benchmarks.md).
  struct Work {
    double particles = 0, pair_entries = 0, pair_contacts = 0, wall_candidates = 0, wall_contacts = 0;
  } work;
  std::int64_t steps = 0;
  double particle_steps = 0, wall_s = 0;
  /// Pair-list rebuilds, wall-candidate refreshes and insertions listed
  /// without a rebuild (the DEM's list work, docs/dem.md).
  std::int64_t rebuilds = 0, wall_refreshes = 0, list_inserts = 0, relists = 0, relisted = 0;
  std::uint64_t seed = 0;
  double simulated_time_s = 0;          ///< DEM time simulated (a warm start: re-settle + window)
  bool warm_start = false;              ///< continued from a stored particle state
  std::string warm_source;              ///< WarmStart::source
  std::size_t warm_dropped = 0;         ///< particles of the state left out: overlapping the wall or, at the slice's cut, a neighbour
  std::vector<CaseParticle> final_particles;  ///< the state at the end (for the next warm start)
  double dt_s = 0;                      ///< the DEM step of the run kept
  std::vector<StepRetry> step_retries;  ///< the runs that blew up before it (reduced-step reruns)
  nlohmann::json to_json() const;       ///< without series and per-triangle data
  /// Inverse of to_json() for the scalar results (series, mesh and
  /// per-triangle data stay empty).
  static ChuteCaseResult from_json(const nlohmann::json& j);
};

/// The steady-state test of a chute run (FidelitySettings::steady_auto):
/// fed samples of (time, cumulative mass fed, cumulative outlet mass,
/// hold-up) in time order, it reports steady when, against the latest
/// sample at least `span_s` older, the outlet carried >= (1 - tol) x the
/// mass fed in between and the hold-up changed by at most tol x the
/// hold-up.  (Against the mass actually fed: a factory that falls short is
/// reported on its own, `feed_shortfalls`.)
class SteadyDetector {
 public:
  SteadyDetector(double span_s, double tol) : span_(span_s), tol_(tol) {}
  bool add(double t, double fed_kg, double outlet_kg, double holdup_kg);

 private:
  struct Sample {
    double t, fed, outlet, holdup;
  };
  double span_, tol_;
  std::vector<Sample> samples_;
};

/// (s, w) of the centroid of triangle t from mesh.surface_coords (metres).
/// @pre mesh.surface_coords is filled (mesher::build_wall_mesh does).
std::array<double, 2> triangle_sw(const mesher::WallMesh& mesh, std::size_t t);

/// Called now and then with (simulated time, total time, particles).
using CaseProgress = std::function<void(double, double, std::size_t)>;
/// Called before each reduced-step rerun with the failed run and the next step.
using CaseRetryLog = std::function<void(const StepRetry&, double)>;

/// Runs `run(f)`; if the DEM blows up (SimulationError: overlap above half a
/// radius, speed above the limit), reruns with the step times `factor`, at
/// most `max_retries` times, and rethrows the last error after that.  At
/// `fast` the step is sized for the impacts at 1/100 stiffness; a small
/// particle squeezed hard in a texture pocket can exceed its stability limit
/// (docs/studies.md "Reduced-step reruns").  The result carries the step of
/// the run kept (`dt_s`) and the runs that failed (`step_retries`).  Bad
/// input (InputError) is never retried.
constexpr int kStepRetries = 2;        ///< reduced-step reruns of a case that blew up
constexpr double kStepRetryFactor = 0.7;  ///< step factor of each rerun
ChuteCaseResult run_with_step_retries(ChuteScenario scenario, const FidelitySettings& f,
                                      const std::function<ChuteCaseResult(const FidelitySettings&)>& run,
                                      int max_retries = kStepRetries, double factor = kStepRetryFactor,
                                      const CaseRetryLog& on_retry = {});

/// Runs one evaluation, with the reduced-step reruns above (so a study's
/// case and an optimiser's evaluation of the same design agree).  Throws
/// InputError for settings that do not fit the design, SimulationError when
/// the last rerun blows up too.
ChuteCaseResult run_chute_case(const design::DesignParams& design, const OperatingPoint& op,
                               const FidelitySettings& fid, std::uint64_t seed,
                               const CaseProgress& progress = {}, const CaseRetryLog& on_retry = {},
                               const WarmStart* warm = nullptr);

}  // namespace bionicwear::studies
