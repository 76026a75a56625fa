#include "dem/walls/wall.hpp"

#include <algorithm>
#include <cmath>

#include "dem/walls/triangle.hpp"
#include "util/error.hpp"

namespace bionicwear::dem {

void TriangleWear::resize(size_t n) {
  for (auto* v : {&archard_m3, &cutting_j, &deformation_j, &impulse_n_ns, &impulse_t_ns, &contacts})
    v->assign(n, 0.0);
}

Wall::Wall(std::string name, mesher::WallMesh mesh, int material, WallMotion motion)
    : name_(std::move(name)), mesh_(std::move(mesh)), material_(material), motion_(motion) {
  const size_t nt = mesh_.triangles.size();
  if (nt == 0) throw bad_value("walls." + name_, "empty mesh", "a wall needs at least one triangle");
  if (!mesh_.zone.empty() && mesh_.zone.size() != nt)
    throw bad_value("walls." + name_ + ".zone", mesh_.zone.size(), "needs one zone per triangle");
  tv_.resize(3 * nt);
  tp_.resize(nt);
  ta_.resize(nt);
  for (size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto idx = mesh_.triangles[t][static_cast<size_t>(k)];
      if (idx >= mesh_.vertices.size())
        throw bad_value("walls." + name_ + ".triangles", idx, "vertex index out of range");
      const auto& v = mesh_.vertices[idx];
      tv_[3 * t + static_cast<size_t>(k)] = {v[0], v[1], v[2]};
    }
    const Vec3 c = cross(v1(t) - v0(t), v2(t) - v0(t));
    ta_[t] = 0.5 * norm(c);
    tp_[t] = {v0(t), normalized(c)};
  }
  const double an = norm(motion_.axis);
  if (motion_.omega_rad_s != 0 && an == 0)
    throw bad_value("walls." + name_ + ".axis", "(0,0,0)", "rotation axis must be non-zero");
  if (an > 0) motion_.axis = motion_.axis / an;
  // speed bound: omega times the farthest vertex from the axis + |v|
  double rmax = 0;
  for (const auto& v : tv_) {
    const Vec3 d = v - motion_.axis_point;
    rmax = std::max(rmax, norm(d - motion_.axis * dot(d, motion_.axis)));
  }
  max_speed_ = std::fabs(motion_.omega_rad_s) * rmax + norm(motion_.velocity_m_s);
  wear.resize(nt);
  set_time(0);
}

void Wall::set_time(double t) {
  const double tau = t - motion_.start_s;
  moving_now_ = motion_.moving() && tau >= 0;
  if (tau <= 0) {
    angle_ = 0;
    shift_ = {};
  } else {
    angle_ = motion_.omega_rad_s * tau;
    shift_ = motion_.velocity_m_s * tau;
  }
  c_ = std::cos(angle_);
  s_ = std::sin(angle_);
}

Vec3 Wall::dir_to_lab(const Vec3& d) const {
  if (angle_ == 0) return d;
  const Vec3& k = motion_.axis;
  return d * c_ + cross(k, d) * s_ + k * (dot(k, d) * (1 - c_));
}
Vec3 Wall::to_lab(const Vec3& p) const {
  return dir_to_lab(p - motion_.axis_point) + motion_.axis_point + shift_;
}
Vec3 Wall::to_body(const Vec3& p) const {
  const Vec3 d = p - motion_.axis_point - shift_;
  if (angle_ == 0) return d + motion_.axis_point;
  const Vec3& k = motion_.axis;
  // inverse rotation: angle -> -angle
  return d * c_ - cross(k, d) * s_ + k * (dot(k, d) * (1 - c_)) + motion_.axis_point;
}
Vec3 Wall::angular_velocity() const { return moving_now_ ? motion_.axis * motion_.omega_rad_s : Vec3{}; }
Vec3 Wall::velocity_at(const Vec3& p) const {
  if (!moving_now_) return {};
  return cross(motion_.axis * motion_.omega_rad_s, p - (motion_.axis_point + shift_)) + motion_.velocity_m_s;
}

std::vector<std::string> Wall::zone_names() const {
  if (!mesh_.zone_names.empty()) return mesh_.zone_names;
  int zmax = 0;
  for (auto z : mesh_.zone) zmax = std::max<int>(zmax, z);
  std::vector<std::string> n;
  for (int z = 0; z <= zmax; ++z) n.push_back(z == 0 ? "wall" : "zone" + std::to_string(z));
  return n;
}

void Wall::build_bins(double reach) {
  // Each triangle is listed in every cell its bounding box, grown by
  // `reach`, overlaps: a query of reach <= `reach` then reads only the
  // cell holding its point (most particles of a chute are in flight and
  // find an empty cell at the cost of one lookup).
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& v : tv_)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k] - reach);
      hi[k] = std::max(hi[k], v[k] + reach);
    }
  const size_t nt = num_triangles();
  // cell: the bins' reach.  A chute surface fills few cells of its bounding
  // box, so the cap (32 cells per triangle + 64k, 4 bytes each) is
  // generous; it only grows the cells for huge, coarse meshes.
  bcell_ = reach;
  breach_ = reach;
  for (;;) {
    double cells = 1;
    for (int k = 0; k < 3; ++k) {
      bn_[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / bcell_)) + 1);
      cells *= bn_[k];
    }
    if (cells <= 32.0 * static_cast<double>(nt) + 65536) break;
    bcell_ *= 1.25;
  }
  bmin_ = lo - Vec3{bcell_ * 0.5, bcell_ * 0.5, bcell_ * 0.5};
  const size_t ncell = static_cast<size_t>(bn_[0]) * bn_[1] * bn_[2];
  std::vector<uint32_t> count(ncell + 1, 0);
  auto cell_range = [&](size_t t, int* a, int* b) {
    for (int k = 0; k < 3; ++k) {
      const double mn = std::min({v0(t)[k], v1(t)[k], v2(t)[k]}) - reach;
      const double mx = std::max({v0(t)[k], v1(t)[k], v2(t)[k]}) + reach;
      a[k] = std::clamp(static_cast<int>(std::floor((mn - bmin_[k]) / bcell_)), 0, bn_[k] - 1);
      b[k] = std::clamp(static_cast<int>(std::floor((mx - bmin_[k]) / bcell_)), 0, bn_[k] - 1);
    }
  };
  // Two passes (count, fill) in triangle order: every cell's list ascends.
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      bstart_.assign(ncell + 1, 0);
      for (size_t c = 0; c < ncell; ++c) bstart_[c + 1] = bstart_[c] + count[c];
      bitems_.assign(bstart_[ncell], 0);
      std::fill(count.begin(), count.end(), 0);
    }
    for (size_t t = 0; t < nt; ++t) {
      int a[3], b[3];
      cell_range(t, a, b);
      for (int z = a[2]; z <= b[2]; ++z)
        for (int y = a[1]; y <= b[1]; ++y)
          for (int x = a[0]; x <= b[0]; ++x) {
            const size_t c = (static_cast<size_t>(z) * bn_[1] + y) * bn_[0] + x;
            if (pass == 0) ++count[c];
            else bitems_[bstart_[c] + count[c]++] = static_cast<uint32_t>(t);
          }
    }
  }
}

void Wall::query(const Vec3& p, double reach, std::vector<uint32_t>& out) const {
  // Cells within `extra` of p: just p's own cell when reach <= the bins'.
  const double extra = std::max(0.0, reach - breach_);
  int a[3], b[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = static_cast<int>(std::floor((p[k] - extra - bmin_[k]) / bcell_));
    b[k] = static_cast<int>(std::floor((p[k] + extra - bmin_[k]) / bcell_));
    if (b[k] < 0 || a[k] >= bn_[k]) return;
    a[k] = std::max(a[k], 0);
    b[k] = std::min(b[k], bn_[k] - 1);
  }
  const size_t first = out.size();
  const double r2 = reach * reach;
  for (int z = a[2]; z <= b[2]; ++z)
    for (int y = a[1]; y <= b[1]; ++y)
      for (int x = a[0]; x <= b[0]; ++x) {
        const size_t c = (static_cast<size_t>(z) * bn_[1] + y) * bn_[0] + x;
        for (uint32_t k = bstart_[c]; k < bstart_[c + 1]; ++k) {
          const uint32_t t = bitems_[k];
          const double pd = dot(p - plane_point(t), normal(t));  // plane distance bounds the distance
          if (pd * pd >= r2) continue;
          const ClosestPoint cp = closest_point_on_triangle(p, v0(t), v1(t), v2(t));
          if (norm2(p - cp.point) < r2) out.push_back(t);
        }
      }
  if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) return;  // one cell: ascending, no duplicates
  std::sort(out.begin() + static_cast<long>(first), out.end());
  out.erase(std::unique(out.begin() + static_cast<long>(first), out.end()), out.end());
}

}  // namespace bionicwear::dem
