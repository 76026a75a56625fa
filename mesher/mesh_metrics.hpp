#pragma once
// Cheap invariants of a WallMesh (no CGAL): area, enclosed volume, bounding
// box, per-zone area, edge statistics, closedness by edge counting.
#include <array>
#include <cstddef>
#include <vector>

#include "mesher/wall_mesh.hpp"

namespace bionicwear::mesher {

/// Area of triangle f (m²).
double triangle_area(const WallMesh& mesh, std::size_t f);
/// Unit right-hand normal of triangle f (points into the particle space).
std::array<double, 3> triangle_normal(const WallMesh& mesh, std::size_t f);

/// Total area (m²).
double mesh_area(const WallMesh& mesh);
/// Signed volume by the divergence theorem, Σ (a·(b×c))/6 (m³).  For a
/// closed mesh with outward normals it is the enclosed volume (> 0).
double mesh_signed_volume(const WallMesh& mesh);
/// Area per zone id (index = ZoneId), sized to the largest id + 1.
std::vector<double> zone_areas(const WallMesh& mesh);

struct EdgeStats {
  double min_edge_m = 0, max_edge_m = 0, mean_edge_m = 0;
  std::size_t boundary_edges = 0;      ///< edges used by exactly one triangle
  std::size_t nonmanifold_edges = 0;   ///< edges used by three or more triangles
  std::size_t misoriented_edges = 0;   ///< interior edges traversed twice in the same direction
};
/// Edge statistics.  A mesh is closed (watertight) iff boundary_edges == 0,
/// edge-manifold iff nonmanifold_edges == 0 and consistently oriented iff
/// misoriented_edges == 0.  O(F log F).
EdgeStats edge_stats(const WallMesh& mesh);

struct BBox {
  std::array<double, 3> lo{}, hi{};
};
BBox bounding_box(const WallMesh& mesh);

}  // namespace bionicwear::mesher
