#pragma once
// Worn geometry: a closed liner solid offset inwards by a wear-depth field.
//
// Two ways, for two regimes:
//  * small steps, topology kept: every vertex of a worn face moves inwards
//    along its normal by its depth (displace(); Rocky's way).  Exact volume
//    bookkeeping on the mesh, the DEM wall keeps its triangles and zones.
//  * topology changes (a convex worn flat, a plate worn through), and the
//    closed solid for export: an OpenVDB narrow-band level set.
//
//   solid (closed, outward, metres) ──meshToVolume──► signed distance φ
//   per-triangle depth d_j ──smoothed (volume-conserving scatter)──► d
//   removed region R (worn faces ↔ displaced faces) ──meshToVolume──► φ_R
//   φ' = max(φ, −φ_R) ──volumeToMesh──► worn solid (triangulated, outward)
//
// Conservation: the removed volume is measured on the level set itself
// (the volume of the zero surface before the offset minus after), so the
// voxelisation error of the input cancels; it must equal the booked
// volume Σ A_j d_j to within a few per cent for a voxel well below the
// depth's length scales (tests/mesher/test_wear_offset.cpp).
#include <array>
#include <cstddef>
#include <vector>

#include "mesher/wall_mesh.hpp"

namespace bionicwear::mesher {

struct WearOffsetOptions {
  /// Voxel edge (m).  Bounds what survives: keep it well below the
  /// smallest texture height.  0: max_depth / 4 limited to [0.05, 0.5] mm.
  double voxel_m = 0;
  /// The depth field is spread over this radius (m) before it is applied,
  /// so that one hot triangle is not a pit.  0: 1.5 × the mean edge length.
  double smoothing_radius_m = 0;
  /// volumeToMesh adaptivity in [0, 1]: 0 keeps every voxel's detail,
  /// larger values merge flat regions into fewer triangles.
  double adaptivity = 0;
  /// Most voxels the narrow band may hold (checked before allocating).
  double max_voxels = 6e7;
};

struct WornSolid {
  WallMesh mesh;                  ///< worn solid: closed, outward, metres; zone 0 "solid"
  double booked_volume_m3 = 0;    ///< Σ A_j d_j of the input depth field
  double applied_volume_m3 = 0;   ///< Σ A_j d_j after smoothing (equal to booked up to rounding)
  double removed_volume_m3 = 0;   ///< level-set volume before minus after
  double voxel_volume_m3 = 0;     ///< volume of the level set before the offset
  double input_volume_m3 = 0;     ///< signed volume of the input mesh
  double max_depth_m = 0;         ///< largest applied (smoothed) depth
  double voxel_m = 0;             ///< voxel size used
  std::size_t active_voxels = 0;
};

/// Per-vertex inward offsets of the worn faces (those with depth > 0):
/// direction = minus the area-weighted normal of the vertex's worn faces,
/// depth = their area-weighted mean depth.  Vertices of no worn face: 0.
struct VertexOffsets {
  std::vector<std::array<double, 3>> direction;  ///< #V unit vectors (inwards)
  std::vector<double> depth_m;                   ///< #V
};
VertexOffsets vertex_offsets(const WallMesh& mesh, const std::vector<double>& depth_m);

/// The mesh with every vertex moved by its offset (same triangles and
/// zones): the worn surface for small steps, topology kept (how Rocky
/// moves boundary vertices).  Cost: O(#F).
WallMesh displace(const WallMesh& mesh, const VertexOffsets& offsets);

/// The closed region between the worn faces and their displaced copies
/// (outward): what a wear step removes, widened by `margin_m` outside the
/// solid (lifted off the worn faces, past the solid's edges at the rim) so
/// that it shares no surface with the solid.
WallMesh removal_region(const WallMesh& mesh, const std::vector<double>& depth_m, double margin_m);

/// Per-triangle depth spread over `radius_m` (≤ 0: 1.5 × the mean edge)
/// among triangles facing the same way (normals within 60°): a tent-
/// weighted mean that keeps a uniform depth uniform, scaled to conserve
/// Σ A d exactly.  (Volumes: mesh_signed_volume in mesher/mesh_metrics.hpp.)
std::vector<double> smooth_depth(const WallMesh& mesh, const std::vector<double>& depth_m, double radius_m);

/// Offsets the closed, outward `solid` inwards by `depth_m` (one value ≥ 0
/// per triangle, metres).  Throws InputError when the sizes do not match,
/// a depth is negative or not finite, or the band would exceed max_voxels.
/// Cost: O(band voxels).
WornSolid wear_offset(const WallMesh& solid, const std::vector<double>& depth_m, const WearOffsetOptions& options = {});

}  // namespace bionicwear::mesher
