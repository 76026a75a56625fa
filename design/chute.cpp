#include "design/chute.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::design {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
Vec3 add(const Vec3& a, const Vec3& b, double f = 1.0) { return {a[0] + f * b[0], a[1] + f * b[1], a[2] + f * b[2]}; }
Vec3 scale(const Vec3& a, double f) { return {a[0] * f, a[1] * f, a[2] * f}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
std::string mm(double m) { return fmt::format("{:g} mm", m * 1000.0); }
std::string deg(double d) { return fmt::format("{:g} deg", d); }
}  // namespace

std::string to_string(ChuteKind k) {
  switch (k) {
    case ChuteKind::loading: return "loading";
    case ChuteKind::impact: return "impact";
    case ChuteKind::plate: return "plate";
    case ChuteKind::disk: return "disk";
  }
  return "?";
}

const std::vector<std::string>& zone_names() {
  static const std::vector<std::string> names{"impact", "curved", "outlet", "sides", "texture", "wall", "back", "rim"};
  return names;
}

ChuteParams loading_defaults() { return ChuteParams{}; }

ChuteParams impact_defaults() {
  ChuteParams p;
  p.kind = ChuteKind::impact;
  p.radius_m = 2.8;
  p.arc_start_deg = 10.0;
  p.arc_end_deg = 60.0;
  p.impact_start_deg = 20.0;
  p.impact_end_deg = 30.0;
  p.outlet_length_m = 0.0;
  p.bottom_width_m = 0.1;
  p.side_angle_deg = 45.0;
  p.side_height_m = 0.06;
  return p;
}

ChuteParams plate_defaults() {
  ChuteParams p;
  p.kind = ChuteKind::plate;
  p.length_m = 0.053;
  p.width_m = 0.048;
  p.thickness_m = 0.006;
  p.side_height_m = 0;
  return p;
}

ChuteParams disk_defaults() {
  ChuteParams p;
  p.kind = ChuteKind::disk;
  p.disk_radius_m = 0.035;
  p.thickness_m = 0.006;
  p.side_height_m = 0;
  return p;
}

void validate(const ChuteParams& p) {
  auto finite_pos = [](double v, const char* key, double m_to_unit, const char* unit) {
    require(std::isfinite(v) && v > 0, key, fmt::format("{:g} {}", v * m_to_unit, unit), "rule: must be > 0");
  };
  finite_pos(p.thickness_m, "chute.thickness_mm", 1000, "mm");
  if (p.kind == ChuteKind::plate) {
    finite_pos(p.length_m, "chute.length_mm", 1000, "mm");
    finite_pos(p.width_m, "chute.width_mm", 1000, "mm");
    return;
  }
  if (p.kind == ChuteKind::disk) {
    finite_pos(p.disk_radius_m, "chute.disk_radius_mm", 1000, "mm");
    return;
  }
  finite_pos(p.radius_m, "chute.radius_mm", 1000, "mm");
  finite_pos(p.bottom_width_m, "chute.bottom_width_mm", 1000, "mm");
  const double lo = p.kind == ChuteKind::loading ? 0.0 : -90.0;
  require(std::isfinite(p.arc_start_deg) && p.arc_start_deg >= lo && p.arc_start_deg < 90, "chute.arc_start_deg",
          deg(p.arc_start_deg), fmt::format("rule: {:g} <= arc_start_deg < 90", lo));
  require(std::isfinite(p.arc_end_deg) && p.arc_end_deg > p.arc_start_deg && p.arc_end_deg <= 90, "chute.arc_end_deg",
          deg(p.arc_end_deg), fmt::format("rule: arc_start_deg < arc_end_deg <= 90 (arc_start_deg = {:g})", p.arc_start_deg));
  require(p.impact_start_deg >= p.arc_start_deg && p.impact_start_deg < p.arc_end_deg, "chute.impact_start_deg",
          deg(p.impact_start_deg),
          fmt::format("rule: arc_start_deg <= impact_start_deg < arc_end_deg ({:g} .. {:g})", p.arc_start_deg, p.arc_end_deg));
  require(p.impact_end_deg > p.impact_start_deg && p.impact_end_deg <= p.arc_end_deg, "chute.impact_end_deg",
          deg(p.impact_end_deg),
          fmt::format("rule: impact_start_deg < impact_end_deg <= arc_end_deg ({:g} .. {:g})", p.impact_start_deg,
                      p.arc_end_deg));
  require(std::isfinite(p.outlet_length_m) && p.outlet_length_m >= 0, "chute.outlet_length_mm", mm(p.outlet_length_m),
          "rule: must be >= 0");
  require(std::isfinite(p.side_angle_deg) && p.side_angle_deg > 0 && p.side_angle_deg <= 90, "chute.side_angle_deg",
          deg(p.side_angle_deg), "rule: 0 < side_angle_deg <= 90");
  require(std::isfinite(p.side_height_m) && p.side_height_m >= 0 && p.side_height_m < 0.25 * p.radius_m,
          "chute.side_height_mm", mm(p.side_height_m), "rule: 0 <= side_height < radius / 4");
}

ChuteSurface::ChuteSurface(const ChuteParams& p) : p_(p) {
  validate(p_);
  switch (p_.kind) {
    case ChuteKind::plate:
      s_min_ = 0;
      s_max_ = p_.length_m;
      half_bottom_ = 0.5 * p_.width_m;
      zones_ = {{s_min_, s_max_, Zone::wall}};
      return;
    case ChuteKind::disk:
      s_min_ = -p_.disk_radius_m;
      s_max_ = p_.disk_radius_m;
      half_bottom_ = p_.disk_radius_m;
      zones_ = {{s_min_, s_max_, Zone::wall}};
      return;
    default: break;
  }
  a0_ = p_.arc_start_deg * kDeg;
  a1_ = p_.arc_end_deg * kDeg;
  arc_len_ = p_.radius_m * (a1_ - a0_);
  s_min_ = 0;
  s_max_ = arc_len_ + p_.outlet_length_m;
  half_bottom_ = 0.5 * p_.bottom_width_m;
  side_slant_ = p_.side_height_m > 0 ? p_.side_height_m / std::sin(p_.side_angle_deg * kDeg) : 0.0;
  const double si0 = s_at_angle(p_.impact_start_deg), si1 = s_at_angle(p_.impact_end_deg);
  if (si0 > 0) zones_.push_back({0, si0, Zone::curved});
  zones_.push_back({si0, si1, Zone::impact});
  if (si1 < arc_len_) zones_.push_back({si1, arc_len_, Zone::curved});
  if (p_.outlet_length_m > 0) zones_.push_back({arc_len_, s_max_, Zone::outlet});
}

double ChuteSurface::curvature(double s) const {
  if (is_flat() || s > arc_len_) return 0.0;
  return 1.0 / p_.radius_m;
}

Frame ChuteSurface::centreline(double s) const {
  Frame f;
  if (is_flat()) {
    f.point = {p_.kind == ChuteKind::plate ? s - 0.5 * p_.length_m : s, 0, 0};
    f.t = {1, 0, 0};
    f.n = {0, 0, 1};
    f.e_w = {0, 1, 0};
    return f;
  }
  const double R = p_.radius_m;
  const double th = s <= arc_len_ ? a0_ + s / R : a1_;
  const double c = std::cos(th), sn = std::sin(th);
  if (p_.kind == ChuteKind::loading) {
    f.t = {sn, 0, -c};
    f.n = {c, 0, sn};
    f.point = {-R * c, 0, -R * sn};
  } else {
    f.t = {c, 0, -sn};
    f.n = {-sn, 0, -c};
    f.point = {R * sn, 0, R * c};
  }
  if (s > arc_len_) f.point = add(f.point, f.t, s - arc_len_);
  f.e_w = cross(f.n, f.t);
  return f;
}

Vec3 ChuteSurface::point(double s, double w, double h) const {
  const Frame c = centreline(s);
  if (std::abs(w) <= half_bottom_ || side_slant_ == 0) return add(add(c.point, c.e_w, w), c.n, h);
  const double sg = w > 0 ? 1.0 : -1.0;
  const double u = std::abs(w) - half_bottom_;
  const double g = p_.side_angle_deg * kDeg;
  Vec3 p = add(add(c.point, c.e_w, sg * (half_bottom_ + u * std::cos(g))), c.n, u * std::sin(g));
  if (h != 0) {
    Vec3 ns = add(scale(c.n, std::cos(g)), c.e_w, -sg * std::sin(g));
    p = add(p, ns, h);
  }
  return p;
}

Frame ChuteSurface::frame(double s, double w) const {
  Frame c = centreline(s);
  Frame f = c;
  f.point = point(s, w);
  if (std::abs(w) <= half_bottom_ || side_slant_ == 0) return f;
  const double sg = w > 0 ? 1.0 : -1.0;
  const double g = p_.side_angle_deg * kDeg;
  f.n = add(scale(c.n, std::cos(g)), c.e_w, -sg * std::sin(g));
  f.e_w = add(scale(c.e_w, std::cos(g)), c.n, sg * std::sin(g));
  return f;
}

Zone ChuteSurface::zone_at(double s, double w) const {
  if (is_flat()) return Zone::wall;
  if (std::abs(w) > half_bottom_) return Zone::sides;
  for (const auto& z : zones_)
    if (s < z.s_end) return z.zone;
  return zones_.back().zone;
}

double ChuteSurface::s_at_angle(double angle_deg) const {
  require(!is_flat() && angle_deg >= p_.arc_start_deg - 1e-9 && angle_deg <= p_.arc_end_deg + 1e-9, "angle",
          deg(angle_deg),
          fmt::format("rule: must lie on the arc ({:g} .. {:g} deg)", p_.arc_start_deg, p_.arc_end_deg));
  return std::clamp((angle_deg * kDeg - a0_) * p_.radius_m, 0.0, arc_len_);
}

double ChuteSurface::angle_at(double s) const {
  if (is_flat()) return 0;
  return (s <= arc_len_ ? a0_ + s / p_.radius_m : a1_) / kDeg;
}

double ChuteSurface::area(double s0, double s1, double w1) const {
  if (p_.kind == ChuteKind::disk) return std::numbers::pi * p_.disk_radius_m * p_.disk_radius_m;
  const double ds = s1 - s0;
  double a = ds * 2.0 * std::min(w1, half_bottom_);
  const double U = std::clamp(w1 - half_bottom_, 0.0, side_slant_);
  if (U > 0) {
    const double sg = std::sin(p_.side_angle_deg * kDeg);
    const double arc = std::max(0.0, std::min(s1, arc_len_) - std::max(s0, 0.0));
    const double kappa = 1.0 / p_.radius_m;
    a += 2.0 * (arc * (U - 0.5 * kappa * sg * U * U) + (ds - arc) * U);
  }
  return a;
}

}  // namespace bionicwear::design
