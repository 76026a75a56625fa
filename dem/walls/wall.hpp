#pragma once
// A rigid triangle wall: a mesher::WallMesh in its body frame, a rigid
// motion (rotation about an axis, translation), a material, triangle bins
// for candidate search, and per-triangle wear accumulators.
#include <cstdint>
#include <string>
#include <vector>

#include "dem/core/vec3.hpp"
#include "mesher/wall_mesh.hpp"

namespace bionicwear::dem {

/// Rigid motion, starting at `start_s`: the body rotates about the axis
/// through `axis_point` along unit `axis` at `omega_rad_s` (right hand) and
/// translates with `velocity_m_s`.  Before start_s the wall is at rest.
struct WallMotion {
  Vec3 axis_point;
  Vec3 axis{0, 0, 1};
  double omega_rad_s = 0;
  Vec3 velocity_m_s;
  double start_s = 0;
  bool moving() const { return omega_rad_s != 0 || norm2(velocity_m_s) != 0; }
};

/// Per-triangle accumulated quantities (since the start of the run).
struct TriangleWear {
  std::vector<double> archard_m3;      ///< sliding wear volume (Eq. 5.6)
  std::vector<double> cutting_j;       ///< E_c (Eq. 5.19a)
  std::vector<double> deformation_j;   ///< E_d (Eq. 5.19b)
  std::vector<double> impulse_n_ns;    ///< normal impulse [N s]
  std::vector<double> impulse_t_ns;    ///< tangential impulse [N s]
  std::vector<double> contacts;        ///< number of contacts started (shared ones split)
  void resize(size_t n);
};

class Wall {
 public:
  Wall() = default;
  Wall(std::string name, mesher::WallMesh mesh, int material, WallMotion motion = {});

  const std::string& name() const { return name_; }
  const mesher::WallMesh& mesh() const { return mesh_; }
  int material() const { return material_; }
  const WallMotion& motion() const { return motion_; }
  size_t num_triangles() const { return mesh_.triangles.size(); }

  /// Sets the pose for time t (rotation angle and translation).
  void set_time(double t);
  /// Body-frame -> lab and back for the current pose.
  Vec3 to_lab(const Vec3& p) const;
  Vec3 dir_to_lab(const Vec3& d) const;
  Vec3 to_body(const Vec3& p) const;
  /// Lab velocity of the lab point p moving with the wall.
  Vec3 velocity_at(const Vec3& p_lab) const;
  Vec3 angular_velocity() const;
  bool moving_now() const { return moving_now_; }
  /// Upper bound of how far any wall point within `radius_bound` of the axis
  /// moves per second (for the Verlet-skin criterion).
  double max_point_speed() const { return max_speed_; }

  // Body-frame triangle geometry.
  const Vec3& v0(size_t t) const { return tv_[3 * t]; }
  const Vec3& v1(size_t t) const { return tv_[3 * t + 1]; }
  const Vec3& v2(size_t t) const { return tv_[3 * t + 2]; }
  const Vec3& normal(size_t t) const { return tp_[t].normal; }
  /// v0(t), kept beside the normal: the plane-distance tests of the
  /// candidate loops read one cache line per triangle.
  const Vec3& plane_point(size_t t) const { return tp_[t].point; }
  double area(size_t t) const { return ta_[t]; }

  /// Builds the triangle bins for queries up to `reach` (r + skin): each
  /// triangle is listed in the cells of its bounding box grown by `reach`.
  void build_bins(double reach);
  /// Appends to `out` the triangles whose distance to the body-frame point
  /// p is below `reach` (sorted ascending, no duplicates).  Reads one cell
  /// when reach is at most the bins' reach, more cells beyond it.
  void query(const Vec3& p_body, double reach, std::vector<uint32_t>& out) const;

  TriangleWear wear;

  /// Zone index of triangle t (0 if the mesh has no zones).
  int zone(size_t t) const { return mesh_.zone.empty() ? 0 : mesh_.zone[t]; }
  std::vector<std::string> zone_names() const;

 private:
  std::string name_;
  mesher::WallMesh mesh_;
  int material_ = 0;
  WallMotion motion_;
  std::vector<Vec3> tv_;
  struct alignas(64) TriPlane {
    Vec3 point, normal;
  };
  std::vector<TriPlane> tp_;
  std::vector<double> ta_;
  // pose
  double angle_ = 0;
  Vec3 shift_;
  double c_ = 1, s_ = 0;
  bool moving_now_ = false;
  double max_speed_ = 0;
  // bins (body frame)
  Vec3 bmin_;
  double bcell_ = 1;
  double breach_ = 0;  ///< reach the bins were built for
  int bn_[3] = {1, 1, 1};
  std::vector<uint32_t> bstart_, bitems_;
};

}  // namespace bionicwear::dem
