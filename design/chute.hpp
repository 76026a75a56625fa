#pragma once
// Chute base surfaces as mathematics: a parametrisation (s, w) -> 3D point
// and normal, zones along s.  No meshes here.
//
// Frame (all kinds): gravity is -z, the flow runs in +x (horizontal
// component), the chute width is along y.  The bottom's centreline lies in
// the x-z plane (y = 0).  s = arc length along the centreline in the flow
// direction (metres, s = 0 at the start of the modelled bottom); w = arc
// length across the unfolded cross-section (metres, w = 0 on the centreline;
// |w| <= B/2 is the flat bottom, beyond that the inclined side walls);
// n = unit normal facing the particles.  e_w = n x t, so the (s, w) frame
// is right-handed with n and a counter-clockwise triangle in (s, w) has its
// right-hand normal along n.  For the loading chute e_w = +y, for the
// impact hood e_w = -y (the hood's particles are below it).
//
// Loading chute (SPEC S3): arc of radius R1 with its centre at the origin,
// tangent angle theta measured from the vertical, theta grows along the
// flow (steep -> flatter): t = (sin th, 0, -cos th), n = (cos th, 0, sin th),
// P(th) = R (-cos th, 0, -sin th).  Then a straight outlet tangent to the
// arc at theta_end.
// Impact hood (SPEC S4): arc of radius R2 with its centre at the origin,
// tangent angle phi measured below the horizontal, phi grows along the flow
// (horizontal -> steep): t = (cos ph, 0, -sin ph), n = (-sin ph, 0, -cos ph),
// P(ph) = R (sin ph, 0, cos ph).  Optional straight outlet.
// Coupons: flat, P = (s - L/2, w, 0), n = +z (plate); the disk is the circle
// s^2 + w^2 <= R_d^2 centred at the origin (s in [-R_d, R_d]).
#include <array>
#include <string>
#include <vector>

namespace bionicwear::design {

using Vec3 = std::array<double, 3>;

enum class ChuteKind { loading, impact, plate, disk };
std::string to_string(ChuteKind k);

/// Zone ids shared with mesher::WallMesh (value = index into zone_names()).
enum class Zone : unsigned { impact = 0, curved = 1, outlet = 2, sides = 3, texture = 4, wall = 5, back = 6, rim = 7 };
/// {"impact", "curved", "outlet", "sides", "texture", "wall", "back", "rim"}.
const std::vector<std::string>& zone_names();

/// Chute dimensions, SI.  Defaults are the thesis's (see loading_defaults(),
/// impact_defaults(), plate_defaults(), disk_defaults()).
struct ChuteParams {
  ChuteKind kind = ChuteKind::loading;
  double radius_m = 2.0;            ///< R1 (Table 6.1) / R2 = 2.8 m (Table 7.1)
  double arc_start_deg = 20.0;      ///< tangent angle where the modelled bottom starts (not in the thesis)
  double arc_end_deg = 64.15;       ///< tangent angle where the arc ends, theta_L,m (Sec. 6.3.3)
  double impact_start_deg = 20.0;   ///< zone 1 (impact) from this angle ...
  double impact_end_deg = 35.34;    ///< ... to this one (= theta_L,0 where zone 2 starts, Sec. 6.3.3)
  double outlet_length_m = 0.4;     ///< straight outlet after the arc (h4 = 0.4 m reading)
  double bottom_width_m = 0.2;      ///< B_c (Table 6.1) / B3 = 0.1 m (Table 7.1)
  double side_angle_deg = 45.0;     ///< gamma1 / gamma2: angle between bottom and side wall
  double side_height_m = 0.05;      ///< height of the side walls normal to the bottom ((B1 - B_c)/2 for S3, h5 for S4); 0 = no sides
  double thickness_m = 0.006;       ///< liner plate thickness for the solid export
  double length_m = 0.053;          ///< plate coupon: length along s
  double width_m = 0.048;           ///< plate coupon: width along w
  double disk_radius_m = 0.035;     ///< disk coupon radius
};

ChuteParams loading_defaults();  ///< SPEC S3
ChuteParams impact_defaults();    ///< SPEC S4
ChuteParams plate_defaults();     ///< SPEC S2 plate 53 x 48 x 6 mm
ChuteParams disk_defaults();      ///< SPEC S1 disk (radius 35 mm, 6 mm thick; pin track at 22 mm)

/// Throws InputError naming the key for non-physical dimensions.
void validate(const ChuteParams& p);

/// Local frame at a point of the surface.
struct Frame {
  Vec3 point;   ///< position (m)
  Vec3 t;       ///< unit tangent along s
  Vec3 e_w;     ///< unit tangent along w
  Vec3 n;       ///< unit normal facing the particles
};

/// A zone interval along s on the bottom.
struct ZoneSpan {
  double s_begin, s_end;
  Zone zone;
};

class ChuteSurface {
 public:
  explicit ChuteSurface(const ChuteParams& p);

  const ChuteParams& params() const { return p_; }
  double s_min() const { return s_min_; }
  double s_max() const { return s_max_; }
  double arc_length() const { return arc_len_; }
  /// Unfolded cross-section: [-w_max, w_max]; bottom is |w| <= half_bottom().
  double w_max() const { return half_bottom_ + side_slant_; }
  double half_bottom() const { return half_bottom_; }
  double side_slant() const { return side_slant_; }
  bool is_disk() const { return p_.kind == ChuteKind::disk; }
  bool is_flat() const { return p_.kind == ChuteKind::plate || p_.kind == ChuteKind::disk; }

  /// Centreline frame at s (w = 0).
  Frame centreline(double s) const;
  /// Point at (s, w) lifted by h along the bottom normal (h only on |w| <= B/2).
  Vec3 point(double s, double w, double h = 0.0) const;
  /// Frame at (s, w) (normal of the bottom or of the side wall).
  Frame frame(double s, double w) const;
  /// Curvature of the centreline at s (1/R on the arc, 0 elsewhere).
  double curvature(double s) const;

  /// Zone of the base surface at (s, w) (no texture).
  Zone zone_at(double s, double w) const;
  /// Zone intervals along s covering [s_min, s_max].
  const std::vector<ZoneSpan>& zones() const { return zones_; }

  /// s at a tangent angle (deg) on the arc (loading: from vertical; impact:
  /// below horizontal).  Throws InputError when outside the arc.
  double s_at_angle(double angle_deg) const;
  /// Tangent angle (deg) at s (constant on the outlet).
  double angle_at(double s) const;

  /// Exact area of the base surface over s in [s0, s1], |w| <= w1 (w1 <= w_max()),
  /// counting the sides' curvature.  For the disk: the disk area (arguments ignored).
  double area(double s0, double s1, double w1) const;

 private:
  ChuteParams p_;
  double s_min_ = 0, s_max_ = 0, arc_len_ = 0, half_bottom_ = 0, side_slant_ = 0;
  double a0_ = 0, a1_ = 0;  // arc angles (rad)
  std::vector<ZoneSpan> zones_;
};

}  // namespace bionicwear::design
