#pragma once
// Plain STL reading/writing for WallMesh (no CGAL; cheap to compile).
//
// Binary STL stores the zone id of each triangle in the 2-byte "attribute"
// field and, when they fit, the zone names in the 80-byte header as
// "bionicwear zones=impact,curved,..."; other readers ignore both.
#include <filesystem>

#include "mesher/wall_mesh.hpp"

namespace bionicwear::mesher {

struct StlReadOptions {
  /// Vertices closer than this (metres, Chebyshev distance) are welded into
  /// one.  0 = weld only bit-identical coordinates (the usual STL case).
  double weld_tolerance_m = 0.0;
};

/// Reads a binary or ASCII STL (autodetected: a file whose size is
/// 84 + 50·N for the N in its header is binary, otherwise it must start
/// with "solid" and be ASCII).  Coordinates are taken as metres unless the
/// header says "units=mm" (as write_stl writes it for millimetres).
/// Vertices are welded (see StlReadOptions); triangles that collapse after
/// welding are dropped.  Zone ids/names are restored from a binary file
/// written by write_stl; otherwise all triangles get zone 0 ("wall").
/// Throws InputError naming the file when it is missing, truncated or
/// malformed.  Cost: O(N) time and memory.
WallMesh read_stl(const std::filesystem::path& path, const StlReadOptions& options = {});

/// Writes `mesh` as STL (binary by default, ASCII if !binary) atomically
/// (temp file + rename).  Facet normals are the right-hand normals of the
/// triangles (pointing into the particle space).  Coordinates are written
/// in `unit` as float32 (binary) or %.9g (ASCII), the unit named in the
/// header ("bionicwear zones=...;units=mm", "solid bionicwear units=mm").
void write_stl(const WallMesh& mesh, const std::filesystem::path& path, bool binary = true,
               LengthUnit unit = LengthUnit::m);

}  // namespace bionicwear::mesher
