#pragma once
// VTK XML PolyData (.vtp, ASCII) and Wavefront OBJ writers for WallMesh
// (no CGAL, no VTK library).  Files open in ParaView.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mesher/wall_mesh.hpp"

namespace bionicwear::mesher {

/// One named per-triangle scalar field (size must be #F).
using CellField = std::pair<std::string, std::vector<double>>;

/// Writes `mesh` as VTK XML PolyData (ASCII), atomically.  Cell data:
/// "zone" (Int32 zone id) always, "area" (m²) always, then each of
/// `cell_fields` as Float64 (e.g. {"wear_m3", w}).  The zone names are
/// listed in an XML comment near the top ("zone ids: 0=impact 1=curved ...").
/// Throws InputError if a field's size differs from #F.
void write_vtp(const std::filesystem::path& path, const WallMesh& mesh,
               const std::vector<CellField>& cell_fields = {});

/// Writes `mesh` as Wavefront OBJ (metres), atomically; triangles are
/// grouped per zone ("g <zone name>").
void write_obj(const WallMesh& mesh, const std::filesystem::path& path, LengthUnit unit = LengthUnit::m);

}  // namespace bionicwear::mesher
