#pragma once
// WallMesh: the value type handed from mesher/ to dem/.  Plain arrays, SI
// units (metres), no CGAL.  Triangles are indexed into `vertices`; their
// vertex order is counter-clockwise seen from the side particles are on
// (the right-hand normal points into the particle space).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace bionicwear::mesher {

/// Zone tag per triangle.  Values are indices into WallMesh::zone_names;
/// the conventional names for chutes are "impact", "curved", "outlet",
/// "sides", "texture", "wall".
using ZoneId = std::uint16_t;

struct WallMesh {
  std::vector<std::array<double, 3>> vertices;      ///< #V x 3, metres
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< #F x 3, CCW seen from particle side
  std::vector<ZoneId> zone;                         ///< #F, empty = all zone 0
  std::vector<std::string> zone_names;              ///< names of zone ids, empty = {"wall"}
  /// Optional, #V or empty: surface coordinates (s, w, h) of each vertex in
  /// the design's frame (metres; h = texture height along the bottom normal,
  /// -thickness on the back of a solid).  Filled by mesher::build_wall_mesh.
  std::vector<std::array<double, 3>> surface_coords;

  std::size_t num_triangles() const { return triangles.size(); }
  std::size_t num_vertices() const { return vertices.size(); }
};

/// Length unit of an exported file.  Meshes are metres in memory; CAD tools
/// read STL as millimetres, the DEM and ParaView work in metres.
enum class LengthUnit { m, mm };
inline const char* to_string(LengthUnit u) { return u == LengthUnit::mm ? "mm" : "m"; }
inline double metres_to(LengthUnit u) { return u == LengthUnit::mm ? 1e3 : 1.0; }

}  // namespace bionicwear::mesher
