#pragma once
// Bionic textures in the chute's (s, w, n) frame (SPEC §2): the abrasive
// semi-ellipsoid convex field (a0–d0) and the erosive spike-ridge field
// (e0–j0).  Geometry as mathematics: a bump list and a height field
// h(s, w) (metres along the bottom normal n).  SI inside; the thesis values
// (mm) are the defaults.
#include <cstddef>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

namespace bionicwear::design {

/// One texture element.  Local frame: u along (cos angle, sin angle) in
/// (s, w), v along (-sin angle, cos angle).
struct Bump {
  enum class Shape { ellipsoid, cone, ridge };
  Shape shape = Shape::ellipsoid;
  double s = 0, w = 0;  ///< centre (m)
  /// ellipsoid/cone: semi-axis along u (a), along v (b), height (c).
  /// ridge: half-width across the ridge along u (a = i0/2), half-length of
  /// the axis segment along v without the end caps (b), height (c = j0).
  double a = 0, b = 0, c = 0;
  double angle_rad = 0;
  bool capped = true;  ///< ridge: rounded ends (false: cut at a periodic border)

  /// Height above the base surface at (s, w), 0 outside the footprint.
  double height(double s, double w) const;
  /// Local coordinates of (s, w).
  void local(double s, double w, double& u, double& v) const;
  /// Inverse of local().
  void global(double u, double v, double& s, double& w) const;
  /// Exact volume (m³): ellipsoid 2/3 π a b c, cone 1/3 π a b c, ridge
  /// π/2 a c · 2b (+ 2/3 π a² c for the two caps).
  double volume() const;
  /// Exact footprint area (m²).
  double footprint_area() const;
  /// Axis-aligned bounds of the footprint in (s, w).
  void bounds(double& s_lo, double& s_hi, double& w_lo, double& w_hi) const;
  /// Is (s, w) inside the footprint dilated by `margin` (m)?
  bool near(double s, double w, double margin) const;
};

enum class TextureModel { none, abrasive, erosive };
std::string to_string(TextureModel m);

/// Abrasive model (thesis Fig. 3.16 / 6.5, Table 6.9; SPEC §2).  Defaults:
/// group 2.  The reading "a0 along the flow, b0 across and height" is the
/// default; any three semi-axes may be given (height_m).
struct AbrasiveParams {
  double a0_m = 0.003;     ///< semi-axis along the flow (s); groups 2, 3, 4, 5 mm
  double b0_m = 0.002;     ///< semi-axis across the flow (w); groups 1.5, 2, 2.5, 3 mm
  double c0_m = 0.040;     ///< row spacing along the flow; groups 30, 40, 50, 60 mm
  double d0_m = 0.030;     ///< spacing within a row (across); groups 25, 30, 35, 40 mm
  double height_m = 0.0;   ///< semi-axis along n; 0 = b0 (the thesis reading)
  double angle_deg = 0.0;  ///< rotation of the a0 axis from the flow direction towards +w
  bool staggered = true;   ///< every second row shifted by d0/2 (parallelogram arrangement)
  double height() const { return height_m > 0 ? height_m : b0_m; }
};

/// Erosive model (thesis Fig. 7.4a, Table 7.3; SPEC §2).  Defaults: group 2.
struct ErosiveParams {
  enum class SpikeShape { dome, cone };
  double e0_m = 0.0015;    ///< spike radius; groups 1.25, 1.5, 1.75, 2.0 mm
  double f0_m = 0.007;     ///< spike/spike distance across the flow; 6, 7, 8, 9 mm
  double g0_m = 0.007;     ///< spike/spike distance along the flow; 6, 7, 8, 9 mm
  double h0_m = 0.018;     ///< ridge/ridge distance (centre to centre, along the flow); 16, 18, 20, 22 mm
  double i0_m = 0.0035;    ///< ridge width (base of the semi-elliptical cross-section); 3.0–4.5 mm
  double j0_m = 0.0035;    ///< ridge height; 3.0–4.5 mm
  SpikeShape spike_shape = SpikeShape::dome;
  double spike_height_m = 0.0;   ///< 0 = e0 (hemispherical dome / cone as high as wide/2)
  double ridge_angle_deg = 0.0;  ///< angle between the ridges and the cross-flow direction w (0 = transverse)
  double spike_height() const { return spike_height_m > 0 ? spike_height_m : e0_m; }
};

struct TextureParams {
  TextureModel model = TextureModel::none;
  AbrasiveParams abrasive;
  ErosiveParams erosive;
  /// Where the texture goes: "default" (abrasive: "arc", erosive: "impact"),
  /// "arc" (whole curved bottom), "impact", "curved", "outlet", "bottom"
  /// (whole bottom), or "custom" (s_start_m .. s_end_m).
  std::string region = "default";
  double s_start_m = 0.0, s_end_m = 0.0;  ///< custom region along s
  double width_m = 0.0;                   ///< region width across (centred); 0 = the bottom width
  double margin_m = 0.0005;               ///< clearance between bumps and the region border
  bool enforce_rules = true;              ///< the SPEC §2 design rules (switch off to explore)
  bool allow_overlap = false;             ///< permit overlapping bumps (height field = max)
  /// Wall material of the texture elements, by name (a hardfacing, say);
  /// empty: the plate's own.  The life study defines the names
  /// ([materials.NAME]: alpha, eps_c, eps_d, density) and books the
  /// elements' wear with them (thesis ch. 8, recommendation 5).
  std::string material;
  double d50_m = 0.003;                   ///< median particle size for the rules
};

/// Parameter checks that always apply (finite, > 0) and, when
/// enforce_rules, the SPEC §2 design rules; plus the no-overlap check of the
/// spacing unless allow_overlap.  Throws InputError "KEY = VALUE: rule ...".
void validate(const TextureParams& p);

/// One SPEC §2 design rule of a texture as data for the optimiser: a name
/// (the rule and why it holds) and a linear inequality over the design
/// parameters the optimiser varies (parameter_names(), file units: mm),
/// every other parameter replaced by its value, e.g. "b0 <= 3".  The same
/// rule validate() checks when enforce_rules is on (strict inequalities are
/// enforced by the optimiser in their closure).
struct DesignRule {
  std::string name;        ///< e.g. "a0 >= b0 (particles can pass)"
  std::string expression;  ///< e.g. "a0 >= b0", "h0 - i0 >= 3"
  /// The inequality as  sum coef * x  OP  constant, OP one of >=, >, <=, <.
  std::map<std::string, double> coef;
  std::string op;
  double constant = 0;
  /// True when the rule holds at x (every variable of coef in x).
  bool holds(const std::map<std::string, double>& x) const;
};

/// The design rules of the texture of `p` (its model; none for a smooth
/// chute or when enforce_rules is off) over `variables`: a rule none of whose
/// parameters varies is left out (it holds or fails for every candidate
/// alike, and building the design checks it).
std::vector<DesignRule> texture_rules(const TextureParams& p, const std::vector<std::string>& variables);

/// Rectangle of application in (s, w).  periodic_w: the w borders are the
/// periodic borders of a slice (bumps are phased so none straddles them;
/// ridges run through them uncapped).
struct Region {
  double s0 = 0, s1 = 0, w0 = 0, w1 = 0;
  bool periodic_w = false;
  double area() const { return (s1 - s0) * (w1 - w0); }
};

struct TextureStats {
  std::size_t bumps = 0, spikes = 0, ridges = 0, convexes = 0;
  double region_area_m2 = 0;
  double textured_area_m2 = 0;   ///< sum of footprints
  double area_fraction = 0;      ///< textured / region
  double added_volume_m3 = 0;    ///< sum of exact bump volumes
  double max_height_m = 0;
};

/// A laid-out texture: bump list + fast height-field queries.
class Texture {
 public:
  Texture() = default;
  Texture(std::vector<Bump> bumps, Region region);

  const std::vector<Bump>& bumps() const { return bumps_; }
  const Region& region() const { return region_; }
  bool empty() const { return bumps_.empty(); }
  /// Height h(s, w) >= 0 (m): max over the bumps at (s, w).  O(1) average.
  double height(double s, double w) const;
  /// Index of a bump whose footprint contains (s, w) dilated by margin, or -1.
  long bump_near(double s, double w, double margin) const;
  /// Indices of bumps whose bounds intersect [s_lo, s_hi] x [w_lo, w_hi].
  std::vector<std::size_t> bumps_in(double s_lo, double s_hi, double w_lo, double w_hi) const;
  /// Indices of the bumps whose bounds may contain (s, w) (grid cell), possibly empty.
  const std::vector<std::size_t>& candidates(double s, double w) const;
  TextureStats stats() const;

 private:
  long key(long i, long j) const { return i * 1000003L + j; }
  std::vector<Bump> bumps_;
  Region region_;
  double cell_ = 1;
  std::unordered_map<long, std::vector<std::size_t>> grid_;
};

/// Lays the texture out over `region`.  Throws InputError for parameters
/// that do not fit (e.g. a periodic slice that would cut a bump), and, unless
/// allow_overlap, for bumps that overlap.
Texture layout_texture(const TextureParams& p, const Region& region);

}  // namespace bionicwear::design
