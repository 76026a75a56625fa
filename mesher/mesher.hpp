#pragma once
// Design -> triangles.  The chute surface is meshed in its (s, w) parameter
// plane (the bottom is developable: (s, w) lengths are 3D lengths) as one
// constrained Delaunay triangulation: a near-equilateral background lattice
// of spacing <= d_g, the bump outlines and their inner height rings as
// constraints (bump rings spaced by a chord-error bound independent of d_g),
// zone borders and bottom/side folds as constraint lines; every edge longer
// than d_g is split.  The vertices are then lifted by the height field and
// mapped to 3D.  One triangulation => conforming (no cracks, no
// T-junctions); CCW in (s, w) => normals face the particles.
//
// Cost: O(F log F); S3 group 2 at 6 mm and the S4 impact zone at 2 mm take
// well under 10 s on one core (see docs/geometry.md for numbers).
#include <cstddef>
#include <limits>
#include <string>

#include "design/design.hpp"
#include "mesher/wall_mesh.hpp"

namespace bionicwear::mesher {

struct MeshOptions {
  /// d_g, max edge length (m).  0 = the design's [mesh] max_edge_mm.
  double max_edge_m = 0;
  /// Max deviation of bump facets from the bump surface (m), independent of
  /// d_g.  0 = the design's [mesh] chord_error_mm (default 0.01 mm).
  double chord_error_m = 0;
  /// Bumps as coarse as the thesis's meshes (one ring: a 1.5 mm spike at
  /// d_g = 2 mm becomes a pyramid-like cone).
  bool thesis_like_coarse = false;
  /// build_wall_mesh: mesh the inclined side walls too (ignored for slices
  /// and coupons).
  bool include_sides = true;
  /// build_solid: line the side walls too (a trough liner); default false =
  /// the liner plate of the bottom only.  (build_solid ignores include_sides.)
  bool solid_include_sides = false;
  /// > 0: periodic slice: only the bottom strip |w| <= slice_width_m / 2,
  /// centred on the chute axis, no side walls.  The width must hold whole
  /// texture periods (k * d0 abrasive, k * f0 erosive; InputError
  /// otherwise); the texture is laid out periodically in the strip (no bump
  /// straddles the borders, ridges run through them) so the strip can be
  /// repeated across w.  The pattern phase is anchored at the strip border.
  double slice_width_m = 0;
  /// Restrict the meshed s range (m); NaN = the whole chute.  A bump cut by
  /// the range is an InputError.
  double s_begin_m = std::numeric_limits<double>::quiet_NaN();
  double s_end_m = std::numeric_limits<double>::quiet_NaN();
  /// Shortcut: mesh only the texture region's s range (e.g. the S4 impact zone).
  bool texture_region_only = false;
};

/// What build_wall_mesh/build_solid measured.
struct MeshReport {
  std::size_t triangles = 0, vertices = 0, bumps = 0;
  double area_m2 = 0;                ///< 3D area of the mesh
  double added_volume_m3 = 0;        ///< volume under the meshed height field (discrete texture volume)
  double exact_bump_volume_m3 = 0;   ///< sum of exact bump volumes (N (2/3) pi a b c, ...)
  double max_height_m = 0;           ///< max vertex height above the base surface
  double max_edge_m = 0;             ///< longest 3D edge
  double volume_m3 = 0;              ///< solids: enclosed volume
  double seconds = 0;                ///< wall-clock time to build
};

/// Meshes the design's wall for the DEM: triangles CCW seen from the
/// particles, zone ids into design::zone_names() ("impact", "curved",
/// "outlet", "sides", "texture", ...), surface_coords filled.  Throws
/// InputError for options that do not fit the design.
WallMesh build_wall_mesh(const design::Design& design, const MeshOptions& options = {},
                         MeshReport* report = nullptr);

/// Closed liner plate for manufacturing: the textured bottom (and the side
/// walls if options.solid_include_sides) plus the chute's thickness behind it, rim faces
/// closing the border.  Outward oriented (the textured face's normal points
/// into the particle space).  Zones "back" and "rim" added.  Not checked:
/// call check_solid().
WallMesh build_solid(const design::Design& design, MeshOptions options = {}, MeshReport* report = nullptr);

/// Result of the CGAL checks.
struct SolidCheck {
  bool manifold = false;            ///< every edge has two faces, vertices are manifold
  bool closed = false;              ///< no border edges
  bool outward = false;             ///< CGAL::Polygon_mesh_processing::is_outward_oriented
  bool self_intersection_free = false;
  double volume_m3 = 0;             ///< PMP::volume (only when closed)
  std::string problem;              ///< first failure, empty if ok
  bool ok() const { return manifold && closed && outward && self_intersection_free; }
};
/// Checks a solid with CGAL Surface_mesh / Polygon_mesh_processing
/// (manifold, closed, outward oriented, no self-intersections).  Cost
/// O(F log F), a few seconds for 10^6 triangles.
SolidCheck check_solid(const WallMesh& mesh);
/// Open-surface checks (manifold, consistently oriented, no self-intersections);
/// closed/outward are not required.
SolidCheck check_surface(const WallMesh& mesh);

/// Low level (mesher/cdt.cpp): constrained Delaunay triangulation of points
/// in a plane.  `points` (#P x 2), `constraints` (pairs of indices).
/// Every edge longer than max_edge is split (new points appended to
/// `points`, including constraint intersection points).  Returns CCW
/// triangles over the convex hull of the points.  `alias` (#P after the
/// call) maps input indices of duplicate points to the kept index.
/// Deterministic: the result depends on the input only (not on the heap or
/// on earlier calls): cocircular ties are broken by CGAL's symbolic
/// perturbation (lexicographic on the coordinates), added points are
/// numbered in (x, y) order, and the triangles are sorted, each starting at
/// its smallest index.
std::vector<std::array<std::uint32_t, 3>> triangulate_2d(std::vector<std::array<double, 2>>& points,
                                                         const std::vector<std::array<std::uint32_t, 2>>& constraints,
                                                         double max_edge, std::vector<std::uint32_t>* alias = nullptr);

}  // namespace bionicwear::mesher
