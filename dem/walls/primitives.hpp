#pragma once
// Triangulated primitive walls built in code (metres).  Triangles are CCW
// seen from the particle side (normal into the particle space).
#include "dem/core/vec3.hpp"
#include "mesher/wall_mesh.hpp"

namespace bionicwear::dem {

/// Rectangle origin + a*u + b*v, a,b in [0,1], split into squares of about
/// `mesh_size_m` (each into 2 triangles, diagonals alternating).  The
/// particle side is the u x v side.
mesher::WallMesh make_plane(const Vec3& origin, const Vec3& u, const Vec3& v, double mesh_size_m);

/// Axis-aligned box [lo, hi] with every face triangulated at `mesh_size_m`.
/// `inside` = true: particles live inside (normals inward), else outside.
mesher::WallMesh make_box(const Vec3& lo, const Vec3& hi, double mesh_size_m, bool inside);

/// Closed cylinder (drum) of `radius_m` around the axis from `base` along
/// unit `axis` over `length_m`; `segments` facets around, the mantle split
/// along the axis into pieces of about `mesh_size_m`, end caps as
/// triangle fans.  `inside` = particles inside (a drum) or outside.
/// Zones: 0 "mantle", 1 "caps".
mesher::WallMesh make_cylinder(const Vec3& base, const Vec3& axis, double radius_m, double length_m,
                               int segments, double mesh_size_m, bool caps, bool inside);

/// Total area [m^2] of a mesh.
double mesh_area(const mesher::WallMesh& m);

}  // namespace bionicwear::dem
